"""Steady straight motion: the rudder, drift and propeller rotation that hold a ship on a straight course.

A ship beside a bank (or in a beam wind) sails straight only with a steady rudder angle (the "check helm") and a
steady drift angle.  :func:`straight_course` finds them from the simulator's own right-hand side
(:func:`shipsim.simulator.rhs`): the state (u, v, r = 0) and the commands (rudder, propeller) at which the three
accelerations vanish at a given position and heading, solved with :func:`scipy.optimize.root` (hybr).  Its speed is
the ship's speed through the water, its drift angle the angle between the heading and the velocity (positive: the
velocity points to port of the heading, the interface's v > 0), its rudder the interface's (positive turns to port).

:func:`bank_check_helm` sets it up for one sloped or vertical bank at a given clearance, as
``benchmarks/bank_equilibrium.py`` tabulates.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
from scipy.optimize import root

from shipsim.environment import Environment, environment_from_dict
from shipsim.errors import InputError
from shipsim.simulator import plant_params, rhs
from shipsim.vessel.config import Vessel
from shipsim.vessel.shallow import ConfinedWaterWarning, shallow_water_vessel


@dataclass(frozen=True)
class StraightCourse:
    """A steady straight course: the commands that hold it and its drift."""

    rudder_deg: float
    """Steady rudder angle, deg (positive turns the ship to port)."""
    drift_deg: float
    """Drift angle, deg: the velocity's direction relative to the heading (positive: toward port)."""
    propeller_rev_s: float
    """Propeller rotation, rev/s."""
    speed_m_s: float
    """Speed through the water, m/s."""
    converged: bool
    """The solver converged and the rudder is inside the vessel's limit."""


def straight_course(vessel: Vessel, environment: Environment, speed: float, x: float = 0.0, y: float = 0.0,
                    heading: float = 0.0) -> StraightCourse:
    """The steady straight course of ``vessel`` at ``speed`` (m/s through the water) at position (``x``, ``y``, m)
    heading ``heading`` (rad, from east counterclockwise) in ``environment`` (no current is assumed: the speed is
    taken over ground).  ``converged`` is False when no steady course exists within the rudder's limit."""
    if not (math.isfinite(speed) and speed > 0.0):
        raise InputError(f"speed must be a finite speed > 0 m/s, got {speed!r}")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConfinedWaterWarning)
        pp = plant_params(vessel, environment, 0)
    vp, ep = pp.vessel, pp.environment
    c, s = math.cos(heading), math.sin(heading)
    depth = environment.water_depth
    n0 = shallow_water_vessel(vessel, depth).self_propulsion_rev_s(speed)
    scale = np.array([1.0 / speed, 1.0 / speed, vessel.L_pp / speed]) * vessel.L_pp / speed

    def residual(z: np.ndarray) -> np.ndarray:
        beta, delta, n = float(z[0]), float(z[1]), float(z[2])
        u, v = speed * math.cos(beta), speed * math.sin(beta)
        _, _, _, du, dv, dr = rhs(x, y, 0.0, c, s, u, v, 0.0, delta, n, vp, ep)
        return np.array([du, dv, dr]) * scale

    sol = root(residual, np.array([0.0, 0.0, n0]), method="hybr")
    beta, delta, n = (float(v) for v in sol.x)
    ok = bool(sol.success) and abs(delta) <= vessel.rudder.max_angle and float(np.max(np.abs(sol.fun))) < 1e-8
    return StraightCourse(rudder_deg=math.degrees(delta), drift_deg=math.degrees(beta), propeller_rev_s=n,
                          speed_m_s=speed, converged=ok)


def bank_check_helm(vessel: Vessel, speed: float, h_over_t: float, clearance_beams: float, slope: float | None = 3.0,
                    other_bank_beams: float = 50.0) -> StraightCourse:
    """The steady course of ``vessel`` at ``speed`` (m/s) parallel to one bank at ``clearance_beams`` beams from the
    ship's side to the bank's toe, in water of depth ``h_over_t`` draughts: a straight channel along east whose
    starboard bank is that one and whose port bank is ``other_bank_beams`` beams off (far enough that its force is a
    few per cent of the near one's).  ``slope``: 1:slope sloped banks, or None for vertical walls."""
    if not clearance_beams > 0.0:
        raise InputError(f"clearance_beams must be > 0, got {clearance_beams!r}")
    B = vessel.beam
    near = 0.5 * B + clearance_beams * B
    far = 0.5 * B + other_bank_beams * B
    width = near + far
    banks: dict[str, object] = {"centreline": [[-1.0e6, 0.0], [1.0e6, 0.0]], "width": width}
    if slope is not None:
        banks |= {"bank": "sloped", "slope": slope}
    env = environment_from_dict({"water_depth": h_over_t * vessel.draft, "banks": banks}, "bank_check_helm")
    return straight_course(vessel, env, speed, x=0.0, y=near - 0.5 * width, heading=0.0)


__all__ = ["StraightCourse", "bank_check_helm", "straight_course"]
