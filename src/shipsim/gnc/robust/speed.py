"""Surge-speed control of the robust autopilot: a rate-limited speed reference, feed-forward of the straight-ahead
resistance, of the reference acceleration and of the turn's added resistance, and a PI on the speed error with
anti-windup.  Its thrust goes through the shared thrust allocation (:func:`shipsim.gnc.allocation.allocation_step`).
One block (``reset``/``step``), one kernel.

Surge equation of the MMG model (Yasukawa & Yoshimura 2015 eq. 4): (m + m_x) u' - (m + m_y) v r = X, so a turning
ship (v r < 0) loses speed before any speed error shows; the controller anticipates it with
``turn_gain * (m + m_y) * max(0, -v r)`` from the estimated sway and yaw rate.  Law::

    u_r' = clip((u_d - u_r) / t_ref, -a_max, a_max)                          speed reference, m/s
    tau  = -X_uu u|u| + (m + m_x) (u_r' - 2 zeta omega (u - u_r) - omega^2 z) + turn feed-forward   (N)
    z'   = u - u_r      (held while tau is outside [tau_min, tau_max], the thrust at the propeller limits)

The reference acceleration a_max keeps the propeller's rate limit: a_max = n_rate / rev_per_speed scaled by
``accel_fraction`` (a speed change that the propeller can follow).

Kernel::

    speed_step(p, s, u, v, r, u_d, theta) -> tau (N)

u is the estimated surge over ground; with a known uniform current (``current``, the pilot's tidal information) the
controller holds the speed through the water, u - (c_x cos theta + c_y sin theta): the speed the ship's steering
and squat depend on and the one the waypoints' set speeds give.
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np
from pydantic import Field

from shipsim.conventions import earth_to_body
from shipsim.gnc._base import check_finite
from shipsim.gnc.allocation import AllocationKernelParams
from shipsim.gnc.robust.ship_model import ManoeuvringModel
from shipsim.models import StrictModel
from shipsim.numerics import FastCall
from shipsim.state import Record

SPEED_STATE_DTYPE = np.dtype([
    ("initialised", np.bool_),
    ("u_r", np.float64),  # speed reference, m/s
    ("z", np.float64),  # integral of the speed error, m
])
"""The speed controller's state record."""


class SpeedKernelParams(NamedTuple):
    """What :func:`speed_step` takes."""

    m_x_total: float
    m_y_total: float
    X_uu: float
    omega: float
    zeta: float
    t_ref: float
    a_max: float
    turn_gain: float
    c1: float
    c2: float
    c3: float
    n_max: float
    n_floor_per_speed: float
    current_x: float
    current_y: float
    dt: float


class SpeedParams(StrictModel):
    """Speed controller settings (SI)."""

    omega: float = Field(default=0.02, gt=0.0, le=1.0, description="closed-loop bandwidth, rad/s")
    zeta: float = Field(default=1.0, gt=0.0, le=3.0, description="closed-loop damping, -")
    t_ref: float = Field(default=30.0, gt=0.0, le=600.0, description="speed reference time constant, s")
    accel_fraction: float = Field(default=0.5, gt=0.0, le=1.0,
                                  description="reference acceleration / the propeller rate limit's, -")
    turn_gain: float = Field(default=1.0, ge=0.0, le=3.0, description="weight of the turn feed-forward, -")
    min_rate_fraction: float = Field(
        default=0.6, ge=0.0, le=1.0,
        description="lowest propeller rate commanded, over the self-propulsion rate of the desired speed: the "
        "propeller keeps turning ahead to keep the slipstream over the rudder (a pilot slows a ship in a channel by "
        "easing the engine, not by stopping or reversing it), -")
    dt: float = Field(default=0.1, gt=0.0, le=1.0, description="step, s")

    def kernel_params(self, vessel: object, model: ManoeuvringModel, allocation: AllocationKernelParams,
                      current: tuple[float, float] = (0.0, 0.0)) -> SpeedKernelParams:
        """The kernel's record for ``vessel`` (mass, X_udot, Y_vdot, X_uu), its ``model``, the allocation and a
        known uniform ``current`` (east, north components, m/s)."""
        m = float(vessel.mass)  # type: ignore[attr-defined]
        return SpeedKernelParams(
            m - float(vessel.X_udot), m - float(vessel.Y_vdot), float(vessel.X_uu),  # type: ignore[attr-defined]
            self.omega, self.zeta, self.t_ref, self.accel_fraction * model.n_rate / model.rev_per_speed,
            self.turn_gain, allocation.c1, allocation.c2, allocation.c3, allocation.n_max,
            self.min_rate_fraction * model.rev_per_speed, float(current[0]), float(current[1]), self.dt,
        )


