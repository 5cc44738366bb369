"""The vessel models and the LOS autopilot from Python, against an independent numpy
Mariner and against hand-derived behaviour."""

from __future__ import annotations

import numpy as np
import pytest

import helmsman
from helmsman import numpy_mariner


def random_states(n, seed=0):
    rng = np.random.default_rng(seed)
    x = np.zeros((n, 7))
    x[:, 0] = rng.uniform(-3.0, 1.0, n)       # surge perturbation, m/s
    x[:, 1] = rng.uniform(-1.0, 1.0, n)       # sway, m/s
    x[:, 2] = rng.uniform(-0.01, 0.01, n)     # yaw rate, rad/s
    x[:, 3:5] = rng.uniform(-1e4, 1e4, (n, 2))
    x[:, 5] = rng.uniform(-np.pi, np.pi, n)
    x[:, 6] = rng.uniform(-0.6, 0.6, n)       # rudder, rad
    return x, rng.uniform(-0.8, 0.8, n)


def test_mariner_derivatives_equal_the_numpy_port_of_mss():
    ship = helmsman.Mariner()
    x, cmd = random_states(200)
    ours = np.array([ship.derivatives(xi, np.array([c])) for xi, c in zip(x, cmd)])
    theirs = numpy_mariner.derivatives(x, cmd)
    np.testing.assert_allclose(ours, theirs, rtol=1e-12, atol=1e-15)


def test_mariner_rk4_equals_the_numpy_rk4():
    ship = helmsman.Mariner()
    x, cmd = random_states(5, seed=1)
    for xi, c in zip(x, cmd):
        ours = ship.rk4(xi, np.array([c]), 0.1, steps=50)
        theirs = xi
        for _ in range(50):
            theirs = numpy_mariner.rk4(theirs, c, 0.1)
        np.testing.assert_allclose(ours, theirs, rtol=1e-10, atol=1e-9)


@pytest.mark.parametrize("cls,n", [(helmsman.Mariner, 7), (helmsman.Tanker, 8),
                                   (helmsman.Container, 10)])
def test_cruise_state_is_a_straight_run_north(cls, n):
    ship = cls()
    x, ui = ship.cruise_state(), ship.cruise_input()
    assert x.shape == (n,) and len(ship.state_names) == n and len(ship.input_names) == ui.size
    dx = ship.derivatives(x, ui)
    u = x[0] + (7.7175 if ship.name == "mariner" else 0.0)
    # Heading north at the surge equilibrium: ẋ_north = u, ẋ_east = 0, no acceleration.
    assert dx[3] == pytest.approx(u, rel=1e-12)
    assert dx[4] == pytest.approx(0.0, abs=1e-12)
    assert abs(dx[0]) < 1e-6
    # The state holds the velocity over ground, so a current towards east leaves the
    # position rates as they are at this instant (η̇ = R(ψ)ν) but pushes the hull
    # sideways through the water: a sway acceleration appears.
    with_current = ship.derivatives(x, ui, current=(0.5, np.pi / 2))
    assert with_current[3:5] == pytest.approx(dx[3:5], abs=1e-12)
    assert abs(with_current[1]) > 1e-4


def test_bad_vessel_inputs_raise_value_errors():
    ship = helmsman.Mariner()
    with pytest.raises(ValueError, match="state has length 3, expected 7"):
        ship.derivatives(np.zeros(3), np.zeros(1))
    with pytest.raises(ValueError, match="non-finite input"):
        ship.derivatives(ship.cruise_state(), np.array([np.nan]))
    # The step meets the bound of the environment's integration_step, (0, 1] s.
    for h in (1e6, 1.5, 0.0, -0.1, float("nan")):
        with pytest.raises(helmsman.ConfigError, match=r"h = .* ≤ 1 s"):
            ship.rk4(ship.cruise_state(), np.zeros(1), h)
    assert np.all(np.isfinite(ship.rk4(ship.cruise_state(), np.zeros(1), 1.0, steps=20_001)))


def test_los_steers_towards_the_path():
    los = helmsman.LosAutopilot("mariner")
    # 100 m to starboard of a northbound line, heading north: turn to port; a positive
    # Mariner command turns to starboard, so the command is negative (here saturated).
    assert los.command(psi=0.0, r=0.0, beta=0.0, y_e=100.0) == -np.deg2rad(40.0)
    # Gains of configs/los.toml's Mariner: λ = 0.2, Δ = 2.5 L_pp; K_p = λ², K_d = 2λ.
    assert (los.kp, los.kd) == pytest.approx((0.04, 0.4), rel=1e-12)
    assert los.lookahead == pytest.approx(2.5 * 160.93, rel=1e-12)
    # Unsaturated, by hand: χ_d = atan(−y_e/Δ), ψ̃ = −χ_d, δ_c = (T/K)·(−K_p·ψ̃).
    k, t = los.nomoto
    chi_d = np.arctan(-1.0 / los.lookahead)
    assert los.command(0.0, 0.0, 0.0, 1.0) == pytest.approx(t / k * 0.04 * chi_d, rel=1e-12)
    tuned = helmsman.LosAutopilot("mariner", lambda_=0.1, lookahead_lpp=4.0)
    assert (tuned.kp, tuned.lookahead) == pytest.approx((0.01, 4.0 * 160.93), rel=1e-12)


