"""Frames, signs and units: written once here and in docs/conventions.md, and tested.

Interface frame (the monograph's and pydyna's, used by every public API, file, topic and plot):

* Earth frame: ``x`` east, ``y`` north, metres, origin at the scenario's start point.
* ``theta``: yaw, the angle of the bow from east, counterclockwise, radians, reported in [0, 2*pi).
* Body frame at the centre of gravity, z up: ``u`` surge (forward, m/s), ``v`` sway (positive to PORT, m/s),
  ``r`` yaw rate (d theta / dt, positive counterclockwise, rad/s).  Kinematics:
  ``dx/dt = u cos(theta) - v sin(theta)``, ``dy/dt = u sin(theta) + v cos(theta)``, ``dtheta/dt = r``.
* Rudder angle ``delta`` (rad): a POSITIVE rudder command turns the ship COUNTERCLOCKWISE (to port,
  theta increasing), the sign of the monograph's ``/rudder_angle`` topic and yaw controller
  (``delta = -Kp (theta - theta_d) ...``).  pydyna's own ``rudders['0'].dem_angle`` has the opposite sign
  (appendix D.1 sends ``dem_angle = -rudder_angle``); the pydyna facade applies that flip and nothing else does.
* Propeller rotation ``n`` in rev/s (positive ahead).

Model frame (the usual ship-hydrodynamics frame, used only inside the MMG model): x forward, y starboard,
z down, heading ``psi`` clockwise from north, ``v_s`` to starboard, ``r_s`` clockwise, and the MMG rudder
angle ``delta_s`` positive for a starboard turn.  The conversions below are the only place these meet.

Environment directions: the key names its convention.  ``toward_deg`` is the direction a current, wind or
wave system travels toward, measured from east counterclockwise (the monograph's "acting at"); ``from_deg``
is the nautical direction it comes from, clockwise from north.  Inside the code both become
``toward`` in radians, from east counterclockwise.
"""

from __future__ import annotations

import math

import numba
import numpy as np

TWO_PI = 2.0 * math.pi
KNOT = 1852.0 / 3600.0
"""One knot in m/s."""
G = 9.80665
"""Standard gravity, m/s^2."""


@numba.njit(cache=True)
def wrap_2pi(angle: float) -> float:
    """Wrap an angle (rad) to [0, 2*pi)."""
    if 0.0 <= angle < TWO_PI:  # already wrapped (the common case in the step loop): fmod would return it as it is
        return angle
    a = float(np.fmod(angle, TWO_PI))  # np.fmod: numba's nopython mode has no math.fmod
    if a < 0.0:
        a += TWO_PI
    if a >= TWO_PI:  # fmod of a tiny negative number plus 2 pi can round up to 2 pi
        a -= TWO_PI
    return a


_wrap_2pi_py = wrap_2pi.py_func
""":func:`wrap_2pi` as plain Python (the same operations; fmod is exact in both) for the configuration's
conversions below: a process that only reads a configuration, such as a study's parent, loads no compiled code."""


@numba.njit(cache=True)
def wrap_pi(angle: float) -> float:
    """Wrap an angle (rad) to [-pi, pi)."""
    return wrap_2pi(angle + math.pi) - math.pi


@numba.njit(cache=True)
def theta_to_psi(theta: float) -> float:
    """Yaw from east counterclockwise (interface) -> heading from north clockwise (model), rad in [0, 2pi)."""
    return wrap_2pi(0.5 * math.pi - theta)


@numba.njit(cache=True)
def psi_to_theta(psi: float) -> float:
    """Heading from north clockwise (model) -> yaw from east counterclockwise (interface), rad in [0, 2pi)."""
    return wrap_2pi(0.5 * math.pi - psi)


def toward_deg_to_rad(toward_deg: float) -> float:
    """Direction of travel in degrees from east counterclockwise -> internal radians (same convention)."""
    return _wrap_2pi_py(math.radians(toward_deg))


def from_deg_to_toward_rad(from_deg: float) -> float:
    """Nautical 'coming from' direction, degrees clockwise from north -> 'toward', rad from east CCW.

    A wind from north (0 deg) blows toward south: 270 deg from east counterclockwise.
    """
    toward_north_cw = math.radians(from_deg) + math.pi
    return _wrap_2pi_py(0.5 * math.pi - toward_north_cw)


@numba.njit(cache=True)
def earth_to_body(east: float, north: float, theta: float) -> tuple[float, float]:
    """An earth-frame vector (east, north) in the interface body frame of a ship at yaw ``theta`` (rad from east
    CCW): (forward, to port).  The robust pilot's current in the body frame (the simulator writes the same rotation
    with its step's precomputed sine and cosine)."""
    c = math.cos(theta)
    s = math.sin(theta)
    return east * c + north * s, -east * s + north * c


def interface_rudder_to_model(delta: float) -> float:
    """Interface rudder (positive turns to port) -> MMG rudder (positive turns to starboard)."""
    return -delta


def model_rudder_to_interface(delta_s: float) -> float:
    """MMG rudder (positive turns to starboard) -> interface rudder (positive turns to port)."""
    return -delta_s


def interface_body_to_model(u: float, v: float, r: float) -> tuple[float, float, float]:
    """Interface body velocities (u fwd, v to port, r CCW) -> model (u fwd, v to starboard, r clockwise)."""
    return u, -v, -r


def model_body_to_interface(u: float, v_s: float, r_s: float) -> tuple[float, float, float]:
    """Model body velocities or loads (fwd, starboard, clockwise) -> interface (fwd, port, CCW)."""
    return u, -v_s, -r_s
