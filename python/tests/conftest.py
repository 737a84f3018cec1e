"""Shared paths and helpers of the cavf Python tests."""

import os
import pathlib
import shutil

import pytest

# CavfEnv's "human" render mode opens a pygame window: in the tests, on SDL's dummy display.
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")

ROOT = pathlib.Path(__file__).resolve().parents[2]
WORLDS = ROOT / "worlds"
BAD_WORLDS = ROOT / "tests" / "bad_worlds"


def cli_binary():
    """The CLI built by `cargo test --release` (or on PATH), or None."""
    built = ROOT / "target" / "release" / "cavf"
    if built.exists():
        return str(built)
    return shutil.which("cavf")


@pytest.fixture
def cli():
    path = cli_binary()
    if path is None:
        pytest.skip("the cavf CLI is not built (cargo test --release builds it)")
    return path
