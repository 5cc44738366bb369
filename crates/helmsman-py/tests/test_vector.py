"""The native vector environment: Gymnasium's vector API, NEXT_STEP autoreset, shapes,
dtypes, and equality with gymnasium.vector.SyncVectorEnv over the single environment."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import data_equivalence
from gymnasium.utils.passive_env_checker import data_shares_objects
from gymnasium.vector import AutoresetMode, SyncVectorEnv

import helmsman

# Episodes that end often, both ways: |y_e| > 60 m terminates (spawned within 50 m with
# any heading, so some vessels leave the band within seconds), 12 steps truncate.
SHORT = """
max_steps = 12
[spawn]
max_distance = 50.0
[termination]
max_cross_track = 60.0
"""


def sync_reference(n, config):
    return SyncVectorEnv([lambda: helmsman.PathFollowingEnv(config=config) for _ in range(n)],
                         autoreset_mode=AutoresetMode.NEXT_STEP)


def test_declares_next_step_autoreset_and_batched_spaces():
    envs = helmsman.make_vec_env(4, vessel="container", path="curved", observation="extended")
    assert envs.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    assert isinstance(envs, gym.vector.VectorEnv)
    assert envs.num_envs == 4
    assert envs.single_observation_space.shape == (9,)
    assert envs.observation_space.shape == (4, 9)
    assert envs.action_space.shape == (4, 1)
    assert envs.single_action_space == helmsman.make_env().action_space


def test_step_returns_new_float64_and_bool_arrays_of_the_batch_shapes():
    envs = helmsman.make_vec_env(5, observation="extended", current="random")
    obs, infos = envs.reset(seed=0)
    assert obs.shape == (5, 8) and obs.dtype == np.float64 and obs in envs.observation_space
    assert {"y_e", "_y_e", "rudder_angle", "step", "episode_seed"} <= set(infos)
    assert infos["y_e"].shape == (5,) and infos["y_e"].dtype == np.float64
    assert infos["_y_e"].dtype == np.bool_ and infos["_y_e"].all()
    assert np.array_equal(infos["episode_seed"], np.arange(5))
    assert helmsman.make_vec_env(2, infos=False).reset(seed=0)[1] == {}
    envs.action_space.seed(0)
    previous = obs
    for _ in range(3):
        obs, rew, term, trunc, infos = envs.step(envs.action_space.sample())
        assert obs.shape == (5, 8) and obs.dtype == np.float64
        assert obs in envs.observation_space
        assert rew.shape == (5,) and rew.dtype == np.float64
        assert term.shape == trunc.shape == (5,) and term.dtype == trunc.dtype == np.bool_
        assert not data_shares_objects(obs, previous)
        previous = obs


def test_equals_sync_vector_env_bit_for_bit_across_autoresets(write_toml):
    config = write_toml(SHORT)
    n, steps = 6, 60
    ours = helmsman.PathFollowingVectorEnv(n, config=config)
    reference = sync_reference(n, config)
    o1, i1 = ours.reset(seed=42)
    o2, i2 = reference.reset(seed=42)
    assert np.array_equal(o1, o2)

    def same_infos(a, b):
        # every key of ours (arrays and masks) as the reference stacks it
        assert a.keys() <= b.keys()
        for key, value in a.items():
            assert np.array_equal(value, b[key]), key

    same_infos(i1, i2)
    rng = np.random.default_rng(0)
    ends = {"terminated": 0, "truncated": 0}
    for _ in range(steps):
        a = rng.uniform(-1.0, 1.0, size=(n, 1))
        r1 = ours.step(a)
        r2 = reference.step(a)
        for x, y in zip(r1[:4], r2[:4]):
            assert np.array_equal(x, y)
        same_infos(r1[4], r2[4])
        ends["terminated"] += int(r1[2].sum())
        ends["truncated"] += int(r1[3].sum())
    # The comparison covered both kinds of episode end and their autoresets.
    assert ends["terminated"] > 0 and ends["truncated"] > 0


def test_next_step_autoreset_ignores_the_action_and_returns_the_first_observation(write_toml):
    config = write_toml("max_steps = 2\n")
    envs = helmsman.PathFollowingVectorEnv(2, config=config)
    single = helmsman.PathFollowingEnv(config=config)
    envs.reset(seed=7)
    zero = np.zeros((2, 1))
    envs.step(zero)
    _, _, term, trunc, _ = envs.step(zero)
    assert trunc.tolist() == [True, True] and not term.any()
    # The ended sub-environments reset now: their (even NaN) actions are ignored.
    obs, rew, term, trunc, _ = envs.step(np.full((2, 1), np.nan))
    assert rew.tolist() == [0.0, 0.0] and not term.any() and not trunc.any()
    # Sub-environment 1 was seeded 8; its next episode is the single env's reset()
    # after reset(seed=8).
    single.reset(seed=8)
    expect, _ = single.reset()
    assert np.array_equal(obs[1], expect)
    # And the new episodes step normally.
    _, rew, term, trunc, _ = envs.step(zero)
    assert not trunc.any() and (rew >= 0).all()


def test_reset_mask_resets_only_the_masked_envs():
    envs = helmsman.make_vec_env(3)
    obs0, _ = envs.reset(seed=0)
    stepped, *_ = envs.step(np.zeros((3, 1)))
    obs, _ = envs.reset(seed=0, options={"reset_mask": np.array([False, True, False])})
    assert np.array_equal(obs[1], obs0[1])
    assert np.array_equal(obs[[0, 2]], stepped[[0, 2]])


def test_seed_lists_choose_each_sub_env_episode():
    envs = helmsman.make_vec_env(3)
    obs, _ = envs.reset(seed=[5, 9, 5])
    single = helmsman.make_env()
    assert np.array_equal(obs[0], single.reset(seed=5)[0])
    assert np.array_equal(obs[1], single.reset(seed=9)[0])
    assert np.array_equal(obs[2], obs[0])


def test_make_vec_uses_the_native_vector_env():
    envs = gym.make_vec(helmsman.ENV_ID, num_envs=3, vectorization_mode="vector_entry_point",
                        vessel="tanker", observation="extended")
    assert isinstance(envs.unwrapped, helmsman.PathFollowingVectorEnv)
    obs, _ = envs.reset(seed=1)
    assert obs.shape == (3, 8)


@pytest.mark.parametrize("vessel", ["mariner", "tanker", "container"])
def test_vector_rows_equal_single_envs_on_the_same_seeds(vessel):
    envs = helmsman.make_vec_env(2, vessel=vessel, path="curved")
    single = [helmsman.make_env(vessel=vessel, path="curved") for _ in range(2)]
    obs, _ = envs.reset(seed=100)
    for i, e in enumerate(single):
        assert data_equivalence(obs[i], e.reset(seed=100 + i)[0], exact=True)
    for k in range(20):
        a = np.array([[np.sin(k / 3.0)], [-0.5]])
        obs, rew, *_ = envs.step(a)
        for i, e in enumerate(single):
            o, r, *_ = e.step(a[i])
            assert np.array_equal(obs[i], o) and rew[i] == r


def test_gymnasium_episode_statistics_see_whole_episodes(write_toml):
    # RecordEpisodeStatistics reads metadata["autoreset_mode"]; with NEXT_STEP honoured
    # every recorded episode of a 4-step budget is 4 steps long, and its return is the
    # sum of that episode's rewards.
    config = write_toml("max_steps = 4\n")
    envs = gym.wrappers.vector.RecordEpisodeStatistics(
        helmsman.PathFollowingVectorEnv(3, config=config))
    envs.reset(seed=0)
    returns = np.zeros(3)
    recorded = []
    for _ in range(14):
        _, rew, term, trunc, infos = envs.step(np.zeros((3, 1)))
        returns += rew
        if "episode" in infos:
            done = infos["_episode"]
            assert infos["episode"]["l"][done].tolist() == [4] * int(done.sum())
            np.testing.assert_allclose(infos["episode"]["r"][done], returns[done], rtol=1e-12)
            recorded.append(int(done.sum()))
        returns[term | trunc] = 0.0
    assert sum(recorded) == 9  # episodes ending at steps 4, 9, 14 (a reset step between)
