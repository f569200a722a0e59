"""Heading control of the robust autopilot: a reference model with the ship's rate-of-turn limit, feed-forward of
the reference yaw rate and acceleration through the inverse Nomoto model, and a PID on the reference error with
anti-windup, its gains placed on the ship's identified Nomoto model at the current speed (so the same settings
serve any ship).  One block (``reset``/``step``), one kernel.

Model (first-order Nomoto, :mod:`shipsim.gnc.robust.ship_model`): T r' + r = K delta, K = K'U/L, T = T'L/U, rudder
positive to port turns CCW; U is the speed through the water (the estimated surge over ground less the known
current's component along the ship).

Reference model (Fossen 2011 ch. 10.2.1, second order with saturated rate and acceleration)::

    a_r = clip(omega_r^2 wrap(psi_d - psi_r) - 2 zeta_r omega_r r_r, -a_max, a_max)
    r_r = clip(r_r + dt a_r, -r_max, r_max);   psi_r = psi_r + dt r_r

with r_max = rate_fraction U / R_min (the tightest turn, speed held by the speed controller) and
a_max = accel_factor r_max / T.  The reference is kept within ``max_lag`` of the ship's heading (a ship that cannot
follow does not wind it up).

Control law (pole placement on the Nomoto model, Fossen 2011 eq. 12.100-12.103)::

    omega_n = omega_n' U / L
    K_p = T omega_n^2 / K;   K_d = (2 zeta omega_n T - 1) / K;   K_i = omega_n K_p / 10
    delta = (T a_r + r_r) / K - K_p e - K_d (r - r_r) - K_i z,   e = wrap(psi - psi_r)

saturated at the rudder limit; the integral z (rad s) runs only while the command is not saturated and both the
heading error and the reference's distance to psi_d are inside ``integral_band`` (conditional integration).

Kernel::

    heading_step(p, s, theta, r, theta_d, u) -> delta (rad)
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np
from pydantic import Field

from shipsim.conventions import earth_to_body, wrap_pi
from shipsim.gnc._base import check_finite
from shipsim.gnc.robust.ship_model import ManoeuvringModel
from shipsim.models import StrictModel
from shipsim.numerics import FastCall
from shipsim.state import Record

HEADING_STATE_DTYPE = np.dtype([
    ("initialised", np.bool_),
    ("psi_r", np.float64),  # reference heading, rad
    ("r_r", np.float64),  # reference yaw rate, rad/s
    ("z", np.float64),  # integral of the heading error, rad s
    ("r_lp", np.float64),  # low-passed yaw rate of the derivative term, rad/s
])
"""The heading controller's state record."""


class HeadingKernelParams(NamedTuple):
    """What :func:`heading_step` takes."""

    K_prime: float
    T_prime: float
    L: float
    R_min: float
    rate_fraction: float
    omega_n_prime: float
    zeta: float
    omega_ref_factor: float
    zeta_ref: float
    ki_factor: float
    max_lag: float
    accel_factor: float
    integral_band: float
    rate_filter_s: float
    rudder_max: float
    current_x: float
    current_y: float
    dt: float


class HeadingParams(StrictModel):
    """Heading controller settings, non-dimensional so they serve every ship (see the module docstring)."""

    omega_n_prime: float = Field(default=2.2, gt=0.0, le=10.0, description="closed-loop bandwidth omega_n L / U, -")
    zeta: float = Field(default=0.92, gt=0.0, le=3.0, description="closed-loop damping, -")
    omega_ref_factor: float = Field(default=1.33, gt=0.0, le=5.0, description="reference model omega_r / omega_n, -")
    zeta_ref: float = Field(default=1.0, gt=0.0, le=3.0, description="reference model damping, -")
    ki_factor: float = Field(default=0.3, ge=0.0, le=1.0, description="K_i / (omega_n K_p), -")
    max_lag: float = Field(default=math.radians(22.3), gt=0.0, le=math.pi,
                           description="largest reference lead over the ship's heading, rad")
    rate_fraction: float = Field(default=0.9, gt=0.0, le=1.0,
                                 description="reference rate-of-turn limit / the ship's tightest turn's U / R_min, -")
    accel_factor: float = Field(default=27.0, gt=0.0, le=100.0,
                                description="reference yaw acceleration limit / (r_max / T), -")
    integral_band: float = Field(default=math.radians(3.0), gt=0.0, le=math.pi,
                                 description="the integral runs while the heading and reference errors are below, rad")
    rate_filter_s: float = Field(default=6.2, ge=0.0, le=60.0,
                                 description="time constant of the derivative term's yaw-rate low-pass, s")
    safety_margin: float = Field(default=0.99, gt=0.0, le=1.0, description="rudder command limit / rudder limit, -")
    dt: float = Field(default=0.1, gt=0.0, le=1.0, description="step, s")

    def kernel_params(self, model: ManoeuvringModel, current: tuple[float, float] = (0.0, 0.0)
                      ) -> HeadingKernelParams:
        """The kernel's record for the ship ``model`` in a known uniform ``current`` (east, north components,
        m/s: the speed the gains are scheduled on is the speed through the water)."""
        return HeadingKernelParams(model.K_prime, model.T_prime, model.L, model.R_min, self.rate_fraction,
                                   self.omega_n_prime, self.zeta, self.omega_ref_factor, self.zeta_ref, self.ki_factor,
                                   self.max_lag, self.accel_factor, self.integral_band, self.rate_filter_s,
                                   self.safety_margin * model.rudder_max, float(current[0]), float(current[1]),
                                   self.dt)


