"""Bad input raises a Python exception carrying the Rust message; nothing crashes and a
rejected call leaves the episode as it was."""

from __future__ import annotations

import numpy as np
import pytest

import helmsman


@pytest.mark.parametrize("kwargs,field", [
    ({"vessel": "ferry"}, "vessel"),
    ({"path": "zigzag"}, "path"),
    ({"observation": "full"}, "observation"),
    ({"current": "strong"}, "current"),
    ({"current": (-1.0, 0.0)}, "current_speed"),
    ({"current": (0.5, float("nan"))}, "current_direction"),
    ({"max_steps": 0}, "max_steps"),
])
def test_bad_keywords_raise_config_error_naming_the_field(kwargs, field):
    with pytest.raises(helmsman.ConfigError, match=field) as e:
        helmsman.make_env(**kwargs)
    assert isinstance(e.value, ValueError)


def test_bad_vessel_lists_the_allowed_values():
    with pytest.raises(helmsman.ConfigError) as e:
        helmsman.make_env(vessel="ferry")
    assert str(e.value) == ('vessel = "ferry" is not allowed; expected one of '
                            '"mariner", "tanker", "container"')


@pytest.mark.parametrize("text,needle", [
    ("dt = -1.0\n", "dt = -1 is outside its allowed range: finite and > 0"),
    ("no_such_key = 1\n", "no_such_key"),
    ("[reward]\nsigma = 0.0\n", "sigma"),
    ("[spawn]\nalong_track = [0.5, 1.5]\n", "spawn.along_track"),
    ("vessel = 'ferry'\n", "ferry"),
    ("dt = \n", "TOML parse error"),
])
def test_bad_config_files_raise_config_error_with_the_rust_message(write_toml, text, needle):
    with pytest.raises(helmsman.ConfigError,
                       match="invalid (configuration|environment TOML)") as e:
        helmsman.make_env(config=write_toml(text))
    assert needle in str(e.value)


@pytest.mark.parametrize("kwargs", [
    {"vessel": "tanker"}, {"path": "curved"}, {"observation": "extended"},
    {"current": "random"}, {"current": (0.5, 0.0)}, {"max_steps": 10},
])
def test_keyword_settings_beside_a_config_file_are_refused_not_ignored(write_toml, kwargs):
    path = write_toml("max_steps = 50\n")
    with pytest.raises(helmsman.ConfigError, match=f"{next(iter(kwargs))}.*TOML file"):
        helmsman.make_env(config=path, **kwargs)
    assert "max_steps = 50" in helmsman.make_env(config=path).config_toml


def test_missing_config_file_raises_config_error(tmp_path):
    with pytest.raises(helmsman.ConfigError, match="no-such.toml"):
        helmsman.make_env(config=tmp_path / "no-such.toml")


@pytest.mark.parametrize("action,needle", [
    (np.array([0.1, 0.2]), "shape [2]"),
    (np.array(0.1), "shape []"),
    (np.zeros((1, 1)), "shape [1, 1]"),
    (np.array([np.nan]), "non-finite action[0] = NaN"),
    (np.array([np.inf]), "non-finite action[0] = inf"),
    ("left", "not a float array"),
])
def test_bad_actions_raise_action_error_and_leave_the_episode_unchanged(action, needle):
    env = helmsman.make_env()
    reference = helmsman.make_env()
    env.reset(seed=4)
    reference.reset(seed=4)
    with pytest.raises(helmsman.ActionError) as e:
        env.step(action)
    assert needle in str(e.value)
    assert isinstance(e.value, ValueError)
    after = env.step(np.array([0.25]))
    expect = reference.step(np.array([0.25]))
    assert np.array_equal(after[0], expect[0]) and after[1] == expect[1]


def test_step_before_reset_raises_episode_error():
    with pytest.raises(helmsman.EpisodeError, match="call reset first"):
        helmsman.make_env().step(np.zeros(1))


def test_bad_reset_options_raise():
    env = helmsman.make_env()
    with pytest.raises(helmsman.ConfigError, match="spawn"):
        env.reset(seed=0, options={"spawn": 1})
    with pytest.raises(helmsman.ConfigError, match=r"options\.start\.east = NaN"):
        env.reset(seed=0, options={"start": (0.0, float("nan"), 0.0)})
    with pytest.raises(helmsman.ConfigError, match="expected 3"):
        env.reset(seed=0, options={"start": (0.0, 1.0)})
    with pytest.raises(helmsman.ConfigError, match=r"options\.current\.speed = -0\.5"):
        env.reset(seed=0, options={"current": (-0.5, 0.0)})
    for bad in (0, -3, 2.5):
        with pytest.raises(helmsman.ConfigError, match="max_steps"):
            env.reset(seed=0, options={"max_steps": bad})


