"""Shared fixtures: the command line built from this checkout (the Rust side of the equality
tests), and a place for figures the tests report at the end of the run."""

import os
import pathlib
import subprocess

import pytest

import tetraspec

REPO = pathlib.Path(__file__).resolve().parents[3]

#: Figures the tests measured, printed in pytest's summary.
FIGURES = {}


def _find_cli():
    env = os.environ.get("TETRASPEC_CLI")
    if env:
        return pathlib.Path(env)
    for profile in ("release", "debug"):
        p = REPO / "target" / profile / "tetraspec"
        if p.is_file():
            return p
    return None


@pytest.fixture(scope="session")
def cli():
    """Runs the command line `tetraspec` with arguments; returns its stdout."""
    path = _find_cli()
    if path is None:
        pytest.fail("no tetraspec binary: build it with `cargo build --release -p tetraspec-cli` or set TETRASPEC_CLI")

    def run(*args):
        r = subprocess.run([str(path), *map(str, args)], capture_output=True, text=True, cwd=REPO)
        if r.returncode != 0:
            raise AssertionError(f"tetraspec {' '.join(map(str, args))} failed: {r.stderr}")
        return r.stdout

    return run


@pytest.fixture(scope="session")
def up():
    return tetraspec.Upsampler()


@pytest.fixture(scope="session")
def sigmoid_table():
    """The default 64^3 sigmoid table, baked once for the session."""
    return tetraspec.Table.bake("sigmoid")


def pytest_terminal_summary(terminalreporter):
    if FIGURES:
        terminalreporter.section("tetraspec figures")
        for k, v in FIGURES.items():
            terminalreporter.write_line(f"{k}: {v}")
