"""Shared fixtures of the Python package's tests: the command line to compare with, and the
test data."""

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]
DATA = Path(__file__).resolve().parent / "data"


@pytest.fixture(scope="session")
def cli():
    """Runs the gaitlab command line (GAITLAB_BIN, or the workspace's target/release or
    target/debug build); its standard output."""
    candidates = [os.environ.get("GAITLAB_BIN")] + [
        str(ROOT / "target" / p / "gaitlab") for p in ("release", "debug")
    ]
    binary = next((c for c in candidates if c and Path(c).is_file()), None)
    assert binary, "no gaitlab binary: build it (cargo build -p gaitlab) or set GAITLAB_BIN"

    def run(*args: str) -> str:
        done = subprocess.run([binary, *args], capture_output=True, text=True, cwd=ROOT)
        assert done.returncode == 0, done.stderr
        return done.stdout

    return run


@pytest.fixture(scope="session")
def small_config() -> Path:
    return DATA / "small.toml"
