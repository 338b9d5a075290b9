//! `--scheduler URL`: hands `dsr animate` / `dsr render` to a Dask cluster
//! through the Python package (`python -m dsr.dask animate|render ...`, the
//! same arguments), which renders each frame or tile as a task. The
//! python is `$DSR_PYTHON`, else `python3` on `PATH`; it needs the `dsr`
//! package with the `dask` extra (`pip install './bindings/python[dask]'`).

use anyhow::{bail, Context};
use std::ffi::OsString;
use std::process::Command;

/// Runs `python -m dsr.dask <command> <the arguments after it>` and returns
/// its outcome (its exit status, as an error if non-zero).
pub fn run(command: &str) -> anyhow::Result<()> {
    let python = std::env::var_os("DSR_PYTHON").filter(|p| !p.is_empty()).unwrap_or_else(|| "python3".into());
    let shown = python.to_string_lossy().into_owned();
    // the package and Dask must import, else one line saying what to install
    let probe = Command::new(&python)
        .args(["-c", "import dsr.dask, dask.distributed"])
        .output()
        .with_context(|| format!("--scheduler: starting {shown} (set DSR_PYTHON to a python with dsr and dask)"))?;
    if !probe.status.success() {
        let err = String::from_utf8_lossy(&probe.stderr);
        let last = err.lines().rev().find(|l| !l.trim().is_empty()).unwrap_or("").trim();
        bail!(
            "--scheduler needs the dsr Python package with Dask in {shown}: pip install './bindings/python[dask]' \
             (or set DSR_PYTHON) ({last})"
        );
    }
    let args: Vec<OsString> = std::env::args_os().skip_while(|a| a != command).collect();
    let status = Command::new(&python)
        .args(["-m", "dsr.dask"])
        .args(&args)
        .status()
        .with_context(|| format!("--scheduler: running {shown}"))?;
    if !status.success() {
        // the Python side printed its own message
        bail!("the cluster run failed ({status})");
    }
    Ok(())
}