@pytest.mark.parametrize("vessel", ["mariner", "tanker", "container"])
def test_los_follows_the_straight_line_in_the_env(vessel):
    env = helmsman.make_env(vessel=vessel)
    los = helmsman.LosAutopilot(vessel)
    # 400 m east of the northbound line, heading 17° to starboard of it.
    obs, info = env.reset(seed=0, options={"start": (0.0, 400.0, 0.3), "max_steps": 2400})
    while True:
        obs, reward, terminated, truncated, info = env.step(los.act(info))
        assert not terminated
        if truncated:
            break
    assert info["time"] == 2400.0
    assert abs(info["y_e"]) < 5.0
    assert reward > 0.9


def test_los_refuses_the_info_of_another_vessel():
    # A tanker's tuning acting on a Mariner's state would steer with the wrong gains
    # and rudder limit without a word; the info names its vessel and act checks it.
    env = helmsman.make_env(vessel="mariner")
    _, info = env.reset(seed=0)
    assert info["vessel"] == "mariner"
    tanker = helmsman.LosAutopilot("tanker")
    assert tanker.vessel == "tanker"
    with pytest.raises(helmsman.ConfigError, match=r'"mariner".*built for "tanker"'):
        tanker.act(info)
    action = helmsman.LosAutopilot("mariner").act(info)
    assert action.shape == (1,) and np.isfinite(action).all()
    # A dict the user built without a vessel key is taken as it stands.
    bare = {k: v for k, v in info.items() if k != "vessel"}
    assert tanker.act(bare).shape == (1,)


def test_los_rejects_unknown_guidance_and_bad_tuning():
    with pytest.raises(helmsman.ConfigError, match="guidance"):
        helmsman.LosAutopilot("mariner", guidance="magic")
    with pytest.raises(helmsman.ConfigError, match="vessel"):
        helmsman.LosAutopilot("ferry")
    with pytest.raises(helmsman.ConfigError):
        helmsman.LosAutopilot("mariner", lambda_=-1.0)


@pytest.mark.parametrize("law", ["ilos", "alos"])
def test_ilos_and_alos_act_on_a_persistent_offset_and_reset(law):
    # Held 50 m to starboard of the path, heading along it: the integral (ILOS) or the
    # crab-angle estimate (ALOS) grows, so the command moves; reset() starts again.
    ap = helmsman.LosAutopilot("mariner", guidance=law)
    first = ap.command(0.0, 0.0, 0.0, 50.0, dt=1.0)
    for _ in range(300):
        last = ap.command(0.0, 0.0, 0.0, 50.0, dt=1.0)
    assert last != pytest.approx(first, abs=1e-6)
    ap.reset()
    assert ap.command(0.0, 0.0, 0.0, 50.0, dt=1.0) == first


def test_residual_on_los_with_zero_correction_steers_as_the_autopilot():
    # The same episode twice: the LOS autopilot's own action in a plain environment, and
    # the zero correction in the residual environment; every state must agree bitwise.
    plain = helmsman.make_env(vessel="container", path="curved", current=(0.5, 1.0))
    residual = helmsman.make_env(vessel="container", path="curved", current=(0.5, 1.0),
                                 residual="los", authority=0.5)
    los = helmsman.LosAutopilot("container")
    _, info_p = plain.reset(seed=4)
    _, info_r = residual.reset(seed=4)
    for _ in range(300):
        _, _, _, _, info_p = plain.step(los.act(info_p))
        _, _, _, _, info_r = residual.step(np.zeros(1))
        np.testing.assert_array_equal(info_p["state"], info_r["state"])


def test_residual_correction_is_added_with_the_authority():
    env = helmsman.make_env(vessel="mariner", residual="alos", authority=0.25)
    los = helmsman.LosAutopilot("mariner", guidance="alos")
    _, info = env.reset(seed=2)
    base = los.act(info)[0]
    _, _, _, _, info = env.step(np.array([0.4]))
    expected = np.clip(base + 0.25 * 0.4, -1.0, 1.0) * info["rudder_limit"]
    assert info["rudder_command"] == pytest.approx(expected, abs=1e-12)


def test_residual_arguments_are_checked():
    with pytest.raises(helmsman.ConfigError, match="authority"):
        helmsman.make_env(residual="los", authority=3.0)
    with pytest.raises(helmsman.ConfigError, match="guidance"):
        helmsman.make_env(residual="pid")
