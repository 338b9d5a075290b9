//! The library's one error type.
//!
//! Every fallible function in `dsr` returns [`Result`]. Each variant carries
//! enough context (file, key, line) for a caller to print one clear message;
//! the library itself never prints or exits.

use std::path::PathBuf;

/// Errors raised by the `dsr` library.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// An operating-system error while reading or writing `path`.
    #[error("{}: {cause}", path.display())]
    Io {
        /// The file being read or written.
        path: PathBuf,
        /// The underlying error (part of the message, so not also a `source`).
        cause: std::io::Error,
    },
    /// A data file whose content is malformed (bad header, truncated data, ...).
    #[error("{}: {msg}", path.display())]
    Format {
        /// The offending file.
        path: PathBuf,
        /// What is wrong with it.
        msg: String,
    },
    /// A scene file that does not parse or does not validate. `msg` names the
    /// key and, where known, the line and column.
    #[error("{}: {msg}", path.display())]
    Scene {
        /// The scene file.
        path: PathBuf,
        /// What is wrong, with the key and location.
        msg: String,
    },
    /// An argument that is out of range or inconsistent (a zero-size image,
    /// dims that disagree with the data length, a NaN sample, ...).
    #[error("{0}")]
    InvalidInput(String),
    /// An allocation that would exceed the memory limit (see [`crate::limits`]).
    /// The message says how to raise the limit in no front end's terms; the
    /// CLI and the Python package each add their own hint.
    #[error("{what} needs {} but the limit is {}", crate::limits::human_bytes(*bytes), crate::limits::human_bytes(*limit))]
    TooLarge {
        /// What was about to be allocated.
        what: String,
        /// Bytes needed.
        bytes: u128,
        /// Bytes allowed.
        limit: u128,
    },
    /// The operation was cancelled through its cancellation flag.
    #[error("cancelled")]
    Cancelled,
}

/// `Result` with the library's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// Shorthand for [`Error::InvalidInput`].
    pub fn invalid(msg: impl Into<String>) -> Self {
        Error::InvalidInput(msg.into())
    }

    /// Shorthand for [`Error::Format`].
    pub fn format(path: impl Into<PathBuf>, msg: impl Into<String>) -> Self {
        Error::Format { path: path.into(), msg: msg.into() }
    }

    /// Shorthand for [`Error::Io`].
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io { path: path.into(), cause: source }
    }
}

/// The first line of a dependency's error message, trimmed of spaces and a
/// trailing `.` or `:`, for one-line errors in the project's own words
/// (some parsers append multi-line debug dumps after it).
pub(crate) fn first_line(e: &impl std::fmt::Display) -> String {
    let text = e.to_string();
    let line = text.lines().map(str::trim).find(|l| !l.is_empty()).unwrap_or("");
    line.trim_end_matches(['.', ':', ' ']).to_string()
}

#[cfg(test)]
mod tests {
    use super::first_line;

    #[test]
    fn first_line_drops_debug_dumps() {
        let e = "Line 3: Couldn't parse line.\n\tString: 'x'\n\tError: ParseError { .. }";
        assert_eq!(first_line(&e), "Line 3: Couldn't parse line");
        assert_eq!(first_line(&"\n  syntax error:  --> 1:53\n  |\n"), "syntax error:  --> 1:53");
        assert_eq!(first_line(&""), "");
    }
}
