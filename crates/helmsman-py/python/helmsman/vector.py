"""The native vector environment :class:`PathFollowingVectorEnv`: N environments stepped
by the Rust core in one call per step."""

from __future__ import annotations

import os
from typing import Any, Sequence

import numpy as np
import numpy.typing as npt
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _core, _seeding
from ._core import ConfigError
from .env import ACTION_SPACE, Array, as_action, box, build_core, core_env_args, read_config


def _seed_list(seed: int | Sequence[int | None] | None, n: int) -> list[int | None]:
    if seed is None:
        return [None] * n
    if isinstance(seed, (int, np.integer)):
        return [int(seed) + i for i in range(n)]
    seeds = list(seed)
    if len(seeds) != n:
        raise ConfigError(f"seed has {len(seeds)} entries, expected num_envs = {n}")
    return seeds


class PathFollowingVectorEnv(VectorEnv[Array, Array, Array]):
    """``num_envs`` copies of :class:`helmsman.PathFollowingEnv` (same arguments) in one
    Rust object: ``step`` takes actions of shape (num_envs, 1) and returns numpy arrays
    (observations (num_envs, d) float64, rewards, terminations, truncations) with no
    per-environment Python work.

    Autoreset is ``AutoresetMode.NEXT_STEP`` (``metadata["autoreset_mode"]``): the call
    after a sub-environment terminates or truncates resets it, ignores its action and
    returns its first observation with reward 0 and both flags false. Seeds follow
    :class:`gymnasium.vector.SyncVectorEnv`: ``reset(seed=s)`` seeds sub-environment i
    with ``s + i``, and episodes are bit for bit those of a ``SyncVectorEnv`` over
    :class:`helmsman.PathFollowingEnv`. ``reset(options={"reset_mask": mask})`` resets
    only the masked sub-environments. ``infos`` follow Gymnasium's vector layout: for
    every numeric key of :class:`helmsman.PathFollowingEnv`'s ``info`` (all but ``state``,
    ``shaft_speed``, ``segment`` and ``termination``) an array over the sub-environments
    and its ``_key`` mask, true everywhere (on an autoreset call a sub-environment's info
    is that of its reset). ``infos=False`` returns empty dicts and spares their cost.
    """

    metadata: dict[str, Any] = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(self, num_envs: int = 1, vessel: str = "mariner", path: str = "straight",
                 observation: str = "minimal", current: Any = "none", *,
                 config: str | os.PathLike[str] | None = None, max_steps: int | None = None,
                 current_speed: float = 0.0, current_direction: float = 0.0,
                 render_mode: str | None = None, infos: bool = True) -> None:
        if render_mode is not None:
            raise ConfigError(f"render_mode = {render_mode!r} is not allowed; expected None")
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ConfigError(f"num_envs = {num_envs!r} is out of range; expected an integer from 1 to 10 000")
        single = build_core(vessel, path, observation, current, current_speed,
                            current_direction, config, max_steps)
        if config is not None:
            self._core = _core.VecEnv.from_toml(int(num_envs), read_config(config))
        else:
            args = core_env_args(vessel, path, observation, current, current_speed,
                                 current_direction)
            self._core = _core.VecEnv.from_keywords(int(num_envs), *args, max_steps=max_steps)
        self.num_envs = int(num_envs)
        self.render_mode = None
        self.single_observation_space = box(single.observation_low(), single.observation_high())
        self.single_action_space = ACTION_SPACE
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_names = single.observation_names()
        self._rngs: list[np.random.Generator | None] = [None] * self.num_envs
        self._autoreset = np.zeros(self.num_envs, dtype=bool)
        self._started = False
        self._infos = bool(infos)

    def _info(self) -> dict[str, Any]:
        return self._core.infos() if self._infos else {}

    def reset(self, *, seed: int | Sequence[int | None] | None = None,
              options: dict[str, Any] | None = None) -> tuple[Array, dict[str, Any]]:
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        if options:
            raise ConfigError(f"options {sorted(options)} are not allowed; expected only 'reset_mask'")
        if mask is None:
            mask = np.ones(self.num_envs, dtype=bool)
        else:
            mask = np.asarray(mask)
            if mask.dtype != np.bool_ or mask.shape != (self.num_envs,):
                raise ConfigError(f"reset_mask must be a bool array of shape ({self.num_envs},), "
                                  f"got {mask.dtype} {mask.shape}")
            if not self._started and not mask.all():
                raise ConfigError("the first reset must reset every sub-environment")
        if isinstance(seed, (int, np.integer)):
            self._np_random, self._np_random_seed = seeding.np_random(int(seed))
        seeds = np.zeros(self.num_envs, dtype=np.uint64)
        for i, s in enumerate(_seed_list(seed, self.num_envs)):
            if not mask[i]:
                continue
            if s is not None:
                self._rngs[i], _ = seeding.np_random(int(s))
                seeds[i] = int(s)
            else:
                if self._rngs[i] is None:
                    self._rngs[i], _ = seeding.np_random()
                seeds[i] = _seeding.draw(self._rngs[i])
        obs = self._core.reset(seeds, mask)
        self._autoreset[mask] = False
        self._started = True
        return obs, self._info()

    def step(self, actions: Any) -> tuple[Array, Array, npt.NDArray[np.bool_],
                                          npt.NDArray[np.bool_], dict[str, Any]]:
        seeds = np.zeros(self.num_envs, dtype=np.uint64)
        for i in np.flatnonzero(self._autoreset):
            seeds[i] = _seeding.draw(self._rngs[i])
        obs, rewards, terminated, truncated = self._core.step(
            as_action(actions), self._autoreset, seeds)
        self._autoreset = terminated | truncated
        return obs, rewards, terminated, truncated, self._info()


def make_vec_env(num_envs: int, vessel: str = "mariner", path: str = "straight",
                 observation: str = "minimal", current: Any = "none",
                 **kwargs: Any) -> PathFollowingVectorEnv:
    """``num_envs`` environments (1 to 10 000) of :func:`helmsman.make_env`'s arguments,
    stepped in Rust; a larger ``num_envs``, or one whose estimated memory exceeds the
    limit (16 GiB, ``HELMSMAN_MEMORY_LIMIT`` to change it), raises :class:`ConfigError`."""
    return PathFollowingVectorEnv(num_envs, vessel, path, observation, current, **kwargs)
