"""The trainer comparison's Python runners (``crates/helmsman-py/benches``, run by
``cargo xtask bench trainers``): their arguments, bounds and training-episode seeds, all
without torch (the bench itself is not run here)."""

from __future__ import annotations

import importlib
import sys

import pytest

from conftest import ROOT

BENCHES = ROOT / "crates" / "helmsman-py" / "benches"


@pytest.fixture(scope="module")
def common():
    sys.path.insert(0, str(BENCHES))
    try:
        yield importlib.import_module("td3_common")
    finally:
        sys.path.remove(str(BENCHES))


def test_cleanrl_script_parses_the_shared_arguments(common):
    sys.path.insert(0, str(BENCHES))
    try:
        cleanrl = importlib.import_module("td3_cleanrl")
    finally:
        sys.path.remove(str(BENCHES))
    assert "torch" not in vars(cleanrl)  # imported only when training starts
    a = common.parse_args(["--net", "64-64", "--seed", "3", "--steps", "900",
                           "--learning-starts", "100", "--timing-warmup", "50",
                           "--batch-size", "32", "--lr", "3e-4"], "test")
    assert (a.net, a.seed, a.steps, a.learning_starts, a.batch_size, a.lr) == (
        (64, 64), 3, 900, 100, 32, 3e-4)
    assert common.timed_steps(a) == 750
    assert common.parse_args([], "test") == common.Args()


@pytest.mark.parametrize("argv", [
    ["--net", "400x300"], ["--net", "0-300"], ["--steps", "0"], ["--lr", "nan"],
    ["--tau", "2"], ["--seed", "-1"], ["--policy-delay", "0"],
    ["--steps", "700"],                 # 500 random + 200 warm-up steps leave none to time
    ["--batch-size", "600"],            # more than the 500 random steps hold
])
def test_bad_arguments_are_refused(common, argv, capsys):
    with pytest.raises(SystemExit) as e:
        common.parse_args(argv, "test")
    assert e.value.code == 2
    assert "error" in capsys.readouterr().err


def test_training_episodes_follow_the_seed(common):
    args = common.parse_args(["--seed", "2", "--env", str(ROOT / "configs" / "envs" / "straight-minimal.toml")], "test")
    env = common.make_env(args)
    # The caller's seed is ignored: episode k of seed 2 is the environment's 2·10⁶ + k.
    got = [env.reset(seed=99)[1]["episode_seed"] for _ in range(3)]
    assert got == [2_000_000, 2_000_001, 2_000_002]
