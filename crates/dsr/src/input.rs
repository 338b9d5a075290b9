//! Safe input: every file dsr reads (scene, volume, NRRD data file, mesh) is
//! opened here, and only if it is a regular file; whole-file reads go through
//! a size limit. The counterpart of [`crate::output`].
//!
//! # Conventions
//! * A FIFO, device, socket or folder is refused with an error naming the
//!   path ("is a FIFO (named pipe), not a regular file"), before anything
//!   could block or read without end: the type is checked with
//!   [`std::fs::metadata`] first (opening a FIFO for reading blocks until a
//!   writer appears), the file is then opened without blocking (`O_NONBLOCK`
//!   on Unix) and checked again, so a path swapped in between is refused too.
//! * Text formats and meshes are read whole: the scene file through
//!   [`MAX_SCENE_BYTES`], meshes through [`MAX_MESH_BYTES`] (and the memory
//!   limit, [`crate::limits`]). A file that grows while it is read is cut at
//!   the limit and refused, never read on.
//! * A scene may name any path its user can read (`../data/head.nrrd`,
//!   `/etc/hostname`): that is normal for a local tool, and the special files
//!   among them are refused as above.
//! * A front end that must not overwrite its inputs (the CLI) calls
//!   [`record_reads`] once; every file opened from then on is listed by
//!   [`files_read`], for [`crate::output::check_output`].

use std::fs::{File, FileType, Metadata};
use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

use crate::{Error, Result};

/// Largest scene file read (bytes): 16 MiB, a thousand times any real scene.
pub const MAX_SCENE_BYTES: u64 = 16 << 20;

/// Largest mesh file read (bytes), text or binary: 2 GiB (an ASCII STL of
/// about 8 million triangles, a binary one of 40 million).
pub const MAX_MESH_BYTES: u64 = 2 << 30;

/// Whether [`open`] records what it opens.
static RECORDING: AtomicBool = AtomicBool::new(false);

/// The files opened since [`record_reads`], as named to [`open`].
static READ: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// From now on, remember every file opened for reading (see [`files_read`]).
pub fn record_reads() {
    RECORDING.store(true, Ordering::Relaxed);
}

/// The files opened for reading since [`record_reads`] was called (empty if
/// it never was), in the order they were opened.
pub fn files_read() -> Vec<PathBuf> {
    READ.lock().map(|r| r.clone()).unwrap_or_default()
}

/// Opens `path` for reading if it is a regular file, without blocking.
///
/// # Errors
/// [`Error::Io`] naming `path` if it is missing or unreadable, or is a FIFO,
/// device, socket or folder.
pub fn open(path: &Path) -> Result<File> {
    // The type first: opening a FIFO for reading would block.
    let meta = std::fs::metadata(path).map_err(|e| Error::io(path, e))?;
    refuse_special(path, &meta)?;
    let file = open_nonblocking(path).map_err(|e| Error::io(path, e))?;
    // Again on what was opened, in case the path changed in between.
    refuse_special(path, &file.metadata().map_err(|e| Error::io(path, e))?)?;
    if RECORDING.load(Ordering::Relaxed) {
        if let Ok(mut read) = READ.lock() {
            read.push(path.to_path_buf());
        }
    }
    Ok(file)
}

/// Reads all of `path` (a regular file) if it holds at most `limit` bytes;
/// `what` names the kind of file in the error ("scene file", "mesh file").
///
/// # Errors
/// As [`open`]; [`Error::Format`] naming `path`, its size and the limit if it
/// is larger; [`Error::TooLarge`] if it exceeds the memory limit.
pub fn read_limited(path: &Path, limit: u64, what: &str) -> Result<Vec<u8>> {
    let file = open(path)?;
    let len = file.metadata().map_err(|e| Error::io(path, e))?.len();
    let too_large = |size: String| {
        Error::format(
            path,
            format!("{what} is {size}, more than the limit of {}", crate::limits::human_bytes(limit.into())),
        )
    };
    if len > limit {
        return Err(too_large(crate::limits::human_bytes(len.into())));
    }
    crate::limits::check_allocation(len.into(), what)?;
    let mut bytes = Vec::with_capacity(len as usize);
    file.take(limit + 1).read_to_end(&mut bytes).map_err(|e| Error::io(path, e))?;
    if bytes.len() as u64 > limit {
        return Err(too_large("growing".into()));
    }
    Ok(bytes)
}

/// Refuses anything but a regular file, naming what it is.
fn refuse_special(path: &Path, meta: &Metadata) -> Result<()> {
    match special_kind(meta.file_type()) {
        None => Ok(()),
        Some("a folder") => Err(Error::io(path, invalid("is a folder, not a file"))),
        Some(kind) => {
            Err(Error::io(path, invalid(&format!("is {kind}, not a regular file; dsr reads only regular files"))))
        }
    }
}

/// What a non-regular file is, for messages; `None` for a regular file.
pub(crate) fn special_kind(t: FileType) -> Option<&'static str> {
    if t.is_file() {
        return None;
    }
    if t.is_dir() {
        return Some("a folder");
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return Some("a FIFO (named pipe)");
        }
        if t.is_char_device() {
            return Some("a character device");
        }
        if t.is_block_device() {
            return Some("a block device");
        }
        if t.is_socket() {
            return Some("a socket");
        }
    }
    Some("not a regular file")
}

fn invalid(msg: &str) -> std::io::Error {
    std::io::Error::new(std::io::ErrorKind::InvalidInput, msg.to_string())
}

#[cfg(unix)]
fn open_nonblocking(path: &Path) -> std::io::Result<File> {
    use std::os::unix::fs::OpenOptionsExt;
    // O_NONBLOCK only matters for FIFOs and devices, which are refused after
    // the open; reads of a regular file ignore it.
    std::fs::OpenOptions::new().read(true).custom_flags(libc::O_NONBLOCK).open(path)
}

#[cfg(not(unix))]
fn open_nonblocking(path: &Path) -> std::io::Result<File> {
    File::open(path)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[cfg(unix)]
    #[test]
    fn fifo_and_device_are_refused_without_blocking() {
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("pipe.toml");
        let ok = std::process::Command::new("mkfifo").arg(&fifo).status().unwrap();
        assert!(ok.success());
        let e = open(&fifo).unwrap_err().to_string();
        assert!(
            e.starts_with(&fifo.display().to_string()) && e.contains("is a FIFO (named pipe), not a regular file"),
            "{e}"
        );
        let e = read_limited(Path::new("/dev/zero"), 100, "mesh file").unwrap_err().to_string();
        assert_eq!(e, "/dev/zero: is a character device, not a regular file; dsr reads only regular files");
        let e = open(dir.path()).unwrap_err().to_string();
        assert!(e.ends_with(": is a folder, not a file"), "{e}");
    }

    #[test]
    fn read_limited_refuses_a_larger_file_naming_the_limit() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("s.toml");
        std::fs::write(&p, [b'#'; 2048]).unwrap();
        let e = read_limited(&p, 1024, "scene file").unwrap_err().to_string();
        assert!(e.contains("s.toml") && e.contains("scene file is 2.0 KiB, more than the limit of 1.0 KiB"), "{e}");
        assert_eq!(read_limited(&p, 2048, "scene file").unwrap().len(), 2048);
    }

    #[test]
    fn reads_are_recorded_once_asked() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.obj");
        std::fs::write(&p, b"x").unwrap();
        record_reads();
        open(&p).unwrap();
        assert!(files_read().contains(&p));
    }
}
