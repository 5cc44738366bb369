"""A pure-numpy Mariner path-following environment: the baseline of ``helmsman.bench``.

It does the same work per step as Helmsman's Rust environment with the default
straight-line configuration: the Mariner of MSS ``mariner.m`` in still water, ten RK4
substeps of 0.1 s per 1 s control step, the cross-track error to a straight line due
north and the Gaussian path reward (σ = 10 m). It is written the way a pure-Python
marine environment is written (numpy arrays, one vessel or a batch of vessels in one
array), to measure what a compiled core buys. It is also an independent check of the
Rust model: ``tests/test_vessel_los.py`` compares :func:`derivatives` with
``helmsman.Mariner().derivatives`` to rounding.

State ``x = [u v r x y psi delta]`` (u: perturbation of the surge speed about
U0 = 7.7175 m/s), input ``delta_c`` in rad; SI units, radians.
"""

from __future__ import annotations

import math

import numpy as np

LENGTH = 160.93
U0 = 7.7175
RUDDER_LIMIT = np.deg2rad(40.0)
RUDDER_RATE_LIMIT = np.deg2rad(5.0)

# Nondimensional hydrodynamic derivatives of mariner.m (Chislett & Strøm-Tejsen 1965).
M, IZ, XG = 798e-5, 39.2e-5, -0.023
X_UDOT, X_U, X_UU, X_UUU, X_VV, X_RR = -42e-5, -184e-5, -110e-5, -215e-5, -899e-5, 18e-5
X_DD, X_UDD, X_RV, X_VD, X_UVD = -95e-5, -190e-5, 798e-5, 93e-5, 93e-5
Y_VDOT, Y_RDOT, Y_V, Y_R, Y_VVV, Y_VVR = -748e-5, -9.354e-5, -1160e-5, -499e-5, -8078e-5, 15356e-5
Y_VU, Y_RU, Y_D, Y_DDD, Y_UD, Y_UUD = -1160e-5, -499e-5, 278e-5, -90e-5, 556e-5, 278e-5
Y_VDD, Y_VVD, Y_0, Y_0U, Y_0UU = -4e-5, 1190e-5, -4e-5, -8e-5, -4e-5
N_VDOT, N_RDOT, N_V, N_R, N_VVV, N_VVR = 4.646e-5, -43.8e-5, -264e-5, -166e-5, 1636e-5, -5483e-5
N_VU, N_RU, N_D, N_DDD, N_UD, N_UUD = -264e-5, -166e-5, -139e-5, 45e-5, -278e-5, -139e-5
N_VDD, N_VVD, N_0, N_0U, N_0UU = 13e-5, -489e-5, 3e-5, 6e-5, 3e-5
M11 = M - X_UDOT
M22 = M - Y_VDOT
M23 = M * XG - Y_RDOT
M32 = M * XG - N_VDOT
M33 = IZ - N_RDOT
DET = M22 * M33 - M23 * M32


def _clip_scalar(a: float, lo: float, hi: float) -> float:
    return min(max(a, lo), hi)


def _clip_array(a, lo: float, hi: float):
    return np.minimum(np.maximum(a, lo), hi)


def _rates(xu, xv, xr, psi, d, delta_c, sqrt, sin, cos, clip):
    """mariner.m's ẋ from the state components (Python floats with ``math`` functions,
    or arrays with numpy's)."""
    speed = sqrt((U0 + xu) ** 2 + xv**2)
    u = xu / speed
    v = xv / speed
    r = xr * LENGTH / speed
    # MSS negates the command so that a positive command turns to starboard.
    cmd = clip(-delta_c, -RUDDER_LIMIT, RUDDER_LIMIT)
    d_dot = clip(cmd - d, -RUDDER_RATE_LIMIT, RUDDER_RATE_LIMIT)
    uu, vv, dd = u * u, v * v, d * d
    fx = (X_U * u + X_UU * uu + X_UUU * uu * u + X_VV * vv + X_RR * r * r + X_RV * r * v
          + X_DD * dd + X_UDD * u * dd + X_VD * v * d + X_UVD * u * v * d)
    fy = (Y_V * v + Y_R * r + Y_VVV * vv * v + Y_VVR * vv * r + Y_VU * v * u + Y_RU * r * u
          + Y_D * d + Y_DDD * dd * d + Y_UD * u * d + Y_UUD * uu * d + Y_VDD * v * dd
          + Y_VVD * vv * d + (Y_0 + Y_0U * u + Y_0UU * uu))
    fn = (N_V * v + N_R * r + N_VVV * vv * v + N_VVR * vv * r + N_VU * v * u + N_RU * r * u
          + N_D * d + N_DDD * dd * d + N_UD * u * d + N_UUD * uu * d + N_VDD * v * dd
          + N_VVD * vv * d + (N_0 + N_0U * u + N_0UU * uu))
    s2 = speed * speed
    c, s = cos(psi), sin(psi)
    return (fx * (s2 / LENGTH) / M11,
            -(-M33 * fy + M23 * fn) * (s2 / LENGTH) / DET,
            (-M32 * fy + M22 * fn) * (s2 / LENGTH**2) / DET,
            (c * (U0 / speed + u) - s * v) * speed,
            (s * (U0 / speed + u) + c * v) * speed,
            r * (speed / LENGTH),
            d_dot)


