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

echo "==> building the CLI (for the pixel-identity tests)"
# only the CLI package, in the release profile so that it shares the core's
# compiled dependencies with the extension just built
(cd "$root" && cargo build --quiet --release -p dsr-cli)
export DSR_CLI="$root/target/release/dsr"

echo "==> pytest"
cd "$here"
exec "$vpy" -m pytest "$@"