@numba.njit(cache=True)
def speed_step(p: SpeedKernelParams, s: Record, u: float, v: float, r: float, u_d: float, theta: float) -> float:
    """One speed-control step; returns the thrust command tau, N."""
    dt = p.dt
    u = u - earth_to_body(p.current_x, p.current_y, theta)[0]  # surge through the water
    if not s.initialised:
        s.initialised = True
        s.u_r = u
        s.z = 0.0
    a_r = (u_d - s.u_r) / p.t_ref
    a_r = min(max(a_r, -p.a_max), p.a_max)
    s.u_r += dt * a_r
    e = u - s.u_r
    turn = -v * r
    if turn < 0.0:
        turn = 0.0
    tau = (-p.X_uu * u * abs(u) + p.m_x_total * (a_r - 2.0 * p.zeta * p.omega * e - p.omega * p.omega * s.z)
           + p.turn_gain * p.m_y_total * turn)
    # thrust the allocation can give at the propeller limits (its inverse, eq. 2.53, at this speed)
    n_hi = (p.n_max - p.c3 * u) / p.c1
    tau_max = n_hi * abs(n_hi) - p.c2 * u * u
    tau_min = p.c2 * u * u - n_hi * abs(n_hi)
    n_lo = p.n_floor_per_speed * u_d  # steerage: the propeller keeps turning ahead at least this fast
    if n_lo > 0.0:
        m_lo = (n_lo - p.c3 * u) / p.c1
        tau_lo = (m_lo * abs(m_lo) if n_lo > p.c3 * u else 0.0) - p.c2 * u * u
        if tau_lo > tau_min:
            tau_min = tau_lo
    if tau > tau_max:
        tau = tau_max
    elif tau < tau_min:
        tau = tau_min
    else:
        s.z += dt * e
    return tau


class SpeedController:
    """Speed control block.  ``step(u, v, theta, u_d, leg_index, leg_length, leg_angle, r) -> tau`` (N), the
    monograph surge block's call with the yaw rate added; kernel :func:`speed_step`."""

    def __init__(self, vessel: object, model: ManoeuvringModel, allocation: AllocationKernelParams,
                 params: SpeedParams | None = None, current: tuple[float, float] = (0.0, 0.0)) -> None:
        self.params = params if params is not None else SpeedParams()
        self.kernel_params = self.params.kernel_params(vessel, model, allocation, current)
        self.state_array = np.zeros(1, SPEED_STATE_DTYPE)
        """The block's state: one :data:`SPEED_STATE_DTYPE` record."""
        self._kernel = FastCall(speed_step)

    def reset(self) -> None:
        """Clear the reference and the integral (the next step starts the reference at the ship's speed)."""
        self.state_array[:] = np.zeros(1, SPEED_STATE_DTYPE)

    def step(self, u: float, v: float, theta: float, u_d: float, leg_index: float = 1.0, leg_length: float = 0.0,
             leg_angle: float = 0.0, r: float = 0.0) -> float:
        """Thrust (N) from the estimated surge and sway (m/s), yaw rate ``r`` (rad/s) and desired surge ``u_d``;
        ``theta`` and the leg are not used (the monograph's surge block needs them)."""
        check_finite("SpeedController.step", u, v, theta, u_d, r)
        return float(self._kernel(self.kernel_params, self.state_array[0], float(u), float(v), float(r), float(u_d),
                                  float(theta)))

    @property
    def reference(self) -> float:
        """The speed reference, m/s."""
        return float(self.state_array["u_r"][0])


__all__ = ["SPEED_STATE_DTYPE", "SpeedController", "SpeedKernelParams", "SpeedParams", "speed_step"]
