"""The stepping example of the README's "Python" section runs as written."""

from __future__ import annotations

import re

from conftest import ROOT


def python_blocks(section: str) -> list[str]:
    return re.findall(r"```python\n(.*?)```", section, flags=re.S)


def test_readme_stepping_example_runs():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    section = text.split("\n## Python\n", 1)[1].split("\n## ", 1)[0]
    blocks = python_blocks(section)
    assert len(blocks) == 2, "a stepping example and a Stable-Baselines3 example"
    stepping, sb3 = blocks
    assert len(stepping.strip().splitlines()) <= 12
    namespace: dict = {}
    exec(compile(stepping, "README.md", "exec"), namespace)
    assert namespace["steps"] > 0
    # The TD3 example needs stable-baselines3 (not a test dependency): only compiled.
    compile(sb3, "README.md", "exec")
