#!/usr/bin/env bash
# The Python package's tests from a clean clone: a throwaway virtual environment under
# target/ with maturin, pytest, numpy, colour-science (and SciPy, which colour's Jakob 2019
# method needs) from PyPI; the wheel built once in release and installed from the file; the
# command line built, since the tests compare with it; then pytest. Exits non-zero when
# anything fails.
#
# Environment: PYTHON (default python3), TETRASPEC_VENV (default target/py-venv; kept between
# runs, reused when it exists), CARGO_TARGET_DIR (default target/, shared with the workspace's
# build so that dependencies are not compiled twice where their features match), TETRASPEC_CLI
# (a command line binary to compare with, used as it is: right after `cargo test --workspace
# --release`, target/release/tetraspec is fresh and need not be built again).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
python=${PYTHON:-python3}
venv=${TETRASPEC_VENV:-$root/target/py-venv}
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$root/target}
start=$(date +%s)

if [ ! -x "$venv/bin/python" ]; then
    "$python" -m venv "$venv"
    "$venv/bin/pip" install --quiet --disable-pip-version-check maturin pytest numpy colour-science scipy
fi
echo "test-python: environment ready after $(( $(date +%s) - start )) s"

if [ -z "${TETRASPEC_CLI:-}" ]; then
    cargo build --release --quiet -p tetraspec-cli
    TETRASPEC_CLI="$CARGO_TARGET_DIR/release/tetraspec"
fi
TETRASPEC_CLI=$(realpath "$TETRASPEC_CLI")
wheels="$CARGO_TARGET_DIR/wheels"
rm -rf "$wheels"
(cd crates/tetraspec-py && "$venv/bin/maturin" build --release --quiet --interpreter "$venv/bin/python" --out "$wheels")
"$venv/bin/pip" install --quiet --disable-pip-version-check --no-index --no-deps --force-reinstall "$wheels"/tetraspec-*.whl
echo "test-python: wheel built and installed after $(( $(date +%s) - start )) s"

# From outside the source tree, so that the installed package is what is tested.
mkdir -p "$root/target" && cd "$root/target"
TETRASPEC_CLI="$TETRASPEC_CLI" "$venv/bin/python" -m pytest -q -p no:cacheprovider \
    -W "ignore::UserWarning" "$root/crates/tetraspec-py/tests"
echo "test-python: done in $(( $(date +%s) - start )) s"
