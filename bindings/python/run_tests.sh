#!/usr/bin/env bash
# Builds and installs the `dsr` Python package and the `dsr` CLI, then runs
# the Python tests. Needs only python3 (>= 3.10, with venv) and cargo; it
# reaches PyPI (pip) and crates.io (cargo) and nothing else.
#
#   bash bindings/python/run_tests.sh            # all tests
#   bash bindings/python/run_tests.sh -k render  # extra arguments go to pytest
#
# The virtual environment lives in bindings/python/.venv (git-ignored) and is
# reused; cargo reuses target/, so later runs only rebuild what changed.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
venv="$here/.venv"
python="${PYTHON:-python3}"

if [ ! -x "$venv/bin/python" ]; then
    echo "==> creating $venv"
    "$python" -m venv "$venv"
fi
vpy="$venv/bin/python"
"$vpy" -m pip install --quiet --upgrade pip

echo "==> building and installing the package (release build of bindings/python)"
# pip builds the wheel in place with maturin (pyproject.toml; a local path is
# always rebuilt and reinstalled) and installs numpy and the test extras:
# pytest, hypothesis, pytest-timeout, mypy (for stubtest)
"$vpy" -m pip install --quiet "$here[test]"

echo "==> a browser for the viewer tests (tests/test_viewer.py)"
# Playwright for Python drives the system's Chromium (its own browser
# download is not used); Debian's `chromium` is installed where this runs as
# root with apt-get. Where either cannot be had, those tests are skipped and
# say why.
if ! "$vpy" -m pip install --quiet "playwright>=1.40"; then
    echo "    (pip could not install playwright: the viewer tests will be skipped)"
fi
if ! command -v chromium >/dev/null 2>&1 && ! command -v chromium-browser >/dev/null 2>&1 && [ -z "${DSR_CHROMIUM:-}" ]; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
        echo "    installing Debian's chromium with apt-get"
        (apt-get install -y -q chromium >/dev/null 2>&1 || { apt-get update -q >/dev/null 2>&1 && apt-get install -y -q chromium >/dev/null 2>&1; }) \
            || echo "    (apt-get could not install chromium: the viewer tests will be skipped)"
    else
        echo "    (no chromium and no root apt-get: the viewer tests will be skipped)"
    fi
fi

echo "==> building the CLI (for the pixel-identity and viewer tests)"
# only the CLI package, in the release profile so that it shares the core's
# compiled dependencies with the extension just built
(cd "$root" && cargo build --quiet --release -p dsr-cli)
export DSR_CLI="$root/target/release/dsr"

echo "==> pytest"
cd "$here"
exec "$vpy" -m pytest "$@"
