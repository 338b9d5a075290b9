//! `dsr view SCENE`: the interactive viewer in the browser (the `dsr-view`
//! crate), started from the command line.

use anyhow::{bail, Context};
use clap::Args;
use dsr::scene::desc::load_scene_with_warnings;
use dsr::scene::{change_camera, load_quick_scene, CameraChange, QuickLook, View};
use dsr_view::{Source, ViewOptions, Viewer};
use std::io::Write;
use std::net::IpAddr;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// `dsr view`.
#[derive(Args, Debug)]
pub struct ViewArgs {
    /// A TOML scene file (.toml), or a volume file for a quick look (as `dsr render VOLUME`).
    #[arg(value_name = "SCENE|VOLUME")]
    pub scene: PathBuf,
    /// Quick look: the surface's isovalue and colour.
    #[command(flatten)]
    pub surface: crate::args::QuickSurfaceArgs,
    /// The first view: a named view framing the surfaces (front, back, left, right, top, bottom, iso).
    #[arg(long, value_name = "NAME")]
    pub view: Option<String>,
    /// Shadows at first: fast, naive or off (the page's checkbox turns them on and off).
    #[arg(long)]
    pub shadows: Option<String>,
    /// Quick look of a raw volume file: its layout.
    #[command(flatten)]
    pub raw: crate::args::RawArgs,
    /// Quick look of a file holding several volumes: the one to show.
    #[command(flatten)]
    pub choice: crate::args::ChoiceArgs,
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
    let view = a.view.as_deref().map(|v| v.parse::<View>().context("--view")).transpose()?;
    let is_scene = a.scene.extension().is_some_and(|e| e.eq_ignore_ascii_case("toml"));
    let (mut scene, warnings, quick) = if is_scene {
        if a.surface.given() || a.raw.given() || a.choice.given() {
            bail!(
                "--iso, --color, --dims, --dtype and --endian apply to a quick look of a volume file, not to the \
                 scene {}",
                a.scene.display()
            );
        }
        let (mut scene, mut warnings) = load_scene_with_warnings(&a.scene, cancel)?;
        if view.is_some() {
            warnings.extend(change_camera(&mut scene, view, &CameraChange::default())?);
        }
        (scene, warnings, None)
    } else {
        let load = a.choice.options(a.raw.layout()?);
        let q = QuickLook {
            iso: a.surface.iso.as_deref().map(crate::render::iso).transpose()?,
            color: a.surface.color.as_deref().map(crate::render::color).transpose()?,
            view,
            camera: CameraChange::default(),
            load,
        };
        let (scene, warnings) = load_quick_scene(&a.scene, &q, cancel)?;
        (scene, warnings, Some(q.load))
    };
    for w in warnings {
        eprintln!("warning: {w}");
    }
    if let Some(s) = &a.shadows {
        scene.settings.shadows = s.parse().context("--shadows")?;
    }
    if let Some(w) = a.width {
        scene.width = w;
    }
    if let Some(h) = a.height {
        scene.height = h;
    }
    scene.validate()?;
    let source = match quick {
        None => Source::from_scene_file(scene, &a.scene).map_err(anyhow::Error::msg)?,
        Some(load) => Source::for_volume_file(scene, &a.scene, &load),
    };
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
