#!/usr/bin/env bash
# Runs every test of the project from a fresh clone: the Rust workspace
# (library, CLI, doc tests) and, where present, the Python package's tests.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --workspace --locked
if [ -x bindings/python/run_tests.sh ]; then
  bindings/python/run_tests.sh
fi
