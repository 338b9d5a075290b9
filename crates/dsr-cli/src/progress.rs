//! The progress bar on stderr (hidden when quiet or when stderr is not a terminal).

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;

/// A bar over `total` steps, drawn only for interactive, non-quiet runs.
pub fn bar(total: u64, quiet: bool, what: &str) -> ProgressBar {
    let pb = ProgressBar::new(total);
    if quiet || !std::io::stderr().is_terminal() {
        pb.set_draw_target(ProgressDrawTarget::hidden());
    } else if let Ok(style) = ProgressStyle::with_template("{msg} {bar:40} {percent:>3}% {elapsed}/{duration}") {
        pb.set_style(style);
    }
    pb.set_message(what.to_string());
    pb
}
