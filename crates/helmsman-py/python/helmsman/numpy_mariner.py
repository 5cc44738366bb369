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

import numpy as np

LENGTH = 160.93
U0 = 7.7175
RUDDER_LIMIT = np.deg2rad(40.0)
RUDDER_RATE_LIMIT = np.deg2rad(5.0)

# Nondimensional hydrodynamic derivatives of mariner.m (Chislett & Strøm-Tejsen 1965).
_M, _IZ, _XG = 798e-5, 39.2e-5, -0.023
_X = dict(udot=-42e-5, u=-184e-5, uu=-110e-5, uuu=-215e-5, vv=-899e-5, rr=18e-5,
          dd=-95e-5, udd=-190e-5, rv=798e-5, vd=93e-5, uvd=93e-5)
_Y = dict(vdot=-748e-5, rdot=-9.354e-5, v=-1160e-5, r=-499e-5, vvv=-8078e-5,
          vvr=15356e-5, vu=-1160e-5, ru=-499e-5, d=278e-5, ddd=-90e-5, ud=556e-5,
          uud=278e-5, vdd=-4e-5, vvd=1190e-5, o=-4e-5, ou=-8e-5, ouu=-4e-5)
_N = dict(vdot=4.646e-5, rdot=-43.8e-5, v=-264e-5, r=-166e-5, vvv=1636e-5,
          vvr=-5483e-5, vu=-264e-5, ru=-166e-5, d=-139e-5, ddd=45e-5, ud=-278e-5,
          uud=-139e-5, vdd=13e-5, vvd=-489e-5, o=3e-5, ou=6e-5, ouu=3e-5)
_M11 = _M - _X["udot"]
_M22 = _M - _Y["vdot"]
_M23 = _M * _XG - _Y["rdot"]
_M32 = _M * _XG - _N["vdot"]
_M33 = _IZ - _N["rdot"]
_DET = _M22 * _M33 - _M23 * _M32


def _lateral(c: dict, u, v, r, d):
    return (c["v"] * v + c["r"] * r + c["vvv"] * v**3 + c["vvr"] * v**2 * r
            + c["vu"] * v * u + c["ru"] * r * u + c["d"] * d + c["ddd"] * d**3
            + c["ud"] * u * d + c["uud"] * u**2 * d + c["vdd"] * v * d**2
            + c["vvd"] * v**2 * d + (c["o"] + c["ou"] * u + c["ouu"] * u**2))


def derivatives(x: np.ndarray, delta_c: np.ndarray) -> np.ndarray:
    """ẋ of the Mariner in still water for states ``x`` of shape (..., 7) and rudder
    commands ``delta_c`` of shape (...) in rad (positive: turn to starboard)."""
    x = np.asarray(x, dtype=np.float64)
    speed = np.sqrt((U0 + x[..., 0]) ** 2 + x[..., 1] ** 2)
    u = x[..., 0] / speed
    v = x[..., 1] / speed
    r = x[..., 2] * LENGTH / speed
    psi, d = x[..., 5], x[..., 6]
    # MSS negates the command so that a positive command turns to starboard.
    cmd = np.clip(-np.asarray(delta_c, dtype=np.float64), -RUDDER_LIMIT, RUDDER_LIMIT)
    d_dot = np.clip(cmd - d, -RUDDER_RATE_LIMIT, RUDDER_RATE_LIMIT)
    X = _X
    fx = (X["u"] * u + X["uu"] * u**2 + X["uuu"] * u**3 + X["vv"] * v**2 + X["rr"] * r**2
          + X["rv"] * r * v + X["dd"] * d**2 + X["udd"] * u * d**2 + X["vd"] * v * d
          + X["uvd"] * u * v * d)
    fy = _lateral(_Y, u, v, r, d)
    fn = _lateral(_N, u, v, r, d)
    uu = speed**2
    out = np.empty_like(x)
    out[..., 0] = fx * (uu / LENGTH) / _M11
    out[..., 1] = -(-_M33 * fy + _M23 * fn) * (uu / LENGTH) / _DET
    out[..., 2] = (-_M32 * fy + _M22 * fn) * (uu / LENGTH**2) / _DET
    c, s = np.cos(psi), np.sin(psi)
    out[..., 3] = (c * (U0 / speed + u) - s * v) * speed
    out[..., 4] = (s * (U0 / speed + u) + c * v) * speed
    out[..., 5] = r * (speed / LENGTH)
    out[..., 6] = d_dot
    return out


def rk4(x: np.ndarray, delta_c: np.ndarray, h: float) -> np.ndarray:
    """One classical RK4 step of length ``h`` s, the command held over the step."""
    k1 = derivatives(x, delta_c)
    k2 = derivatives(x + 0.5 * h * k1, delta_c)
    k3 = derivatives(x + 0.5 * h * k2, delta_c)
    k4 = derivatives(x + h * k3, delta_c)
    return x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


class NumpyMarinerEnv:
    """``num_envs`` Mariners following the line east = 0 due north, in one array.

    ``step(actions)`` takes actions in [-1, 1] (rudder command a · 40°) of shape
    (num_envs,) and returns ``(obs, reward)``: obs ``[y_e, ẏ_e, ψ̃, r, u, v]`` per vessel
    and the Gaussian reward exp(-y_e² / 2σ²) (0 unless |ψ̃| < π/2). No termination: a timing baseline.
    """

    def __init__(self, num_envs: int = 1, dt: float = 1.0, substeps: int = 10,
                 sigma: float = 10.0, seed: int = 0):
        self.num_envs = num_envs
        self.h = dt / substeps
        self.substeps = substeps
        self.sigma = sigma
        rng = np.random.default_rng(seed)
        self.x = np.zeros((num_envs, 7))
        self.x[:, 4] = rng.uniform(-1000.0, 1000.0, num_envs)
        self.x[:, 5] = rng.uniform(-np.pi, np.pi, num_envs)

    def step(self, actions: np.ndarray):
        delta_c = np.clip(actions, -1.0, 1.0) * RUDDER_LIMIT
        x = self.x
        for _ in range(self.substeps):
            x = rk4(x, delta_c, self.h)
        self.x = x
        u, v, r, psi = U0 + x[:, 0], x[:, 1], x[:, 2], x[:, 5]
        y_e = x[:, 4]
        y_e_dot = u * np.sin(psi) + v * np.cos(psi)
        psi_tilde = (psi + np.pi) % (2.0 * np.pi) - np.pi
        obs = np.stack([y_e, y_e_dot, psi_tilde, r, u, v], axis=-1)
        reward = np.exp(-(y_e**2) / (2.0 * self.sigma**2)) * (np.abs(psi_tilde) < np.pi / 2)
        return obs, reward