def derivatives(x: np.ndarray, delta_c) -> np.ndarray:
    """ẋ of the Mariner in still water for states ``x`` of shape (..., 7) and rudder
    commands ``delta_c`` of shape (...) in rad (positive: turn to starboard). One vessel
    (shape (7,)) is computed on Python floats, a batch on numpy arrays."""
    x = np.asarray(x, dtype=np.float64)
    if x.ndim == 1:
        xu, xv, xr, _, _, psi, d = x.tolist()
        return np.array(_rates(xu, xv, xr, psi, d, float(delta_c),
                               math.sqrt, math.sin, math.cos, _clip_scalar))
    rates = _rates(x[..., 0], x[..., 1], x[..., 2], x[..., 5], x[..., 6],
                   np.asarray(delta_c, dtype=np.float64), np.sqrt, np.sin, np.cos, _clip_array)
    return np.stack(rates, axis=-1)


def rk4(x: np.ndarray, delta_c: np.ndarray, h: float) -> np.ndarray:
    """One classical RK4 step of length ``h`` s, the command held over the step."""
    k1 = derivatives(x, delta_c)
    k2 = derivatives(x + 0.5 * h * k1, delta_c)
    k3 = derivatives(x + 0.5 * h * k2, delta_c)
    k4 = derivatives(x + h * k3, delta_c)
    return x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


class NumpyMarinerEnv:
    """``num_envs`` Mariners following the line east = 0 due north, in one array
    (``num_envs=None``: one Mariner in a state of shape (7,), actions of shape (1,)).

    ``step(actions)`` takes actions in [-1, 1] (rudder command a · 40°) of shape
    (num_envs,) and returns ``(obs, reward)``: obs ``[y_e, ẏ_e, ψ̃, r, u, v]`` per vessel
    and the Gaussian reward exp(-y_e² / 2σ²) (0 unless |ψ̃| < π/2). No termination: a timing baseline.
    """

    def __init__(self, num_envs: int | None = None, dt: float = 1.0, substeps: int = 10,
                 sigma: float = 10.0, seed: int = 0):
        self.num_envs = num_envs
        self.h = dt / substeps
        self.substeps = substeps
        self.sigma = sigma
        rng = np.random.default_rng(seed)
        self.x = np.zeros((7,) if num_envs is None else (num_envs, 7))
        self.x[..., 4] = rng.uniform(-1000.0, 1000.0, num_envs)
        self.x[..., 5] = rng.uniform(-np.pi, np.pi, num_envs)

    def step(self, actions: np.ndarray):
        delta_c = np.clip(actions, -1.0, 1.0) * RUDDER_LIMIT
        if self.num_envs is None:
            delta_c = delta_c[0]
        x = self.x
        for _ in range(self.substeps):
            x = rk4(x, delta_c, self.h)
        self.x = x
        u, v, r, psi = U0 + x[..., 0], x[..., 1], x[..., 2], x[..., 5]
        y_e = x[..., 4]
        y_e_dot = u * np.sin(psi) + v * np.cos(psi)
        psi_tilde = (psi + np.pi) % (2.0 * np.pi) - np.pi
        obs = np.stack([y_e, y_e_dot, psi_tilde, r, u, v], axis=-1)
        reward = np.exp(-(y_e**2) / (2.0 * self.sigma**2)) * (np.abs(psi_tilde) < np.pi / 2)
        return obs, reward
