"""Fixtures of the Python package's tests: a small packing made once, the CLI binary."""

import os
import shutil
from pathlib import Path

import pytest

import polydem


@pytest.fixture(scope="session")
def packing_200(tmp_path_factory) -> Path:
    """A 200-grain sample (20 × 10 mean diameters, seed 9), generated and written once."""
    path = tmp_path_factory.mktemp("packing") / "p200.json"
    polydem.generate(particles=200, width=20, height=10, seed=9).write(path)
    return path


@pytest.fixture(scope="session")
def cli() -> str:
    """The `polydem` command line built from the same tree (POLYDEM_BIN, else on the PATH)."""
    binary = os.environ.get("POLYDEM_BIN") or shutil.which("polydem")
    if not binary:
        pytest.skip("set POLYDEM_BIN to the polydem binary (the CI does) to compare with the CLI")
    return binary
