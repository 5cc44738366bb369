"""``render_mode="rgb_array"``: the frame of the path, the trail and the hull outline."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import helmsman

# The colours of the frame (crates/helmsman-py/src/render.rs).
SEA = (235, 243, 250)
PATH = (40, 40, 40)
TRAIL = (30, 110, 230)
HULL = (210, 40, 30)


def pixels(frame: np.ndarray, colour: tuple[int, int, int]) -> np.ndarray:
    """The (row, column) of every pixel of exactly `colour`."""
    return np.argwhere(np.all(frame == np.array(colour, dtype=np.uint8), axis=-1))


def test_metadata_lists_rgb_array_and_the_frame_rate_of_dt():
    assert helmsman.PathFollowingEnv.metadata["render_modes"] == ["rgb_array"]
    env = helmsman.make_env(render_mode="rgb_array")
    assert env.render_mode == "rgb_array"
    assert env.metadata["render_fps"] == 1.0  # dt = 1 s in the shipped environments
    assert gym.make("helmsman/PathFollowing-v0", render_mode="rgb_array").render_mode == "rgb_array"


def test_check_env_accepts_the_render_mode():
    # Through gymnasium.make, so that the checker also makes it anew per render mode.
    env = gym.make(helmsman.ENV_ID, vessel="container", path="curved",
                   render_mode="rgb_array").unwrapped
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env)
    others = [str(w.message) for w in caught if "infinity" not in str(w.message)]
    assert others == []


def test_frame_is_north_up_to_scale_with_path_trail_and_hull():
    # North along the straight training line (east = 0), starting 1500 m west of it; with
    # the rudder at zero the Mariner slowly turns to starboard, towards the line.
    env = helmsman.make_env(vessel="mariner", render_mode="rgb_array",
                            render_width=320, render_height=240)
    _, info = env.reset(seed=0, options={"start": (1000.0, -1500.0, 0.0)})
    first = env.render()
    assert first.shape == (240, 320, 3) and first.dtype == np.uint8
    for _ in range(200):
        _, _, terminated, truncated, info = env.step(np.zeros(1))
        assert not (terminated or truncated)
    frame = env.render()
    assert frame.shape == (240, 320, 3) and frame.dtype == np.uint8
    hull, path, trail = pixels(frame, HULL), pixels(frame, PATH), pixels(frame, TRAIL)
    assert len(hull) >= 10 and len(path) >= 100 and len(trail) >= 100
    assert len(pixels(frame, SEA)) > 0.8 * 240 * 320
    # The path is a vertical line (due north), east of (right of) the vessel.
    assert np.ptp(path[:, 1]) <= 2
    hull_row, hull_col = hull.mean(axis=0)
    path_col = path[:, 1].mean()
    assert path_col > hull_col
    # The vessel went north: it is above its trail.
    assert hull_row < trail[:, 0].mean()
    # One scale on both axes: pixel distances in the ratio of the metres travelled north
    # to the metres west of the line (both from the info).
    # (The trail's start is its lowest row; its end lies under the hull.)
    north_px = trail[:, 0].max() - hull_row
    east_px = path_col - hull_col
    metres_north = info["north"] - 1000.0
    metres_west = -info["east"]
    assert metres_north > 1000.0 and metres_west > 500.0
    assert east_px / north_px == pytest.approx(metres_west / metres_north, rel=0.05)


def test_curved_path_and_a_fresh_episode_start_a_new_trail():
    env = helmsman.make_env(vessel="tanker", path="curved", render_mode="rgb_array")
    env.reset(seed=1)
    for _ in range(200):
        env.step(np.array([0.3]))
    long_trail = len(pixels(env.render(), TRAIL))
    env.reset(seed=1)
    env.step(np.array([0.3]))
    assert len(pixels(env.render(), TRAIL)) < long_trail
    assert len(pixels(env.render(), HULL)) >= 10


def test_render_errors_and_no_render_mode():
    with pytest.raises(helmsman.ConfigError, match="render_mode"):
        helmsman.make_env(render_mode="human")
    with pytest.raises(helmsman.ConfigError, match="render_width"):
        helmsman.make_env(render_mode="rgb_array", render_width=8)
    with pytest.raises(helmsman.EpisodeError):
        helmsman.make_env(render_mode="rgb_array").render()
    env = helmsman.make_env()
    env.reset(seed=0)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert env.render() is None
    assert any("render_mode" in str(w.message) for w in caught)
