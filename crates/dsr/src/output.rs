//! Safe output: every file is written to a temporary file in the destination
//! folder and renamed into place only when writing succeeded, so an existing
//! file is replaced only on success and nothing half-written is ever left.
//!
//! # Rules
//! * [`check_output`] refuses, before any work is done, an output whose
//!   folder does not exist, that is a folder, whose extension the writer does
//!   not produce, that exists but is not a regular file (a device, FIFO or
//!   socket: dsr never renames over one, so `-o /dev/null` as root leaves
//!   `/dev/null` alone), that exists and is read-only by its mode (refused
//!   even for root, who could write it), that the user could not write in
//!   place, or that is one of the inputs (the same file by device and inode,
//!   so another name, a symbolic or a hard link is caught too).
//!   [`check_distinct`] refuses two outputs that are one file.
//! * An output that is a symbolic link is written through it: its target is
//!   replaced and the link kept.
//! * [`StagedOutputs`] makes several outputs all or nothing: each is
//!   written to its temporary file ([`StagedOutputs::stage`]), and only
//!   when all succeeded are they renamed into place
//!   ([`StagedOutputs::commit`]); on any error, or when dropped uncommitted,
//!   every temporary file is removed. A cancel flag (Ctrl-C, SIGTERM) is
//!   checked while writing and before the renames; it cancels with
//!   [`Error::Cancelled`]. Only a process killed outright (`SIGKILL`, a
//!   power cut) can leave a temporary `.dsr-*.tmp` file.
//! * Every error names the path the caller gave, never the temporary file.

