"""``python -m helmsman.bench``: environment steps per second of Helmsman's single and
vector environments against a pure-numpy Mariner environment doing the same work per
step (ten RK4 substeps of the MSS Mariner, straight-line cross-track error, Gaussian
reward; ``helmsman/numpy_mariner.py``).

Every case runs on one thread of the calling process with the straight-line Mariner
(``make_env()``'s defaults) and random actions in [-1, 1]; Helmsman's episodes reset as
they end (the vector environment autoresets). Rates are env-steps per second of CPU time
of the process (per core, so that other load on the machine does not count) and per
second of wall-clock time. Prints a Markdown table.
"""

from __future__ import annotations

import argparse
import platform
import time

import numpy as np

from . import PathFollowingEnv, PathFollowingVectorEnv
from .numpy_mariner import NumpyMarinerEnv


def _rate(step, batch: int, seconds: float) -> tuple[float, float]:
    """Env-steps per CPU second and per wall-clock second of ``step()`` (each call
    advancing ``batch`` envs), run for at least ``seconds`` of CPU time."""
    step()  # warm-up
    calls, cpu0, wall0 = 0, time.process_time(), time.perf_counter()
    while True:
        for _ in range(10):
            step()
        calls += 10
        cpu = time.process_time() - cpu0
        if cpu >= seconds:
            return calls * batch / cpu, calls * batch / (time.perf_counter() - wall0)


def single_env(seconds: float) -> float:
    env = PathFollowingEnv()
    env.reset(seed=0)
    actions = np.random.default_rng(0).uniform(-1.0, 1.0, (4096, 1))
    k = [0]

    def step():
        k[0] = (k[0] + 1) % len(actions)
        _, _, terminated, truncated, _ = env.step(actions[k[0]])
        if terminated or truncated:
            env.reset()

    return _rate(step, 1, seconds)


def vector_env(n: int, seconds: float, infos: bool = True) -> float:
    envs = PathFollowingVectorEnv(n, infos=infos)
    envs.reset(seed=0)
    actions = np.random.default_rng(0).uniform(-1.0, 1.0, (16, n, 1))
    k = [0]

    def step():
        k[0] = (k[0] + 1) % len(actions)
        envs.step(actions[k[0]])

    return _rate(step, n, seconds)


def numpy_env(n: int | None, seconds: float) -> float:
    """``n = None``: one vessel in a 1-D state (the single-environment case)."""
    env = NumpyMarinerEnv(n)
    actions = np.random.default_rng(0).uniform(-1.0, 1.0, (16, n or 1))
    k = [0]

    def step():
        k[0] = (k[0] + 1) % len(actions)
        env.step(actions[k[0]])

    return _rate(step, n or 1, seconds)


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(prog="python -m helmsman.bench", description=__doc__.splitlines()[0])
    p.add_argument("--seconds", type=float, default=2.0, help="measuring time per case, s (default 2)")
    p.add_argument("--sizes", type=int, nargs="+", default=[1, 64, 1024],
                   help="vector sizes N (default 1 64 1024)")
    args = p.parse_args(argv)
    base = numpy_env(None, args.seconds)
    rows = [("numpy Mariner env (one vessel)", base),
            ("helmsman.PathFollowingEnv", single_env(args.seconds))]
    for n in args.sizes:
        if n > 1:
            rows.append((f"numpy Mariner env, batched (N = {n})", numpy_env(n, args.seconds)))
        rows.append((f"helmsman.PathFollowingVectorEnv (N = {n})", vector_env(n, args.seconds)))
        rows.append((f"helmsman.PathFollowingVectorEnv (N = {n}, infos=False)",
                     vector_env(n, args.seconds, infos=False)))
    print(f"# {platform.python_implementation()} {platform.python_version()}, "
          f"numpy {np.__version__}, one thread, {args.seconds:g} CPU s per case")
    print("| case | env-steps per CPU s | × numpy env (one vessel) | env-steps per wall s |")
    print("|---|---:|---:|---:|")
    for name, (cpu, wall) in rows:
        print(f"| {name} | {cpu:,.0f} | {cpu / base[0]:,.1f} | {wall:,.0f} |")


if __name__ == "__main__":
    main()
