"""The single environment: Gymnasium's checker, spaces, seeding, info and options."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import helmsman
from conftest import COMBOS, CONFIGS, OBS_DIM


@pytest.mark.parametrize("vessel,path,observation", COMBOS)
def test_check_env_passes_for_every_vessel_path_and_observation(vessel, path, observation):
    env = helmsman.make_env(vessel=vessel, path=path, observation=observation, current="random")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env, skip_render_check=True)
    # The only warnings allowed: the unbounded (±∞) rates and speeds of the observation.
    others = [str(w.message) for w in caught if "infinity" not in str(w.message)]
    assert others == []
    assert env.observation_space.shape == (OBS_DIM[(path, observation)],)
    assert env.observation_space.dtype == np.float64
    assert env.action_space.shape == (1,)
    assert (env.action_space.low[0], env.action_space.high[0]) == (-1.0, 1.0)


def test_gymnasium_make_builds_the_registered_env():
    env = gym.make("helmsman/PathFollowing-v0", vessel="tanker", path="curved",
                   observation="extended", current="none")
    assert env.spec.id == helmsman.ENV_ID
    assert isinstance(env.unwrapped, helmsman.PathFollowingEnv)
    obs, info = env.reset(seed=3)
    assert obs.shape == (9,)
    assert info["state"].shape == (8,)  # tanker: u v r x y psi delta n
    obs, reward, terminated, truncated, info = env.step(np.array([0.2]))
    assert obs in env.observation_space
    assert isinstance(reward, float) and not terminated and not truncated


def test_observation_components_are_the_documented_quantities():
    # straight-minimal: [y_e, ẏ_e, ψ̃, r, u, v] (crate docs of helmsman-env)
    env = helmsman.make_env(vessel="mariner", path="straight", observation="minimal")
    obs, info = env.reset(seed=11)
    for _ in range(5):
        obs, _, _, _, info = env.step(np.array([0.3]))
    expect = [info["y_e"], info["y_e_dot"], info["heading_error"], info["r"], info["u"], info["v"]]
    assert obs.tolist() == expect
    assert env.observation_names == ["y_e", "y_e_dot", "psi_tilde", "r", "u", "v"]
    assert info["state"].shape == (len(env.state_names),)
    # Mariner's raw state: u is the perturbation about U0 = 7.7175 m/s.
    assert info["state"][0] + 7.7175 == pytest.approx(info["u"], abs=1e-12)
    assert info["north"] == info["state"][3] and info["east"] == info["state"][4]


def test_start_option_places_the_vessel_by_hand():
    # The shipped straight path runs due north from (0, 0): a vessel 100 m east of it,
    # heading north, is 100 m to starboard: y_e = +100 m, ψ̃ = 0.
    env = helmsman.make_env()
    obs, info = env.reset(seed=0, options={"start": (500.0, 100.0, 0.0), "current": (0.5, 1.0)})
    assert info["y_e"] == pytest.approx(100.0, abs=1e-9)
    assert info["heading_error"] == 0.0
    assert (info["north"], info["east"]) == (500.0, 100.0)
    assert (info["current_speed"], info["current_direction"]) == (0.5, 1.0)
    assert obs[0] == pytest.approx(100.0, abs=1e-9)


def test_seeds_select_episodes_like_the_rust_reset():
    a = helmsman.make_env(seed=5)
    b = helmsman.make_env()
    obs_a, info_a = a.reset()
    obs_b, info_b = b.reset(seed=5)
    assert np.array_equal(obs_a, obs_b) and info_a["episode_seed"] == 5
    obs_c, _ = b.reset(seed=6)
    assert not np.array_equal(obs_b, obs_c)
    # reset() without a seed continues deterministically from the last seed.
    b.reset(seed=5)
    a.reset(seed=5)
    assert np.array_equal(a.reset()[0], b.reset()[0])


def test_time_limit_truncates_and_the_ended_episode_refuses_steps():
    env = helmsman.make_env(max_steps=3)
    env.reset(seed=1)
    flags = [env.step(np.zeros(1))[2:4] for _ in range(3)]
    assert flags == [(False, False), (False, False), (False, True)]
    with pytest.raises(helmsman.EpisodeError, match="reset"):
        env.step(np.zeros(1))
    _, info = env.reset(seed=1, options={"max_steps": 1})
    assert env.step(np.zeros(1))[3] is True


def test_config_file_builds_the_same_env_as_keywords():
    from_file = helmsman.make_env(config=CONFIGS / "curved-extended.toml")
    from_keywords = helmsman.make_env(vessel="mariner", path="curved", observation="extended")
    assert from_file.observation_space == from_keywords.observation_space
    assert from_file.config_toml == from_keywords.config_toml
    assert np.array_equal(from_file.reset(seed=2)[0], from_keywords.reset(seed=2)[0])


def test_tanker_curved_uses_the_thesis_scaled_spline():
    env = helmsman.make_env(vessel="tanker", path="curved")
    assert "scale = 2.0" in env.config_toml
    assert "scale = 1.0" in helmsman.make_env(vessel="mariner", path="curved").config_toml


def test_clipped_actions_are_flagged():
    env = helmsman.make_env()
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.array([1.5]))
    assert info["action_clipped"] and info["clipped_actions"] == 1
    assert info["rudder_command"] == pytest.approx(np.deg2rad(40.0))


def test_table2_keyword_is_the_straight_benchmark_path():
    # The thesis's Table 2 waypoints (north, east), m: the first segment starts at
    # (0, 600) and heads south-west, so from the NED origin heading north the path angle is
    # that segment's direction, atan2(-4680 - 600, -3880 - 0).
    env = helmsman.make_env(vessel="tanker", path="table2")
    _, info = env.reset(seed=0, options={"start": (0.0, 0.0, 0.0)})
    assert info["gamma_p"] == pytest.approx(np.arctan2(-4680.0 - 600.0, -3880.0))
    assert 'builtin = "table2"' in env.config_toml
    assert 'shape = "straight"' in env.config_toml
    assert env.observation_space.shape == (6,)
    with pytest.raises(helmsman.ConfigError, match="table2"):
        helmsman.make_env(path="table9")
