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


# Property-style: whatever is passed, the answer is a result or a Python exception
# (ValueError, which the package's ConfigError and ActionError are, TypeError, or
# OverflowError for an integer no Rust size holds), never a crash; a refused step
# leaves the episode steppable.

_GARBAGE = [
    None, "left", b"\x00", 1, 0.5, True, [0.1], [[0.1]], (0.1,), {"a": 1}, object(),
    np.array([1], dtype=np.int64), np.array([1 + 2j]), np.array([True]), np.array(["a"]),
    np.array([None], dtype=object), np.zeros(0), np.zeros(10**6), np.zeros((1, 1, 1)),
    np.array([-np.inf]), np.arange(4.0)[::2], np.array([0.1], dtype=np.float32),
    np.array([np.finfo(np.float64).max]), np.array([5e-324]),
]


def _random_action(rng):
    shape = tuple(int(n) for n in rng.integers(0, 4, size=rng.integers(0, 4)))
    dtype = rng.choice([np.float64, np.float32, np.int32, np.bool_, np.complex128, np.uint8])
    values = rng.choice([0.0, 0.3, -1.0, np.nan, np.inf, -np.inf, 1e300], size=shape)
    with np.errstate(all="ignore"):
        return values.astype(dtype) if dtype is not np.bool_ else values > 0


def test_a_complex_action_is_refused_not_cut_to_its_real_part():
    env = helmsman.make_env()
    env.reset(seed=0)
    for a in (np.array([0.1 + 0.5j]), [0.1 + 0j], np.zeros(1, dtype=np.complex64)):
        with pytest.raises(helmsman.ActionError, match="complex"):
            env.step(a)
    envs = helmsman.make_vec_env(2)
    envs.reset(seed=0)
    with pytest.raises(helmsman.ActionError, match="complex"):
        envs.step(np.zeros((2, 1), dtype=np.complex128))


@pytest.mark.parametrize("seed", range(3))
def test_any_action_is_stepped_or_refused_with_a_python_exception(seed):
    rng = np.random.default_rng(seed)
    env = helmsman.make_env()
    env.reset(seed=seed)
    actions = list(_GARBAGE) + [_random_action(rng) for _ in range(200)]
    for a in actions:
        try:
            _, reward, terminated, truncated, _ = env.step(a)
        except (ValueError, TypeError) as e:
            assert str(e), f"an empty message for {a!r}"
        else:
            assert np.isfinite(reward), f"{a!r} gave a non-finite reward"
            if terminated or truncated:
                env.reset(seed=seed)
        # Whatever came before, a good action steps.
        _, _, terminated, truncated, _ = env.step(np.array([0.0]))
        if terminated or truncated:
            env.reset(seed=seed)


@pytest.mark.parametrize("seed", range(3))
def test_any_vector_action_is_stepped_or_refused_with_a_python_exception(seed):
    rng = np.random.default_rng(100 + seed)
    envs = helmsman.make_vec_env(2)
    envs.reset(seed=seed)
    for a in list(_GARBAGE) + [_random_action(rng) for _ in range(200)]:
        try:
            envs.step(a)
        except (ValueError, TypeError) as e:
            assert str(e), f"an empty message for {a!r}"
        envs.step(np.zeros((2, 1)))


_VALUES = [None, "", "mariner", "straight", "minimal", "none", -1, 0, 1, 2.5, float("nan"),
           float("inf"), 10**30, True, [], [1.0], (1.0, 2.0), (1.0, 2.0, 3.0), {}, object(),
           b"x", "\x00", "x" * 10_000]


def test_any_make_env_keyword_value_gives_an_env_or_a_python_exception():
    keywords = ["vessel", "path", "observation", "current", "current_speed",
                "current_direction", "max_steps", "render_mode", "config", "no_such_keyword"]
    for k in keywords:
        for v in _VALUES:
            try:
                env = helmsman.make_env(**{k: v})
            except (ValueError, TypeError, OverflowError) as e:
                assert str(e), f"an empty message for {k}={v!r}"
            except OSError as e:  # a `config` path that cannot be opened
                assert k == "config", f"{k}={v!r}: {e!r}"
            else:
                env.reset(seed=0)
                env.step(np.array([0.0]))


@pytest.mark.parametrize("n", [2**31, 2**63, -(2**63), 2**64, float("inf"), float("nan"), "3", None])
def test_huge_or_odd_vector_sizes_are_python_exceptions(n):
    with pytest.raises((ValueError, TypeError, OverflowError)):
        helmsman.make_vec_env(n)
