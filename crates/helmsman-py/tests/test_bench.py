"""`python -m helmsman.bench` runs and prints its table (speed itself is not asserted)."""

from __future__ import annotations

import numpy as np

from helmsman import bench
from helmsman.numpy_mariner import NumpyMarinerEnv


def test_bench_prints_a_row_per_case(capsys):
    bench.main(["--seconds", "0.02", "--sizes", "1", "3"])
    lines = capsys.readouterr().out.strip().splitlines()
    rows = [line for line in lines if line.startswith("| ") and "---" not in line][1:]
    names = [r.split(" | ")[0][2:] for r in rows]
    assert names == ["numpy Mariner env (one vessel)", "helmsman.PathFollowingEnv",
                     "helmsman.PathFollowingVectorEnv (N = 1)",
                     "helmsman.PathFollowingVectorEnv (N = 1, infos=False)",
                     "numpy Mariner env, batched (N = 3)",
                     "helmsman.PathFollowingVectorEnv (N = 3)",
                     "helmsman.PathFollowingVectorEnv (N = 3, infos=False)"]
    assert rows[0].split(" | ")[2] == "1.0"


def test_numpy_env_batch_rows_equal_single_vessels():
    batch = NumpyMarinerEnv(3, seed=4)
    singles = []
    for i in range(3):
        e = NumpyMarinerEnv(None)
        e.x = batch.x[i].copy()
        singles.append(e)
    a = np.array([0.3, -0.7, 1.5])
    for _ in range(5):
        obs, rew = batch.step(a)
        for i, e in enumerate(singles):
            o, r = e.step(a[i:i + 1])
            np.testing.assert_allclose(obs[i], o, rtol=1e-12, atol=1e-9)
            assert abs(rew[i] - r) < 1e-12
