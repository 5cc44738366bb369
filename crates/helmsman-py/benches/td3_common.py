"""What the Python runners of ``cargo xtask bench trainers`` share with each other and with
Helmsman's runner (``crates/helmsman-ddpg/benches/trainers.rs``): the arguments and their
bounds, the environment, the episode seeds, the evaluation and the result line.

The schedule is the same for every trainer: the first ``--learning-starts`` steps take
uniform random actions in [-1, 1]; from then on the action is the actor's plus Gaussian
noise of standard deviation ``--exploration-noise``, clipped to [-1, 1], and every step
makes one TD3 update (both critics; the actor and the targets every
``--policy-delay``-th update). Training episode k of seed s starts from the environment's
episode ``s * 10**6 + k``; the evaluation runs the greedy actor on episodes
``10**12 + k``, the same for every seed and trainer. The rate counts the steps after the
first ``--learning-starts + --timing-warmup``, per second of the process's CPU time
(``steps_per_s``) and of wall time (``wall_steps_per_s``).

Nothing here imports torch, so the argument parsing can be tested without it.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from dataclasses import dataclass
from typing import Any, Callable, Sequence

import gymnasium as gym
import numpy as np

EVAL_SEED_BASE = 10**12
TRAIN_SEED_STRIDE = 10**6


@dataclass(frozen=True)
class Args:
    """The runner's arguments (the same set as Helmsman's runner)."""

    env: str = "configs/envs/straight-minimal.toml"
    """environment configuration (TOML)"""
    net: tuple[int, int] = (400, 300)
    """hidden widths of actor and critics"""
    seed: int = 1
    steps: int = 3000
    """environment steps of training"""
    learning_starts: int = 500
    """steps of uniform random actions before the first update"""
    timing_warmup: int = 200
    """steps after learning_starts that the rate leaves out"""
    batch_size: int = 64
    lr: float = 1e-3
    """Adam learning rate of actor and critics"""
    tau: float = 0.005
    gamma: float = 0.99
    exploration_noise: float = 0.1
    policy_noise: float = 0.2
    noise_clip: float = 0.5
    policy_delay: int = 2
    eval_episodes: int = 3


def _net(text: str) -> tuple[int, int]:
    try:
        a, b = (int(v) for v in text.split("-"))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{text!r}: expected two widths H1-H2 from 1 to 4096, e.g. 400-300") from None
    if not (1 <= a <= 4096 and 1 <= b <= 4096):
        raise argparse.ArgumentTypeError(
            f"{text!r}: expected two widths H1-H2 from 1 to 4096, e.g. 400-300")
    return a, b


def _bounded(kind: type, lo: float, hi: float) -> Callable[[str], Any]:
    def parse(text: str) -> Any:
        try:
            v = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a valid value") from None
        if not (np.isfinite(v) and lo <= v <= hi):
            raise argparse.ArgumentTypeError(f"{text} is out of range [{lo}, {hi}]")
        return v
    return parse


def parse_args(argv: Sequence[str] | None, description: str) -> Args:
    """Parses and checks the arguments (errors exit with argparse's usage message)."""
    d = Args()
    p = argparse.ArgumentParser(description=description)
    p.add_argument("--env", default=d.env)
    p.add_argument("--net", type=_net, default=d.net)
    p.add_argument("--seed", type=_bounded(int, 0, 999_999), default=d.seed)
    p.add_argument("--steps", type=_bounded(int, 1, 1_000_000), default=d.steps)
    p.add_argument("--learning-starts", type=_bounded(int, 0, 1_000_000), default=d.learning_starts)
    p.add_argument("--timing-warmup", type=_bounded(int, 0, 1_000_000), default=d.timing_warmup)
    p.add_argument("--batch-size", type=_bounded(int, 1, 65_536), default=d.batch_size)
    p.add_argument("--lr", type=_bounded(float, 1e-8, 1.0), default=d.lr)
    p.add_argument("--tau", type=_bounded(float, 0.0, 1.0), default=d.tau)
    p.add_argument("--gamma", type=_bounded(float, 0.0, 1.0), default=d.gamma)
    p.add_argument("--exploration-noise", type=_bounded(float, 0.0, 10.0),
                   default=d.exploration_noise)
    p.add_argument("--policy-noise", type=_bounded(float, 0.0, 10.0), default=d.policy_noise)
    p.add_argument("--noise-clip", type=_bounded(float, 0.0, 10.0), default=d.noise_clip)
    p.add_argument("--policy-delay", type=_bounded(int, 1, 1000), default=d.policy_delay)
    p.add_argument("--eval-episodes", type=_bounded(int, 1, 1000), default=d.eval_episodes)
    ns = p.parse_args(argv)
    if ns.learning_starts < ns.batch_size:
        p.error(f"--learning-starts {ns.learning_starts} is below --batch-size "
                f"{ns.batch_size}: the first update needs a full batch")
    if ns.learning_starts + ns.timing_warmup >= ns.steps:
        p.error(f"--learning-starts {ns.learning_starts} + --timing-warmup "
                f"{ns.timing_warmup} leave no timed steps of --steps {ns.steps}")
    return Args(**vars(ns))


class EpisodeSeeds(gym.Wrapper):
    """Resets episode k with seed ``base + k``, whatever seed the caller passes, so that
    every trainer sees the same sequence of training episodes."""

    def __init__(self, env: gym.Env, base: int) -> None:
        super().__init__(env)
        self._base, self._k = base, 0

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        seed = self._base + self._k
        self._k += 1
        return self.env.reset(seed=seed, options=options)


def make_env(args: Args) -> gym.Env:
    """``helmsman/PathFollowing-v0`` from the configuration file, with the seed's
    training episodes."""
    import helmsman

    env = gym.make(helmsman.ENV_ID, config=args.env)
    return EpisodeSeeds(env, args.seed * TRAIN_SEED_STRIDE)


def evaluate(args: Args, act: Callable[[np.ndarray], np.ndarray]) -> tuple[float, float]:
    """Mean undiscounted return of the greedy policy ``act`` over the evaluation
    episodes, and the mean |a| of its actions (1: always hard over)."""
    import helmsman

    env = gym.make(helmsman.ENV_ID, config=args.env)
    total, abs_sum, steps = 0.0, 0.0, 0
    for k in range(args.eval_episodes):
        obs, _ = env.reset(seed=EVAL_SEED_BASE + k)
        while True:
            action = np.asarray(act(obs), dtype=np.float64)
            obs, reward, terminated, truncated, _ = env.step(action)
            total += float(reward)
            abs_sum += float(np.abs(action).mean())
            steps += 1
            if terminated or truncated:
                break
    return total / args.eval_episodes, abs_sum / steps


class Timer:
    """CPU and wall time from ``start()`` to ``stop()``."""

    def __init__(self) -> None:
        self.cpu0 = self.wall0 = None
        self.cpu = self.wall = float("nan")

    def start(self) -> None:
        self.cpu0, self.wall0 = time.process_time(), time.perf_counter()

    def stop(self) -> None:
        if self.cpu0 is None:
            raise RuntimeError("the timing never started")
        self.cpu = time.process_time() - self.cpu0
        self.wall = time.perf_counter() - self.wall0


def timed_steps(args: Args) -> int:
    return args.steps - args.learning_starts - args.timing_warmup


def result_line(name: str, args: Args, timer: Timer, evaluation: tuple[float, float]) -> str:
    """The line Helmsman's runner prints too (``evaluation``: what :func:`evaluate`
    returns)."""
    n = timed_steps(args)
    eval_return, eval_abs_action = evaluation
    return (f"result trainer={name} net={args.net[0]}-{args.net[1]} seed={args.seed} "
            f"steps={args.steps} timed_steps={n} cpu_s={timer.cpu:.3f} wall_s={timer.wall:.3f} "
            f"steps_per_s={n / timer.cpu:.1f} wall_steps_per_s={n / timer.wall:.1f} "
            f"return={eval_return:.3f} eval_abs_action={eval_abs_action:.3f}")


def versions(**extra: str) -> str:
    """``versions python=... numpy=... gymnasium=... helmsman=...`` plus ``extra``."""
    from importlib import metadata

    try:
        helmsman_version = metadata.version("helmsman-marine")
    except metadata.PackageNotFoundError:
        helmsman_version = "unknown"
    parts = {"python": sys.version.split()[0], "numpy": np.__version__,
             "gymnasium": gym.__version__, "helmsman": helmsman_version, **extra}
    return "versions " + " ".join(f"{k}={v}" for k, v in parts.items())


def import_torch(threads: int = 1):
    """torch on one intra-op thread. Lazy symbol binding, so that the CUDA entry points
    the CPU path never calls need not resolve (the bench may run on stand-ins for the
    wheel's CUDA libraries)."""
    flags = sys.getdlopenflags()
    sys.setdlopenflags(os.RTLD_LAZY | os.RTLD_GLOBAL)
    try:
        import torch
    finally:
        sys.setdlopenflags(flags)
    torch.set_num_threads(threads)
    return torch
