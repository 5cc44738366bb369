"""Helmsman for Python: marine path-following environments on a compiled Rust core.

- :func:`make_env` / :class:`PathFollowingEnv`: a ``gymnasium.Env``, registered as
  ``helmsman/PathFollowing-v0``.
- :func:`make_vec_env` / :class:`PathFollowingVectorEnv`: a ``gymnasium.vector.VectorEnv``
  stepping N environments in Rust per call (autoreset ``NEXT_STEP``).
- :class:`Mariner`, :class:`Tanker`, :class:`Container`: the MSS models
  (``derivatives(x, ui)``, ``rk4(x, ui, h, steps)``), in MSS order and units.
- :class:`LosAutopilot`: the classical baselines, LOS, ILOS or ALOS guidance with the
  pole-placed heading autopilot.

Errors of the Rust core are raised as :class:`ConfigError`, :class:`ActionError`
(both ``ValueError``), :class:`EpisodeError` or :class:`HelmsmanError` (``RuntimeError``)
with the Rust message.
"""

from __future__ import annotations

import gymnasium as gym

from ._core import (
    ActionError,
    ConfigError,
    Container,
    EpisodeError,
    HelmsmanError,
    LosAutopilot,
    Mariner,
    Tanker,
)
from .env import PathFollowingEnv, make_env
from .vector import PathFollowingVectorEnv, make_vec_env

ENV_ID = "helmsman/PathFollowing-v0"

if ENV_ID not in gym.registry:
    gym.register(
        id=ENV_ID,
        entry_point="helmsman.env:PathFollowingEnv",
        vector_entry_point="helmsman.vector:PathFollowingVectorEnv",
    )

__all__ = [
    "ENV_ID",
    "ActionError",
    "ConfigError",
    "Container",
    "EpisodeError",
    "HelmsmanError",
    "LosAutopilot",
    "Mariner",
    "PathFollowingEnv",
    "PathFollowingVectorEnv",
    "Tanker",
    "make_env",
    "make_vec_env",
]
