"""An episode stepped from Python equals the same episode stepped by the Rust core in a
plain Rust loop (`helmsman._core.rollout`, `PathFollowingEnv::reset` and `step` with no
Python in between), bit for bit: observations, raw states, rewards and flags."""

from __future__ import annotations

import numpy as np
import pytest

import helmsman
from helmsman import _core
from conftest import COMBOS


def python_episode(env, seed, actions):
    obs, info = env.reset(seed=seed)
    out = {"obs": [obs], "state": [info["state"]], "reward": [], "terminated": [], "truncated": []}
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(np.array([a]))
        for key, value in zip(out, (obs, info["state"], reward, terminated, truncated)):
            out[key].append(value)
        if terminated or truncated:
            break
    return {k: np.array(v) for k, v in out.items()}


@pytest.mark.parametrize("vessel,path,observation", COMBOS)
def test_python_episode_equals_rust_episode(vessel, path, observation):
    env = helmsman.make_env(vessel=vessel, path=path, observation=observation, current="random")
    # Rudder sweeps with some out-of-range (clipped) commands.
    actions = 1.2 * np.sin(np.arange(300) / 17.0)
    seed = 1234
    ours = python_episode(env, seed, actions)
    rust = _core.rollout(env.config_toml, seed, actions)
    assert ours.keys() == rust.keys()
    for key in ours:
        assert ours[key].shape == rust[key].shape, key
        assert ours[key].dtype == rust[key].dtype, key
        assert np.array_equal(ours[key], rust[key]), key
    assert len(rust["reward"]) > 50


def test_rollout_stops_at_the_end_of_an_episode():
    env = helmsman.make_env(max_steps=7)
    rust = _core.rollout(env.config_toml, 3, np.zeros(20))
    assert rust["reward"].shape == (7,)
    assert rust["truncated"].tolist() == [False] * 6 + [True]


def test_vector_env_row_equals_rust_episode():
    envs = helmsman.make_vec_env(4, vessel="tanker", observation="extended", current="random")
    single = helmsman.make_env(vessel="tanker", observation="extended", current="random")
    actions = 0.8 * np.cos(np.arange(120) / 9.0)
    envs.reset(seed=20)
    rows = []
    for a in actions:
        obs, *_ = envs.step(np.full((4, 1), a))
        rows.append(obs[2])
    rust = _core.rollout(single.config_toml, 22, actions)
    assert np.array_equal(np.array(rows), rust["obs"][1:])
