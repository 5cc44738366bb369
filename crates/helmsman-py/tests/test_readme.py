"""The stepping example of the README's "Python" section runs as written."""

from __future__ import annotations

import re
import subprocess
import sys

import pytest

from conftest import ROOT


def python_blocks(section: str) -> list[str]:
    return re.findall(r"```python\n(.*?)```", section, flags=re.S)


def readme_blocks() -> list[str]:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    section = text.split("\n## Python\n", 1)[1].split("\n## ", 1)[0]
    return python_blocks(section)


def test_readme_stepping_example_runs():
    blocks = readme_blocks()
    assert len(blocks) == 2, "a stepping example and a Stable-Baselines3 example"
    stepping, sb3 = blocks
    assert len(stepping.strip().splitlines()) <= 12
    namespace: dict = {}
    exec(compile(stepping, "README.md", "exec"), namespace)
    assert namespace["steps"] > 0
    # The TD3 example needs stable-baselines3 (not a test dependency): only compiled.
    compile(sb3, "README.md", "exec")


def test_readme_stepping_example_passes_mypy_strict(tmp_path):
    pytest.importorskip("mypy", reason="mypy checks the package's type stubs")
    example = tmp_path / "example.py"
    example.write_text(readme_blocks()[0], encoding="utf-8")
    run = subprocess.run(
        [sys.executable, "-m", "mypy", "--strict", "--cache-dir", str(tmp_path / "cache"),
         str(example)],
        capture_output=True, text=True, check=False)
    assert run.returncode == 0, run.stdout + run.stderr
