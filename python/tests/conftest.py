"""Shared fixtures: the repository's folders, the CLI binary, a small scene."""

from __future__ import annotations

import json
import os
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def root() -> pathlib.Path:
    return ROOT


@pytest.fixture(scope="session")
def cli() -> pathlib.Path:
    """The dragonfire CLI the Python results are compared with."""
    path = pathlib.Path(os.environ.get("DRAGONFIRE_CLI", ROOT / "build" / "cli" / "dragonfire"))
    if not os.access(path, os.X_OK):
        pytest.skip(f"the CLI is not built at {path} (run scripts/build.sh, or set DRAGONFIRE_CLI)")
    return path


@pytest.fixture()
def small_scene() -> dict:
    """The campfire, shortened and lightened so a test runs in a second."""
    scene = json.loads((ROOT / "scenes" / "campfire.json").read_text())
    scene["frames"] = 6
    scene["fire"]["particles_per_segment"] = 400
    scene["render"]["width"] = 80
    scene["render"]["height"] = 60
    return scene