def test_reset_options_meet_the_bounds_of_make_env():
    # The same Rust checks as the configuration's current.speed, max_steps and spawn.
    env = helmsman.make_env()
    with pytest.raises(helmsman.ConfigError, match=r"current_speed|current\.speed"):
        helmsman.make_env(current=(1e6, 0.0))
    with pytest.raises(helmsman.ConfigError, match=r"options\.current\.speed = 1000000.*0 to 10 m/s"):
        env.reset(seed=0, options={"current": (1e6, 0.0)})
    with pytest.raises(helmsman.ConfigError, match="max_steps"):
        helmsman.make_env(max_steps=10**7)
    with pytest.raises(helmsman.ConfigError, match=r"options\.max_steps.*1 to 1 000 000"):
        env.reset(seed=0, options={"max_steps": 10**7})
    with pytest.raises(helmsman.ConfigError, match=r"options\.start.*max_cross_track"):
        env.reset(seed=0, options={"start": (0.0, 1e300, 0.0)})
    # Inside the bounds, all three are accepted.
    env.reset(seed=0, options={"current": (10.0, 0.0), "max_steps": 10**6, "start": (0.0, 50.0, 0.0)})


def test_render_mode_other_than_none_is_refused():
    with pytest.raises(helmsman.ConfigError, match="render_mode"):
        helmsman.make_env(render_mode="human")


def test_vector_env_rejects_bad_actions_before_stepping_any_env():
    envs = helmsman.make_vec_env(3)
    obs0, _ = envs.reset(seed=0)
    with pytest.raises(helmsman.ActionError, match=r"shape \[2, 1\]"):
        envs.step(np.zeros((2, 1)))
    bad = np.zeros((3, 1))
    bad[1, 0] = np.nan
    with pytest.raises(helmsman.ActionError, match="sub-environment 1"):
        envs.step(bad)
    # Nothing was stepped: the next step equals a fresh vector env's first step.
    fresh = helmsman.make_vec_env(3)
    fresh.reset(seed=0)
    assert np.array_equal(envs.step(np.zeros((3, 1)))[0], fresh.step(np.zeros((3, 1)))[0])


@pytest.mark.parametrize("n", [0, -2, 1.5, True, 10_001, 10**12])
def test_vector_env_rejects_bad_num_envs(n):
    with pytest.raises(helmsman.ConfigError, match="num_envs"):
        helmsman.make_vec_env(n)


def test_vector_env_above_the_memory_limit_is_a_config_error(monkeypatch):
    # The estimate is refused before anything is allocated, naming the figures.
    monkeypatch.setenv("HELMSMAN_MEMORY_LIMIT", "1")
    with pytest.raises(helmsman.ConfigError, match=r"make_vec_env\(3\).*memory limit"):
        helmsman.make_vec_env(3)
    monkeypatch.setenv("HELMSMAN_MEMORY_LIMIT", "lots")
    with pytest.raises(helmsman.ConfigError, match="HELMSMAN_MEMORY_LIMIT"):
        helmsman.make_vec_env(3)
    monkeypatch.setenv("HELMSMAN_MEMORY_LIMIT", "1G")
    assert helmsman.make_vec_env(3).num_envs == 3


def test_vector_env_rejects_bad_seed_lists_and_masks():
    envs = helmsman.make_vec_env(2)
    with pytest.raises(helmsman.ConfigError, match="seed has 3 entries"):
        envs.reset(seed=[1, 2, 3])
    with pytest.raises(helmsman.ConfigError, match="first reset"):
        envs.reset(seed=0, options={"reset_mask": np.array([True, False])})
    envs.reset(seed=0)
    with pytest.raises(helmsman.ConfigError, match="reset_mask"):
        envs.reset(options={"reset_mask": np.array([1, 0])})


def test_vector_step_before_reset_raises_episode_error():
    with pytest.raises(helmsman.EpisodeError, match="sub-environment 0"):
        helmsman.make_vec_env(2).step(np.zeros((2, 1)))
