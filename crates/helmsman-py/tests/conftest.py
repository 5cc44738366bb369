"""Shared fixtures of the Python tests (run by `cargo xtask test`, or by `pytest
crates/helmsman-py/tests` once the wheel is installed)."""

from __future__ import annotations

import itertools
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]
CONFIGS = ROOT / "configs" / "envs"

VESSELS = ("mariner", "tanker", "container")
PATHS = ("straight", "curved")
OBSERVATIONS = ("minimal", "extended")
COMBOS = list(itertools.product(VESSELS, PATHS, OBSERVATIONS))
OBS_DIM = {("straight", "minimal"): 6, ("straight", "extended"): 8,
           ("curved", "minimal"): 7, ("curved", "extended"): 9}


@pytest.fixture
def write_toml(tmp_path):
    """Writes a TOML text to a file and returns its path."""

    def write(text: str, name: str = "env.toml") -> Path:
        p = tmp_path / name
        p.write_text(text, encoding="utf-8")
        return p

    return write