use crate::{Error, Result};
use std::fs::Metadata;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// Checks that `path` can be written as an output: its folder exists, it is
/// not a folder, its name ends with one of `extensions` (lower case, with the
/// dot; empty: any name), an existing file there is a regular file the user
/// may replace (see the [module docs](self)), and it is not the same file as
/// any of `inputs`.
///
/// # Errors
/// [`Error::Io`] naming `path` for a missing folder, a folder, device, FIFO
/// or socket in its place, or a read-only or unwritable file;
/// [`Error::Format`] naming it and listing `extensions` for another
/// extension; [`Error::InvalidInput`] naming it if it is an input.
pub fn check_output(path: &Path, extensions: &[&str], inputs: &[&Path]) -> Result<()> {
    check_folder(path)?;
    let name = path.file_name().map(|n| n.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
    if !extensions.is_empty() && !extensions.iter().any(|ext| name.ends_with(ext)) {
        return Err(Error::format(path, format!("cannot write this file type; supported: {}", extensions.join(", "))));
    }
    check_existing(path)?;
    if let Some(input) = inputs.iter().find(|input| same_file(path, input)) {
        return Err(Error::invalid(format!(
            "{}: the output is the input file {}; choose another output path",
            path.display(),
            input.display()
        )));
    }
    Ok(())
}

/// Refuses two of `outputs` that name one file (the same path spelt two
/// ways, a link to the other, or the same existing file).
///
/// # Errors
/// [`Error::InvalidInput`] naming the later of the two.
pub fn check_distinct(outputs: &[&Path]) -> Result<()> {
    let ids: Vec<Option<Identity>> = outputs.iter().map(|p| identity(p)).collect();
    for (i, id) in ids.iter().enumerate() {
        let Some(id) = id else { continue };
        if let Some(j) = ids[..i].iter().position(|other| other.as_ref() == Some(id)) {
            let (a, b) = (outputs[j], outputs[i]);
            let same = if a == b { String::new() } else { format!(" (the same file as {})", a.display()) };
            return Err(Error::invalid(format!(
                "{}: given as two outputs{same}; each output needs its own file",
                b.display()
            )));
        }
    }
    Ok(())
}

/// What an output path will write: an existing file (by device and inode
/// on Unix) or a new name in a resolved folder.
#[derive(Debug, PartialEq)]
enum Identity {
    Existing(FileId),
    New(PathBuf),
}

fn identity(path: &Path) -> Option<Identity> {
    if let Ok(meta) = std::fs::metadata(path) {
        return Some(Identity::Existing(file_id(path, &meta)?));
    }
    let dir = folder(path).canonicalize().ok()?;
    Some(Identity::New(dir.join(path.file_name()?)))
}

/// A file's identity: device and inode on Unix, the canonical path elsewhere.
#[cfg(unix)]
type FileId = (u64, u64);
#[cfg(not(unix))]
type FileId = PathBuf;

#[cfg(unix)]
fn file_id(_path: &Path, meta: &Metadata) -> Option<FileId> {
    use std::os::unix::fs::MetadataExt;
    Some((meta.dev(), meta.ino()))
}

#[cfg(not(unix))]
fn file_id(path: &Path, _meta: &Metadata) -> Option<FileId> {
    path.canonicalize().ok()
}

/// Whether `a` and `b` name the same existing file.
fn same_file(a: &Path, b: &Path) -> bool {
    let id = |p: &Path| std::fs::metadata(p).ok().and_then(|m| file_id(p, &m));
    matches!((id(a), id(b)), (Some(a), Some(b)) if a == b)
}

/// The folder `path` will be written in ("." for a bare name).
fn folder(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Refuses a `path` whose folder is missing or which is itself a folder.
fn check_folder(path: &Path) -> Result<()> {
    let dir = folder(path);
    if !dir.is_dir() {
        let msg = format!("folder {} does not exist", dir.display());
        return Err(Error::io(path, std::io::Error::new(std::io::ErrorKind::NotFound, msg)));
    }
    if path.is_dir() {
        return Err(Error::io(path, std::io::Error::new(std::io::ErrorKind::InvalidInput, "is a folder, not a file")));
    }
    Ok(())
}

/// Refuses an existing `path` (followed through links) that is not a
/// regular file, is read-only by its mode, or cannot be opened for writing.
fn check_existing(path: &Path) -> Result<()> {
    let Ok(meta) = std::fs::metadata(path) else { return Ok(()) };
    let refuse = |kind, msg: String| Err(Error::io(path, std::io::Error::new(kind, msg)));
    match crate::input::special_kind(meta.file_type()) {
        None => {}
        Some("a folder") => return refuse(std::io::ErrorKind::InvalidInput, "is a folder, not a file".into()),
        Some(kind) => {
            return refuse(
                std::io::ErrorKind::InvalidInput,
                format!(
                    "is {kind}, not a regular file; dsr writes only regular files and never replaces anything else"
                ),
            )
        }
    }
    // By the mode, not by a failed open: root could open it.
    if meta.permissions().readonly() {
        return refuse(
            std::io::ErrorKind::PermissionDenied,
            "is read-only; make it writable or choose another output path".into(),
        );
    }
    // The user must be able to write it in place, not only to replace it
    // in the folder (opening for writing without truncating changes nothing).
    if let Err(e) = open_for_writing(path) {
        return Err(Error::io(path, e));
    }
    Ok(())
}

/// Opens an existing file for writing without truncating it or blocking (a
/// FIFO swapped in since the check fails instead of waiting for a reader).
#[cfg(unix)]
fn open_for_writing(path: &Path) -> std::io::Result<std::fs::File> {
    use std::os::unix::fs::OpenOptionsExt;
    std::fs::OpenOptions::new().write(true).custom_flags(libc::O_NONBLOCK).open(path)
}

#[cfg(not(unix))]
fn open_for_writing(path: &Path) -> std::io::Result<std::fs::File> {
    std::fs::OpenOptions::new().write(true).open(path)
}

/// `e` without the path `tempfile` adds to its messages (the temporary name
/// means nothing to the user; the error names their path instead).
fn without_temp_path(e: std::io::Error) -> std::io::Error {
    match e.raw_os_error() {
        Some(code) => std::io::Error::from_raw_os_error(code),
        None => std::io::Error::from(e.kind()),
    }
}

/// Outputs written to temporary files, renamed into place together by
/// [`commit`](Self::commit); dropping it uncommitted removes them all.
///
/// ```
/// # fn main() -> dsr::Result<()> {
/// use std::io::Write as _;
/// let dir = tempfile::tempdir().unwrap();
/// let mut out = dsr::output::StagedOutputs::new(None);
/// out.stage(&dir.path().join("a.txt"), |w| w.write_all(b"a").map_err(|e| dsr::Error::io("a.txt", e)))?;
/// out.stage(&dir.path().join("b.txt"), |w| w.write_all(b"b").map_err(|e| dsr::Error::io("b.txt", e)))?;
/// assert!(!dir.path().join("a.txt").exists()); // nothing in place yet
/// out.commit()?;
/// assert_eq!(std::fs::read(dir.path().join("b.txt")).unwrap(), b"b");
/// # Ok(()) }
/// ```
pub struct StagedOutputs<'a> {
    staged: Vec<Staged>,
    cancel: Option<&'a AtomicBool>,
}

/// One written temporary file and where it goes.
struct Staged {
    tmp: tempfile::NamedTempFile,
    /// Where the file is renamed to (a symbolic link's target).
    dest: PathBuf,
    /// The path as the caller gave it, for messages.
    given: PathBuf,
}

impl<'a> StagedOutputs<'a> {
    /// No outputs yet; `cancel`, once set, stops the writing (and the commit)
    /// with [`Error::Cancelled`].
    pub fn new(cancel: Option<&'a AtomicBool>) -> Self {
        Self { staged: Vec::new(), cancel }
    }

    /// Writes an output to a temporary file beside `path`: `write` fills it
    /// (buffered), and the file waits for [`commit`](Self::commit).
    ///
    /// # Errors
    /// [`Error::Io`] naming `path` if its folder is missing or unwritable, it
    /// is a folder, another non-regular file or read-only, or the write
    /// fails; whatever `write` returns; [`Error::Cancelled`] if the cancel
    /// flag is set. The temporary file is removed on every error.
    pub fn stage(&mut self, path: &Path, write: impl FnOnce(&mut dyn Write) -> Result<()>) -> Result<()> {
        self.check_cancel()?;
        check_folder(path)?;
        check_existing(path)?;
        // Write through a symbolic link to its target.
        let dest = match std::fs::symlink_metadata(path) {
            Ok(m) if m.file_type().is_symlink() => path.canonicalize().unwrap_or_else(|_| path.to_path_buf()),
            _ => path.to_path_buf(),
        };
        let tmp = tempfile::Builder::new()
            .prefix(".dsr-")
            .suffix(".tmp")
            .tempfile_in(folder(&dest))
            .map_err(|e| Error::io(path, without_temp_path(e)))?;
        {
            let mut w = BufWriter::new(Cancellable { inner: tmp.as_file(), cancel: self.cancel });
            let written = write(&mut w).and_then(|()| w.flush().map_err(|e| Error::io(path, e)));
            if let Err(e) = written {
                // A write that failed because of the flag is a cancellation.
                self.check_cancel()?;
                return Err(e);
            }
        }
        set_readable(tmp.as_file(), &dest);
        self.staged.push(Staged { tmp, dest, given: path.to_path_buf() });
        Ok(())
    }

    /// Renames every staged file into place, in the order staged.
    ///
    /// # Errors
    /// [`Error::Cancelled`] if the cancel flag is set before the first rename
    /// (nothing is replaced); [`Error::Io`] naming the output whose rename
    /// failed (or that turned into a non-regular file since it was checked):
    /// the outputs before it are in place, the rest are removed.
    pub fn commit(mut self) -> Result<()> {
        self.check_cancel()?;
        for s in std::mem::take(&mut self.staged) {
            check_existing(&s.dest).map_err(|e| rename_error(&s.given, e))?;
            s.tmp.persist(&s.dest).map_err(|e| Error::io(&s.given, without_temp_path(e.error)))?;
        }
        Ok(())
    }

    fn check_cancel(&self) -> Result<()> {
        match self.cancel {
            Some(c) if c.load(Ordering::Relaxed) => Err(Error::Cancelled),
            _ => Ok(()),
        }
    }
}

/// An error of [`check_existing`] on the destination, named by the given path.
fn rename_error(given: &Path, e: Error) -> Error {
    match e {
        Error::Io { cause, .. } => Error::io(given, cause),
        other => other,
    }
}

/// A file writer that fails once the cancel flag is set, so that a long
/// write stops at the next buffer.
struct Cancellable<'f, 'a> {
    inner: &'f std::fs::File,
    cancel: Option<&'a AtomicBool>,
}

impl Write for Cancellable<'_, '_> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        if self.cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
            // not `Interrupted`, which `write_all` would retry
            return Err(std::io::Error::other("cancelled"));
        }
        self.inner.write(buf)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

