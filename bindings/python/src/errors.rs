//! Mapping of [`dsr::Error`] to Python exceptions, by kind:
//!
//! | core error      | Python exception                                           |
//! |-----------------|------------------------------------------------------------|
//! | `InvalidInput`  | `ValueError`                                               |
//! | `Io`            | `OSError` with `errno` and `filename` (so `FileNotFoundError`, `PermissionError`, ...) |
//! | `Format`        | `dsr.FormatError` (a `ValueError`)                         |
//! | `Scene`         | `dsr.SceneError` (a `ValueError`)                          |
//! | `TooLarge`      | `MemoryError`, with a hint to `dsr.set_max_memory`          |
//! | `Cancelled`     | `KeyboardInterrupt`                                        |
//!
//! Never a bare `Exception`; a future variant becomes `RuntimeError`.

use pyo3::create_exception;
use pyo3::exceptions::{
    PyFileNotFoundError, PyKeyboardInterrupt, PyMemoryError, PyOSError, PyPermissionError, PyRuntimeError, PyValueError,
};
use pyo3::PyErr;

create_exception!(
    dsr,
    FormatError,
    PyValueError,
    "A volume file whose content is malformed (bad header, truncated data, unsupported type). The message names the file."
);
create_exception!(
    dsr,
    SceneError,
    PyValueError,
    "A scene file that does not parse or does not validate. The message names the file, the line and column, and the key."
);

/// What Python adds to the core's out-of-memory message (which names no
/// front end's way of raising the limit).
const TOO_LARGE_HINT: &str = " (raise it with dsr.set_max_memory(nbytes))";

/// The Python exception for a core error.
pub fn to_py(e: dsr::Error) -> PyErr {
    let msg = e.to_string();
    match e {
        dsr::Error::InvalidInput(m) => PyValueError::new_err(m),
        dsr::Error::Io { path, cause: source } => {
            let filename = path.display().to_string();
            // io::Error appends " (os error N)"; Python prints the errno itself
            let strerror = match source.raw_os_error() {
                Some(n) => source.to_string().trim_end_matches(&format!(" (os error {n})")).to_string(),
                None => source.to_string(),
            };
            match source.raw_os_error() {
                // OSError(errno, strerror, filename) picks the subclass
                // (FileNotFoundError, PermissionError, IsADirectoryError, ...)
                Some(errno) => PyOSError::new_err((errno, strerror, filename)),
                None => match source.kind() {
                    std::io::ErrorKind::NotFound => PyFileNotFoundError::new_err(msg),
                    std::io::ErrorKind::PermissionDenied => PyPermissionError::new_err(msg),
                    _ => PyOSError::new_err(msg),
                },
            }
        }
        dsr::Error::Format { .. } => FormatError::new_err(msg),
        dsr::Error::Scene { .. } => SceneError::new_err(msg),
        dsr::Error::TooLarge { .. } => PyMemoryError::new_err(format!("{msg}{TOO_LARGE_HINT}")),
        dsr::Error::Cancelled => PyKeyboardInterrupt::new_err("render cancelled"),
        _ => PyRuntimeError::new_err(msg),
    }
}

/// `Result` with a Python error.
pub trait IntoPyResult<T> {
    /// Maps the core error with [`to_py`].
    fn py(self) -> pyo3::PyResult<T>;
}

impl<T> IntoPyResult<T> for dsr::Result<T> {
    fn py(self) -> pyo3::PyResult<T> {
        self.map_err(to_py)
    }
}
