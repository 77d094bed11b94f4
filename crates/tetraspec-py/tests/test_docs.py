"""The Python examples of the guide (docs/python.md) and of the README run as they are written."""

import os
import re

import pytest

from conftest import REPO

GUIDE = REPO / "docs" / "python.md"
BLOCKS = re.findall(r"```python\n(.*?)```", GUIDE.read_text(), flags=re.S)
README = REPO / "README.md"
README_BLOCKS = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)


def test_the_guide_has_examples():
    assert len(BLOCKS) >= 6


@pytest.mark.parametrize("k", range(len(BLOCKS)))
def test_guide_example_runs(k, monkeypatch):
    if "import colour" in BLOCKS[k]:
        pytest.importorskip("colour")
    monkeypatch.chdir(REPO)
    exec(compile(BLOCKS[k], f"{GUIDE}:example {k + 1}", "exec"), {"__name__": "guide_example"})


def test_the_readme_has_an_example():
    assert len(README_BLOCKS) >= 1


@pytest.mark.parametrize("k", range(len(README_BLOCKS)))
def test_readme_example_runs(k, monkeypatch, capsys):
    monkeypatch.chdir(REPO)
    exec(compile(README_BLOCKS[k], f"{README}:example {k + 1}", "exec"), {"__name__": "readme_example"})