/// Writes `path` atomically: `write` fills a buffered temporary file in the
/// same folder, which is renamed onto `path` if (and only if) it returns `Ok`
/// (one [`StagedOutputs`] output, committed at once).
///
/// # Errors
/// As [`StagedOutputs::stage`] and [`StagedOutputs::commit`] (the temporary
/// file is then removed).
pub fn write_atomic(path: &Path, write: impl FnOnce(&mut dyn Write) -> Result<()>) -> Result<()> {
    let mut out = StagedOutputs::new(None);
    out.stage(path, write)?;
    out.commit()
}

/// As `set_readable`, for the temporary file at `temp` that will replace `path`.
pub(crate) fn set_readable_path(temp: &Path, path: &Path) {
    if let Ok(f) = std::fs::File::open(temp) {
        set_readable(&f, path);
    }
}

/// Temporary files are created owner-only; give the result the usual
/// permissions: those of the file it replaces, or `rw-r--r--`.
fn set_readable(file: &std::fs::File, path: &Path) {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::metadata(path).map(|m| m.permissions().mode()).unwrap_or(0o644);
        // failing to widen permissions is not worth failing the write for
        let _ = file.set_permissions(std::fs::Permissions::from_mode(mode));
    }
    #[cfg(not(unix))]
    let _ = (file, path);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failed_write_leaves_existing_file_untouched() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.txt");
        std::fs::write(&p, b"old").unwrap();
        let r = write_atomic(&p, |w| {
            w.write_all(b"partial").unwrap();
            Err(Error::invalid("boom"))
        });
        assert!(r.is_err());
        assert_eq!(std::fs::read(&p).unwrap(), b"old");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "no temp file left");
    }

    #[test]
    fn r14_missing_folder_and_folder_target_name_the_given_path() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("nowhere/out.png");
        let e = write_atomic(&p, |_| Ok(())).unwrap_err().to_string();
        assert!(e.starts_with(&format!("{}: folder ", p.display())) && e.contains("does not exist"), "{e}");
        assert!(!e.contains(".dsr-"), "{e}");
        let e = write_atomic(dir.path(), |_| Ok(())).unwrap_err().to_string();
        assert!(e.contains("is a folder") && !e.contains(".dsr-"), "{e}");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[cfg(unix)]
    #[test]
    fn r14_unwritable_folder_error_names_the_given_path_not_the_temporary() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let ro = dir.path().join("ro");
        std::fs::create_dir(&ro).unwrap();
        std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o555)).unwrap();
        let p = ro.join("out.png");
        let r = write_atomic(&p, |_| Ok(()));
        std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o755)).unwrap();
        if let Err(e) = r {
            // (running as root, the write succeeds)
            let e = e.to_string();
            assert!(e.starts_with(&p.display().to_string()) && !e.contains(".dsr-"), "{e}");
        }
    }

    #[test]
    fn r14_check_output_refuses_inputs_and_other_extensions() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("scene.toml");
        std::fs::write(&input, b"x").unwrap();
        let same = dir.path().join(".").join("scene.toml");
        let e = check_output(&same, &[], &[&input]).unwrap_err().to_string();
        assert!(e.contains(&same.display().to_string()) && e.contains("is the input file"), "{e}");
        let e = check_output(&dir.path().join("out.jpg"), &[".png"], &[&input]).unwrap_err().to_string();
        assert!(e.contains("out.jpg") && e.contains("supported: .png"), "{e}");
        check_output(&dir.path().join("OUT.PNG"), &[".png"], &[&input]).unwrap();
        let e = check_output(&dir.path().join("no/out.png"), &[".png"], &[]).unwrap_err().to_string();
        assert!(e.contains("no/out.png") && e.contains("does not exist"), "{e}");
    }

    fn write_bytes(bytes: &'static [u8]) -> impl FnOnce(&mut dyn Write) -> Result<()> {
        move |w| w.write_all(bytes).map_err(|e| Error::io("x", e))
    }

    #[test]
    fn staged_outputs_are_all_or_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a.png"), dir.path().join("b.npy"));
        std::fs::write(&b, b"old").unwrap();
        let mut out = StagedOutputs::new(None);
        out.stage(&a, write_bytes(b"image")).unwrap();
        let e = out.stage(&b, |w| {
            w.write_all(b"partial").unwrap();
            Err(Error::invalid("later output failed"))
        });
        assert!(e.is_err());
        drop(out);
        assert!(!a.exists(), "the first output was not put in place");
        assert_eq!(std::fs::read(&b).unwrap(), b"old");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "no temporary file left");

        let mut out = StagedOutputs::new(None);
        out.stage(&a, write_bytes(b"image")).unwrap();
        out.stage(&b, write_bytes(b"depth")).unwrap();
        assert!(!a.exists() && std::fs::read(&b).unwrap() == b"old", "nothing in place before commit");
        out.commit().unwrap();
        assert_eq!((std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap()), (b"image".to_vec(), b"depth".to_vec()));
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
    }

    #[test]
    fn cancelling_while_writing_or_before_commit_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("big.npy");
        let cancel = AtomicBool::new(false);
        let mut out = StagedOutputs::new(Some(&cancel));
        let e = out.stage(&p, |w| {
            for i in 0..1_000_000u32 {
                if i == 1000 {
                    cancel.store(true, Ordering::Relaxed); // the signal arrives mid-write
                }
                w.write_all(&i.to_le_bytes()).map_err(|e| Error::io("big.npy", e))?;
            }
            Ok(())
        });
        assert!(matches!(e, Err(Error::Cancelled)), "{e:?}");
        drop(out);
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);

        let cancel = AtomicBool::new(false);
        let mut out = StagedOutputs::new(Some(&cancel));
        out.stage(&p, write_bytes(b"x")).unwrap();
        cancel.store(true, Ordering::Relaxed);
        assert!(matches!(out.commit(), Err(Error::Cancelled)));
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[cfg(unix)]
    #[test]
    fn read_only_and_special_outputs_are_refused_and_kept() {
        use std::os::unix::fs::{FileTypeExt, PermissionsExt};
        let dir = tempfile::tempdir().unwrap();
        let ro = dir.path().join("ro.png");
        std::fs::write(&ro, b"keep").unwrap();
        std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o444)).unwrap();
        // refused by the mode, also for root (who could open it for writing)
        let e = check_output(&ro, &[".png"], &[]).unwrap_err().to_string();
        assert_eq!(e, format!("{}: is read-only; make it writable or choose another output path", ro.display()));
        assert!(write_atomic(&ro, write_bytes(b"new")).is_err());
        assert_eq!(std::fs::read(&ro).unwrap(), b"keep");

        let fifo = dir.path().join("fifo.png");
        assert!(std::process::Command::new("mkfifo").arg(&fifo).status().unwrap().success());
        let e = check_output(&fifo, &[".png"], &[]).unwrap_err().to_string();
        assert!(e.contains("fifo.png: is a FIFO (named pipe), not a regular file"), "{e}");
        assert!(write_atomic(&fifo, write_bytes(b"new")).is_err());
        assert!(std::fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo());
        let e = check_output(Path::new("/dev/null"), &[], &[]).unwrap_err().to_string();
        assert!(e.contains("/dev/null: is a character device"), "{e}");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2, "no temporary file left");
    }

    #[cfg(unix)]
    #[test]
    fn same_files_are_found_by_any_name() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("v.raw");
        std::fs::write(&input, b"x").unwrap();
        let hard = dir.path().join("hard.png");
        std::fs::hard_link(&input, &hard).unwrap();
        let sym = dir.path().join("sym.png");
        std::os::unix::fs::symlink(&input, &sym).unwrap();
        for out in [&hard, &sym] {
            let e = check_output(out, &[".png"], &[&input]).unwrap_err().to_string();
            assert!(e.contains("is the input file"), "{e}");
        }
        let e = check_distinct(&[&hard, &input]).unwrap_err().to_string();
        assert!(e.contains("v.raw: given as two outputs (the same file as"), "{e}");
        let new = dir.path().join("new.npy");
        let spelt = dir.path().join(".").join("new.npy");
        assert!(check_distinct(&[&new, &spelt]).is_err());
        check_distinct(&[&new, &dir.path().join("other.npy"), &input]).unwrap();
    }

    #[test]
    fn successful_write_replaces() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.txt");
        write_atomic(&p, |w| w.write_all(b"new").map_err(|e| Error::io("x", e))).unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"new");
    }
}
