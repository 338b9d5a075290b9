//! `dsr`: the command-line front end of the dsr renderer.
//!
//! Arguments, progress output and exit codes only; everything else lives in
//! the `dsr` library. Exit status: 0 on success, 2 on any error, 130 when
//! cancelled with Ctrl-C.

mod args;
mod info;
mod progress;
mod render;
mod voxelise;

use clap::Parser;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

fn main() -> ExitCode {
    let cli = args::Cli::parse();
    let cancel = Arc::new(AtomicBool::new(false));
    {
        let c = cancel.clone();
        // if the handler cannot be installed, Ctrl-C simply kills the process
        let _ = ctrlc::set_handler(move || c.store(true, Ordering::Relaxed));
    }
    match run(cli, &cancel) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            if e.downcast_ref::<dsr::Error>().is_some_and(|d| matches!(d, dsr::Error::Cancelled)) {
                eprintln!("dsr: cancelled; nothing was written");
                return ExitCode::from(130);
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
        args::Command::Info(a) => info::run(&a),
        args::Command::Voxelise(a) => voxelise::run(&a, cancel),
    }
}
