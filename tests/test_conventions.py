"""Conventions (shipsim.conventions, docs/conventions.md): frames, signs, directions, and that the model uses them."""

from __future__ import annotations

import math

import numpy as np
import pytest

from shipsim.conventions import (
    KNOT,
    TWO_PI,
    earth_to_body,
    from_deg_to_toward_rad,
    interface_body_to_model,
    interface_rudder_to_model,
    model_body_to_interface,
    model_rudder_to_interface,
    psi_to_theta,
    theta_to_psi,
    toward_deg_to_rad,
    wrap_2pi,
    wrap_pi,
)
from shipsim.environment import load_environment
from shipsim.simulator import Simulator, rhs
from shipsim.state import MOTION, STATE_DTYPE, STATE_FIELDS, ShipState
from shipsim.vessel import load_vessel


def test_wrapping() -> None:
    for a in (-1e-18, -7.0, -TWO_PI, 0.0, 3.0, TWO_PI, 100.0):
        w = wrap_2pi(a)
        assert 0.0 <= w < TWO_PI
        assert math.isclose(math.cos(w), math.cos(a), abs_tol=1e-12)
        p = wrap_pi(a)
        assert -math.pi <= p < math.pi
        assert math.isclose(math.sin(p), math.sin(a), abs_tol=1e-12)


def test_heading_conversion() -> None:
    """theta east-CCW <-> psi north-CW: east is psi 90 deg, north is psi 0, west 270, south 180."""
    for theta_deg, psi_deg in ((0, 90), (90, 0), (180, 270), (270, 180), (45, 45)):
        assert math.degrees(theta_to_psi(math.radians(theta_deg))) == pytest.approx(psi_deg)
        assert math.degrees(psi_to_theta(math.radians(psi_deg))) == pytest.approx(theta_deg % 360)
    for th in np.linspace(0, 6.2, 13):
        assert psi_to_theta(theta_to_psi(th)) == pytest.approx(th)


def test_direction_keys() -> None:
    assert toward_deg_to_rad(225.0) == pytest.approx(math.radians(225))
    assert from_deg_to_toward_rad(0.0) == pytest.approx(math.radians(270))  # from north -> toward south
    assert from_deg_to_toward_rad(90.0) == pytest.approx(math.pi)  # from east -> toward west
    assert from_deg_to_toward_rad(225.0) == pytest.approx(math.radians(45))  # from south-west -> toward north-east


def test_rudder_and_body_signs() -> None:
    assert interface_rudder_to_model(0.2) == -0.2
    assert model_rudder_to_interface(interface_rudder_to_model(0.3)) == 0.3
    assert interface_body_to_model(1.0, 2.0, 3.0) == (1.0, -2.0, -3.0)
    assert model_body_to_interface(*interface_body_to_model(1.0, 2.0, 3.0)) == (1.0, 2.0, 3.0)
    assert abs(KNOT - 0.514444) < 1e-6


def test_state_layout() -> None:
    s = ShipState(x=1, y=2, theta=3, u=4, v=5, r=6, rudder=7, propeller=8, time=9)
    assert STATE_FIELDS == ("x", "y", "theta", "u", "v", "r", "rudder", "propeller")
    assert STATE_DTYPE.names == STATE_FIELDS
    assert MOTION == (0, 1, 2, 3, 4, 5) and MOTION._fields == STATE_FIELDS[:6]
    rec = s.to_record()
    assert rec.dtype == STATE_DTYPE and rec.shape == (1,)
    assert list(rec[0].item()) == [1, 2, 3, 4, 5, 6, 7, 8]
    assert ShipState.from_record(rec, 9.0) == s
    assert ShipState.from_record(rec[0], 9.0) == s


def test_kinematics_follow_the_interface_frame() -> None:
    """dx/dt = u cos(theta) - v sin(theta), dy/dt = u sin(theta) + v cos(theta), dtheta/dt = r (interface)."""
    vessel = load_vessel("tanker_l186")
    sim = Simulator(vessel, load_environment("calm"))
    vp, ep = sim.params
    th, u, v, r = 0.8, 3.0, 0.4, 0.01
    dx, dy, dth, *_ = rhs(0.0, 0.0, 0.0, math.cos(th), math.sin(th), u, v, r, 0.0, 0.0, vp, ep)
    assert dx == pytest.approx(u * math.cos(th) - v * math.sin(th))
    assert dy == pytest.approx(u * math.sin(th) + v * math.cos(th))
    assert dth == r


@pytest.mark.parametrize("theta", [0.0, 0.5 * math.pi, 2.3, -1.1])
def test_earth_to_body_inverts_the_kinematics_rotation(theta: float) -> None:
    """earth_to_body is the inverse of the body-to-earth rotation the kinematics use (the transpose of
    [[cos, -sin], [sin, cos]]): a ship heading north (theta = pi/2) sees an eastward current from starboard
    (-1 to port)."""
    R = np.array([[math.cos(theta), -math.sin(theta)], [math.sin(theta), math.cos(theta)]])
    east, north = 0.7, -1.3
    fwd, port = earth_to_body(east, north, theta)
    np.testing.assert_allclose(R @ np.array([fwd, port]), [east, north], atol=1e-12)
    if theta == 0.5 * math.pi:
        assert earth_to_body(1.0, 0.0, theta) == pytest.approx((0.0, -1.0), abs=1e-12)


def test_yaw_rate_and_sway_signs_in_the_model() -> None:
    """Sway to port (v > 0) with the bow east moves the ship north.  The flow then meets the port bow, and the
    hull's destabilising (Munk) moment N'_v v' (N'_v < 0 in the starboard frame) turns the bow away from it, to
    starboard: clockwise, dr/dt < 0 in the interface frame; the sway itself is damped (dv/dt < 0)."""
    vessel = load_vessel("tanker_l186")
    sim = Simulator(vessel, load_environment("calm"))
    vp, ep = sim.params
    _, dy, _, _, dv, dr = rhs(0.0, 0.0, 0.0, 1.0, 0.0, 5.0, 0.3, 0.0, 0.0, 1.0, vp, ep)
    assert dy > 0  # moving to port when heading east is moving north
    assert dv < 0  # the hull resists the sway
    assert dr < 0
