"""Fixtures: the CLI binary of the same build (LEVYSIM_CLI, else build/levysim) and the
source tree's worlds, so the package is compared with the command line."""

import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def cli():
    path = pathlib.Path(os.environ.get("LEVYSIM_CLI", ROOT / "build" / "levysim"))
    if not path.exists():
        pytest.fail(f"no levysim CLI at {path} (set LEVYSIM_CLI)")

    def call(*args, check=True):
        return subprocess.run([str(path), *map(str, args)], capture_output=True, text=True,
                              check=check)

    return call


@pytest.fixture(scope="session")
def worlds():
    return ROOT / "worlds"
