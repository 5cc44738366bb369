"""Episode seeds: how a Gymnasium seed becomes the Rust core's ``u64`` episode seed.

``reset(seed=s)`` runs the Rust episode of seed ``s`` exactly (the episode that
``PathFollowingEnv::reset(s)`` gives in Rust) and seeds ``np_random`` with ``s``;
``reset()`` without a seed draws the episode seed from ``np_random``. The vector
environment does the same per sub-environment, so it reproduces
``gymnasium.vector.SyncVectorEnv`` over :class:`helmsman.PathFollowingEnv` exactly.
"""

from __future__ import annotations

import numpy as np

SEED_BOUND = 2**63


def draw(rng: np.random.Generator) -> int:
    """The next episode seed from a generator."""
    return int(rng.integers(0, SEED_BOUND))
