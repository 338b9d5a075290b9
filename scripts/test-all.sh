#!/usr/bin/env bash
# Runs every test of the project from a fresh clone: the Rust workspace
# (library, CLI, doc tests), the bench package's unit tests (standard library
# only, no POV-Ray) and, where present, the Python package's tests.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --workspace --locked
python3 -m unittest discover bench
if [ -x bindings/python/run_tests.sh ]; then
  bindings/python/run_tests.sh
fi
