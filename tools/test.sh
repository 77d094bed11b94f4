#!/usr/bin/env bash
# Every test of the project: the workspace's (the library, renderer and command line, and the
# C API, whose programs are compiled with the system C compiler and run against the built
# library), then the Python package's (tools/test-python.sh: a throwaway virtual environment
# under target/ with maturin, pytest, numpy, colour-science and SciPy from PyPI, the wheel, pytest).
# Needs a Rust toolchain, a C compiler (`cc`) and Python 3.9+ with venv and pip.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --workspace --release
# The Python tests compare with the command line the workspace's tests built.
TETRASPEC_CLI="${TETRASPEC_CLI:-$PWD/target/release/tetraspec}" tools/test-python.sh