@numba.njit(cache=True)
def heading_step(p: HeadingKernelParams, s: Record, theta: float, r: float, theta_d: float, u: float) -> float:
    """One heading-control step; returns the rudder command, rad (positive turns to port)."""
    dt = p.dt
    U = u - earth_to_body(p.current_x, p.current_y, theta)[0]  # speed through the water
    U = U if U > 0.5 else 0.5
    K = p.K_prime * U / p.L
    T = p.T_prime * p.L / U
    if not s.initialised:
        s.initialised = True
        s.psi_r = theta
        s.r_r = r
        s.r_lp = r
        s.z = 0.0
    # ---- reference model
    r_max = p.rate_fraction * U / p.R_min
    a_max = p.accel_factor * r_max / T
    w_r = p.omega_ref_factor * p.omega_n_prime * U / p.L
    a_r = w_r * w_r * wrap_pi(theta_d - s.psi_r) - 2.0 * p.zeta_ref * w_r * s.r_r
    a_r = min(max(a_r, -a_max), a_max)
    r_new = min(max(s.r_r + dt * a_r, -r_max), r_max)
    a_r = (r_new - s.r_r) / dt
    s.r_r = r_new
    lag = wrap_pi(s.psi_r + dt * s.r_r - theta)
    lag = min(max(lag, -p.max_lag), p.max_lag)
    s.psi_r = theta + lag
    # ---- control law
    wn = p.omega_n_prime * U / p.L
    kp = T * wn * wn / K
    kd = (2.0 * p.zeta * wn * T - 1.0) / K
    if kd < 0.0:
        kd = 0.0
    ki = p.ki_factor * wn * kp
    e = wrap_pi(theta - s.psi_r)
    s.r_lp += (r - s.r_lp) * (dt / (p.rate_filter_s + dt))
    delta = (T * a_r + s.r_r) / K - kp * e - kd * (s.r_lp - s.r_r) - ki * s.z
    lim = p.rudder_max
    if delta > lim:
        delta = lim
    elif delta < -lim:
        delta = -lim
    elif abs(e) < p.integral_band and abs(wrap_pi(theta_d - s.psi_r)) < p.integral_band:
        s.z += dt * e  # conditional integration: only while tracking, not in a manoeuvre
    return delta


class HeadingController:
    """Heading control block.  ``step(theta, r, theta_d, u) -> delta`` (rad); kernel :func:`heading_step`."""

    def __init__(self, model: ManoeuvringModel, params: HeadingParams | None = None,
                 current: tuple[float, float] = (0.0, 0.0)) -> None:
        self.model = model
        self.params = params if params is not None else HeadingParams()
        self.kernel_params = self.params.kernel_params(model, current)
        self.state_array = np.zeros(1, HEADING_STATE_DTYPE)
        """The block's state: one :data:`HEADING_STATE_DTYPE` record."""
        self._kernel = FastCall(heading_step)

    def reset(self) -> None:
        """Clear the reference model and the integral (the next step starts them at the ship's heading)."""
        self.state_array[:] = np.zeros(1, HEADING_STATE_DTYPE)

    def step(self, theta: float, r: float, theta_d: float, u: float = 0.0) -> float:
        """Rudder command (rad) from the estimated heading (rad), yaw rate (rad/s), desired heading (rad) and surge
        speed over ground (m/s)."""
        check_finite("HeadingController.step", theta, r, theta_d, u)
        return float(self._kernel(self.kernel_params, self.state_array[0], float(theta), float(r), float(theta_d),
                                  float(u)))

    @property
    def reference(self) -> tuple[float, float]:
        """The reference heading (rad) and yaw rate (rad/s)."""
        return float(self.state_array["psi_r"][0]), float(self.state_array["r_r"][0])


__all__ = ["HEADING_STATE_DTYPE", "HeadingController", "HeadingKernelParams", "HeadingParams", "heading_step"]
