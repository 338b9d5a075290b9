//! `dsr`: the command-line front end of the dsr renderer.
//!
//! Arguments, progress output and exit codes only; everything else lives in
//! the `dsr` library. Exit status: 0 on success, 2 on any error, 130 when
//! cancelled with Ctrl-C (SIGINT), 143 with SIGTERM.
//!
//! Both signals only set the library's cancel flag: the render, the
//! voxeliser and the writing of every output stop at their next check, the
//! temporary files are removed, and nothing is renamed into place. Only
//! SIGKILL (which no program can handle) can leave a `.dsr-*.tmp` file.

mod animate;
mod args;
mod cluster;
mod info;
mod progress;
mod render;
mod view;
mod voxelise;

use clap::Parser;
use signal_hook::consts::{SIGINT, SIGTERM};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;

fn main() -> ExitCode {
    let cli = args::Cli::parse();
    let cancel = Arc::new(AtomicBool::new(false));
    let signal = Arc::new(AtomicUsize::new(0));
    for sig in [SIGINT, SIGTERM] {
        // if a handler cannot be installed, the signal simply kills the process
        let _ = signal_hook::flag::register(sig, cancel.clone());
        let _ = signal_hook::flag::register_usize(sig, signal.clone(), sig as usize);
    }
    // so that no output replaces a file the command read
    dsr::input::record_reads();
    match run(cli, &cancel) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // An error after a signal is the cancellation's doing.
            let sig = signal.load(Ordering::Relaxed) as i32;
            let cancelled = e.chain().any(|c| matches!(c.downcast_ref::<dsr::Error>(), Some(dsr::Error::Cancelled)));
            if cancelled || sig != 0 {
                let name = if sig == SIGTERM { "SIGTERM" } else { "Ctrl-C" };
                match animate::FRAMES_WRITTEN.load(Ordering::Relaxed) {
                    0 => eprintln!("dsr: cancelled ({name}); nothing was written"),
                    n => eprintln!("dsr: cancelled ({name}); the {n} finished frames were kept, no partial one"),
                }
                return ExitCode::from(if sig == SIGTERM { 143 } else { 130 });
            }
            eprintln!("dsr: error: {e:#}{}", hint(&e));
            ExitCode::from(2)
        }
    }
}

/// What the CLI adds to a core error: how to act on it with this front
/// end's flags (the core's messages name no flags).
fn hint(e: &anyhow::Error) -> &'static str {
    let too_large = e.chain().any(|c| matches!(c.downcast_ref::<dsr::Error>(), Some(dsr::Error::TooLarge { .. })));
    if too_large {
        " (raise it with --max-memory)"
    } else {
        ""
    }
}

fn run(cli: args::Cli, cancel: &AtomicBool) -> anyhow::Result<()> {
    if let Some(mb) = cli.max_memory {
        dsr::limits::set_max_memory(mb.saturating_mul(1 << 20));
    }
    match cli.command {
        args::Command::Render(a) => render::run(&a, cancel),
        args::Command::Info(a) => info::run(&a, cancel),
        args::Command::Voxelise(a) => voxelise::run(&a, cancel),
        args::Command::View(a) => view::run(&a, cancel),
        args::Command::Animate(a) => animate::run(&a, cancel),
    }
}
