//! Safe output: every file is written to a temporary file in the destination
//! folder and renamed into place only when writing succeeded, so an existing
//! file is replaced only on success and nothing half-written is ever left.
//!
//! [`check_output`] refuses, before any work is done, an output whose folder
//! does not exist, that is a folder, that is one of the inputs, or whose
//! extension the writer does not produce. Every error names the path the
//! caller gave, never the temporary file.

use crate::{Error, Result};
use std::io::{BufWriter, Write};
use std::path::Path;

/// Checks that `path` can be written as an output: its folder exists, it is
/// not a folder, it is not the same file as any of `inputs`, and its name
/// ends with one of `extensions` (lower case, with the dot; empty: any name).
///
/// # Errors
/// [`Error::Io`] naming `path` for a missing folder or a folder in its place;
/// [`Error::InvalidInput`] naming it if it is an input; [`Error::Format`]
/// naming it and listing `extensions` for another extension.
pub fn check_output(path: &Path, extensions: &[&str], inputs: &[&Path]) -> Result<()> {
    check_folder(path)?;
    let name = path.file_name().map(|n| n.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
    if !extensions.is_empty() && !extensions.iter().any(|ext| name.ends_with(ext)) {
        return Err(Error::format(path, format!("cannot write this file type; supported: {}", extensions.join(", "))));
    }
    if let Some(input) = inputs.iter().find(|input| same_file(path, input)) {
        return Err(Error::invalid(format!(
            "{}: the output is the input file {}; choose another output path",
            path.display(),
            input.display()
        )));
    }
    Ok(())
}

/// Whether `a` and `b` name the same existing file.
fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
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

/// `e` without the path `tempfile` adds to its messages (the temporary name
/// means nothing to the user; the error names their path instead).
fn without_temp_path(e: std::io::Error) -> std::io::Error {
    match e.raw_os_error() {
        Some(code) => std::io::Error::from_raw_os_error(code),
        None => std::io::Error::from(e.kind()),
    }
}

/// Writes `path` atomically: `write` fills a buffered temporary file in the
/// same folder, which is renamed onto `path` if (and only if) it returns `Ok`.
///
/// # Errors
/// [`Error::Io`] naming `path` if the folder is missing or unwritable or
/// `path` is a folder, or whatever `write` returns (the temporary file is
/// then removed).
pub fn write_atomic(path: &Path, write: impl FnOnce(&mut dyn Write) -> Result<()>) -> Result<()> {
    check_folder(path)?;
    let tmp = tempfile::Builder::new()
        .prefix(".dsr-")
        .suffix(".tmp")
        .tempfile_in(folder(path))
        .map_err(|e| Error::io(path, without_temp_path(e)))?;
    {
        let mut w = BufWriter::new(tmp.as_file());
        write(&mut w)?;
        w.flush().map_err(|e| Error::io(path, e))?;
    }
    set_readable(tmp.as_file(), path);
    tmp.persist(path).map_err(|e| Error::io(path, without_temp_path(e.error)))?;
    Ok(())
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

    #[test]
    fn successful_write_replaces() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.txt");
        write_atomic(&p, |w| w.write_all(b"new").map_err(|e| Error::io("x", e))).unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"new");
    }
}
