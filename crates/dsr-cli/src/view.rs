//! `dsr view SCENE`: the interactive viewer in the browser (the `dsr-view`
//! crate), started from the command line.

use anyhow::Context;
use clap::Args;
use dsr::scene::desc::load_scene_with_warnings;
use dsr_view::{Source, ViewOptions, Viewer};
use std::io::Write;
use std::net::IpAddr;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// `dsr view`.
#[derive(Args, Debug)]
pub struct ViewArgs {
    /// The TOML scene file.
    pub scene: PathBuf,
    /// The port to listen on (0: any free port).
    #[arg(long, default_value_t = 8765)]
    pub port: u16,
    /// The address to listen on. Anything but a loopback address lets other
    /// machines reach the viewer (they still need the URL's token).
    #[arg(long, default_value = "127.0.0.1")]
    pub host: IpAddr,
    /// Print the URL but open no browser.
    #[arg(long)]
    pub no_browser: bool,
    /// Frame width (default: the scene's [image] width).
    #[arg(long)]
    pub width: Option<u32>,
    /// Frame height (default: the scene's [image] height).
    #[arg(long)]
    pub height: Option<u32>,
}

pub fn run(a: &ViewArgs, cancel: &AtomicBool) -> anyhow::Result<()> {
    let (mut scene, warnings) = load_scene_with_warnings(&a.scene, cancel)?;
    for w in warnings {
        eprintln!("warning: {w}");
    }
    if let Some(w) = a.width {
        scene.width = w;
    }
    if let Some(h) = a.height {
        scene.height = h;
    }
    scene.validate()?;
    let source = Source::from_scene_file(scene, &a.scene).map_err(anyhow::Error::msg)?;
    if !a.host.is_loopback() {
        eprintln!(
            "warning: listening on {}, not on this machine only: anyone who can reach it and has the URL can \
             drive the renderer",
            a.host
        );
    }
    let viewer = Viewer::start(source, &ViewOptions { host: a.host, port: a.port })?;
    // the first line on stdout is the URL, for scripts and tests
    let mut out = std::io::stdout().lock();
    writeln!(out, "{}", viewer.url()).and_then(|()| out.flush()).context("writing the URL")?;
    drop(out);
    if !a.no_browser {
        if let Err(e) = webbrowser::open(viewer.url()) {
            eprintln!("warning: no browser could be opened ({e}); open the URL above");
        }
    }
    eprintln!("dsr view: serving {}; Ctrl-C stops", a.scene.display());
    while !cancel.load(Ordering::Relaxed) {
        std::thread::sleep(Duration::from_millis(100));
    }
    viewer.stop();
    eprintln!("dsr view: stopped");
    Ok(())
}
