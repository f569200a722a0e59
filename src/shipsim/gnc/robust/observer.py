"""Navigation of the robust autopilot: a model-based observer (Kalman filter) that estimates position, heading,
velocities and the slowly varying yaw disturbance from the noisy GPS/IMU signals, and separates the wave-frequency
yaw motion.  It replaces the monograph's notch + low-pass cascade (the monograph's chapter 8 names a Kalman filter
with wave filtering as the way forward).  One block (``reset``/``step``), one numba kernel.

Heading channel: the wave-filtering Kalman filter of Fossen (2011, ch. 11.3.5, eq. 11.158-11.163) on the ship's
first-order Nomoto model (:mod:`shipsim.gnc.robust.ship_model`), interface frame (rudder positive to port turns CCW)::

    xi'    = psi_w                                          wave state (integral of the wave yaw), rad s
    psi_w' = -omega_0^2 xi - 2 lambda omega_0 psi_w + w_1   wave-frequency yaw, rad
    psi'   = r                                              low-frequency heading, rad
    r'     = (K delta - r) / T + b + w_2                    low-frequency yaw rate, rad/s
    b'     = w_3                                            yaw-acceleration disturbance (wind, current), rad/s^2

    measured heading   = psi + psi_w + v_1
    measured yaw rate  = r + psi_w' + v_2

with K = K'U/L and T = T'L/U at the estimated speed, delta the rudder commanded in the previous step.

Start: the first sample initialises the position, the velocities and the heading, the wave states and the bias
start at 0, and so does the yaw rate: one IMU sample carries the yaw-rate noise (0.29 deg/s by default), of the
order of a gentle turn's rate, and the heading controller's derivative gain turns a rate error into rudder (on
generated scenario 136 a first sample of -0.8 deg/s held the tanker's rudder hard over for its first 16 s and set
it 31 m off its leg).  A ship that does start in a turn has its rate found within the filter's time constant.

Position channel: GPS position and the GPS/IMU body-frame velocities with a kinematic model, p' = R(psi) [u, v]
with u, v random walks (Fossen 2011 ch. 11.3.4).  Its innovations are taken in the body frame, where the gains of
the two axes (along and across the ship) are constant.

Both channels are discretised by Euler at dt and use the steady-state Kalman gains of the model at the design speed
(``scipy.linalg.solve_discrete_are``); the prediction uses the model at the current estimated speed.  A sample whose
position innovation exceeds ``divergence_gate_m`` for ``divergence_steps`` consecutive steps, or a non-finite
estimate, marks the observer ``diverged`` (the run stops with status ``diverged``, naming the observer).

Kernel (``@numba.njit(cache=True)``)::

    observer_step(p, s, meas6, out6)      meas6, out6: float64[6] in the order of shipsim.state.MOTION

``s.delta`` holds the rudder command of the previous step (rad); the autopilot kernel writes it after the heading
controller runs, a graph node from ``/rudder_angle``.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np
from pydantic import Field
from scipy import linalg

from shipsim.conventions import wrap_2pi, wrap_pi
from shipsim.gnc._base import check_finite
from shipsim.gnc.robust.ship_model import ManoeuvringModel
from shipsim.gnc.sensors import SensorParams
from shipsim.models import StrictModel
from shipsim.numerics import FastCall
from shipsim.state import MOTION, NMOTION, Record

OBSERVER_STATE_DTYPE = np.dtype([
    ("initialised", np.bool_),
    ("diverged", np.bool_),
    ("x", np.float64), ("y", np.float64),  # position estimate, m
    ("u", np.float64), ("v", np.float64),  # body-frame velocity over ground, m/s
    ("xi", np.float64), ("psi_w", np.float64),  # wave states, rad s and rad
    ("psi", np.float64), ("r", np.float64), ("b", np.float64),  # LF heading rad, yaw rate rad/s, bias rad/s^2
    ("delta", np.float64),  # rudder command of the previous step, rad
    ("outliers", np.int64),  # consecutive steps with the position innovation above the gate
])
"""The observer's state record."""


class ObserverKernelParams(NamedTuple):
    """What :func:`observer_step` takes."""

    dt: float
    omega0: float
    lam: float
    K_prime: float
    T_prime: float
    L: float
    Lh: np.ndarray
    """Heading gains float64[5, 2] (states xi, psi_w, psi, r, b; measurements heading, yaw rate)."""
    La: np.ndarray
    """Along-ship gains float64[2, 2] (states position, u; measurements position, u)."""
    Lc: np.ndarray
    """Across-ship gains float64[2, 2] (states position, v; measurements position, v)."""
    gate: float
    gate_steps: int


class ObserverParams(StrictModel):
    """Noise model and wave model of the observer (SI); the measurement sigmas default to the sensor's."""

    sigma_position: float = Field(default=5.46112744197, gt=0.0, description="GPS position noise, m")
    sigma_heading: float = Field(default=0.0523599, gt=0.0, description="heading noise, rad")
    sigma_yaw_rate: float = Field(default=0.005, gt=0.0, description="yaw-rate noise, rad/s")
    sigma_velocity: float = Field(default=0.1, gt=0.0, description="surge (along-ship) velocity noise, m/s")
    sigma_sway: float = Field(default=0.23, gt=0.0, description="sway (across-ship) velocity noise, m/s")
    q_velocity: float = Field(default=0.01, gt=0.0, description="process noise of u, v, m/s^2 (random walk)")
    q_yaw_rate: float = Field(default=2e-4, gt=0.0, description="process noise of r, rad/s^2")
    q_bias: float = Field(default=2e-7, gt=0.0, description="process noise of the yaw bias, rad/s^3")
    q_wave: float = Field(default=0.001, gt=0.0, description="process noise of the wave yaw, rad/s")
    omega0: float = Field(default=0.6, gt=0.0, le=3.0, description="wave (encounter) frequency omega_0, rad/s")
    wave_damping: float = Field(default=0.1, gt=0.0, le=1.0, description="wave model damping lambda, -")
    U_design: float = Field(default=4.0, gt=0.0, le=15.0, description="speed of the steady-state gains, m/s")
    divergence_gate_m: float = Field(default=200.0, gt=0.0, description="position innovation gate, m")
    divergence_steps: int = Field(default=100, ge=1, description="consecutive steps above the gate that diverge")
    dt: float = Field(default=0.1, gt=0.0, le=1.0, description="sampling period, s")

    @classmethod
    def from_sensor(cls, sensor: SensorParams, **overrides: object) -> ObserverParams:
        """Measurement sigmas from the sensor model (floored where the sensor is off or noiseless)."""
        on = sensor.enabled
        kw: dict[str, object] = {
            "sigma_position": max(sensor.sigma_x if on else 0.0, 0.5),
            "sigma_heading": max(sensor.sigma_theta if on else 0.0, 0.002),
            "sigma_yaw_rate": max(sensor.sigma_r if on else 0.0, 2e-4),
            # eq. 5.6's propagation at the design speed: u is hardly touched by the heading noise, v by u sigma_theta
            "sigma_velocity": max(sensor.sigma_xdot if on else 0.0, 0.02),
            "sigma_sway": max(math.hypot(sensor.sigma_ydot, 4.0 * sensor.sigma_theta) if on else 0.0, 0.02),
        }
        kw.update(overrides)
        return cls(**kw)  # type: ignore[arg-type]

    def heading_gains(self, model: ManoeuvringModel) -> np.ndarray:
        """Steady-state Kalman gains of the heading channel at ``U_design``, float64[5, 2]."""
        dt, w0, lam = self.dt, self.omega0, self.wave_damping
        T = model.T(self.U_design)
        A = np.array([[0.0, 1.0, 0.0, 0.0, 0.0],
                      [-w0 * w0, -2.0 * lam * w0, 0.0, 0.0, 0.0],
                      [0.0, 0.0, 0.0, 1.0, 0.0],
                      [0.0, 0.0, 0.0, -1.0 / T, 1.0],
                      [0.0, 0.0, 0.0, 0.0, 0.0]])
        H = np.array([[0.0, 1.0, 1.0, 0.0, 0.0], [-w0 * w0, -2.0 * lam * w0, 0.0, 1.0, 0.0]])
        Qc = np.diag([0.0, self.q_wave**2, 0.0, self.q_yaw_rate**2, self.q_bias**2])
        R = np.diag([self.sigma_heading**2, self.sigma_yaw_rate**2])
        return _steady_gain(np.eye(5) + dt * A, H, Qc * dt, R)

    def axis_gains(self, sigma_velocity: float) -> np.ndarray:
        """Steady-state gains of one body axis (position, velocity) with both measured, float64[2, 2]."""
        dt = self.dt
        F = np.array([[1.0, dt], [0.0, 1.0]])
        Q = np.diag([0.0, self.q_velocity**2]) * dt
        R = np.diag([self.sigma_position**2, sigma_velocity**2])
        return _steady_gain(F, np.eye(2), Q, R)

    def kernel_params(self, model: ManoeuvringModel) -> ObserverKernelParams:
        """The kernel's record for the ship ``model``."""
        return ObserverKernelParams(
            self.dt, self.omega0, self.wave_damping, model.K_prime, model.T_prime, model.L,
            np.ascontiguousarray(self.heading_gains(model)), np.ascontiguousarray(self.axis_gains(self.sigma_velocity)),
            np.ascontiguousarray(self.axis_gains(self.sigma_sway)), self.divergence_gate_m, self.divergence_steps,
        )


def _steady_gain(F: np.ndarray, H: np.ndarray, Q: np.ndarray, R: np.ndarray) -> np.ndarray:
    """The steady-state Kalman gain of x+ = F x + w (cov Q), y = H x + v (cov R): L = P H^T (H P H^T + R)^-1 with P
    the a-priori covariance of the discrete Riccati equation."""
    Qr = Q + 1e-14 * np.eye(F.shape[0])  # keeps the Riccati solver's Hamiltonian regular for undriven states
    P = linalg.solve_discrete_are(F.T, H.T, Qr, R)
    return np.asarray(P @ H.T @ np.linalg.inv(H @ P @ H.T + R))


@numba.njit(cache=True)
def observer_step(p: ObserverKernelParams, s: Record, meas6: np.ndarray, out6: np.ndarray) -> None:
    """One observer step (predict with the model, correct with the measurements); see the module docstring."""
    m = MOTION
    if not s.initialised:
        s.initialised = True
        s.x = meas6[m.x]
        s.y = meas6[m.y]
        s.u = meas6[m.u]
        s.v = meas6[m.v]
        s.psi = meas6[m.theta]
        s.r = 0.0  # not the first (noisy) yaw-rate sample: see the module docstring
        s.xi = 0.0
        s.psi_w = 0.0
        s.b = 0.0
    else:
        dt = p.dt
        w0 = p.omega0
        # ---- predict
        c = math.cos(s.psi)
        sn = math.sin(s.psi)
        s.x += dt * (c * s.u - sn * s.v)
        s.y += dt * (sn * s.u + c * s.v)
        U = math.sqrt(s.u * s.u + s.v * s.v)
        if U < 0.5:
            U = 0.5
        K = p.K_prime * U / p.L
        T = p.T_prime * p.L / U
        xi = s.xi
        pw = s.psi_w
        s.xi = xi + dt * pw
        s.psi_w = pw + dt * (-w0 * w0 * xi - 2.0 * p.lam * w0 * pw)
        s.psi += dt * s.r
        s.r += dt * ((K * s.delta - s.r) / T + s.b)
        # ---- correct: heading channel
        e_psi = wrap_pi(meas6[m.theta] - (s.psi + s.psi_w))
        e_r = meas6[m.r] - (s.r - w0 * w0 * s.xi - 2.0 * p.lam * w0 * s.psi_w)
        Lh = p.Lh
        s.xi += Lh[0, 0] * e_psi + Lh[0, 1] * e_r
        s.psi_w += Lh[1, 0] * e_psi + Lh[1, 1] * e_r
        s.psi += Lh[2, 0] * e_psi + Lh[2, 1] * e_r
        s.r += Lh[3, 0] * e_psi + Lh[3, 1] * e_r
        s.b += Lh[4, 0] * e_psi + Lh[4, 1] * e_r
        # ---- correct: position channel, innovations in the body frame
        ex = meas6[m.x] - s.x
        ey = meas6[m.y] - s.y
        c = math.cos(s.psi)
        sn = math.sin(s.psi)
        ea = c * ex + sn * ey
        ec = -sn * ex + c * ey
        eu = meas6[m.u] - s.u
        ev = meas6[m.v] - s.v
        La = p.La
        Lc = p.Lc
        da = La[0, 0] * ea + La[0, 1] * eu
        dc = Lc[0, 0] * ec + Lc[0, 1] * ev
        s.x += c * da - sn * dc
        s.y += sn * da + c * dc
        s.u += La[1, 0] * ea + La[1, 1] * eu
        s.v += Lc[1, 0] * ec + Lc[1, 1] * ev
        if ex * ex + ey * ey > p.gate * p.gate:
            s.outliers += 1
        else:
            s.outliers = 0
        if s.outliers >= p.gate_steps:
            s.diverged = True
    s.psi = wrap_2pi(s.psi)
    if not (math.isfinite(s.x) and math.isfinite(s.y) and math.isfinite(s.psi) and math.isfinite(s.r)
            and math.isfinite(s.u) and math.isfinite(s.v) and math.isfinite(s.b)):
        s.diverged = True
    out6[m.x] = s.x
    out6[m.y] = s.y
    out6[m.theta] = s.psi
    out6[m.u] = s.u
    out6[m.v] = s.v
    out6[m.r] = s.r


class ShipObserver:
    """Observer block.  ``step(sensed6) -> estimate6`` (x, y, theta, u, v, r; LF, wave yaw removed); kernel
    :func:`observer_step`.  ``set_rudder(delta)`` gives it the previous step's rudder command (rad)."""

    def __init__(self, model: ManoeuvringModel, params: ObserverParams | None = None) -> None:
        self.model = model
        self.params = params if params is not None else ObserverParams()
        self.kernel_params = self.params.kernel_params(model)
        self.state_array = np.zeros(1, OBSERVER_STATE_DTYPE)
        """The block's state: one :data:`OBSERVER_STATE_DTYPE` record."""
        self._out = np.zeros(NMOTION)
        self._kernel = FastCall(observer_step)

    def reset(self) -> None:
        """Forget the estimate (the next sample initialises it)."""
        self.state_array[:] = np.zeros(1, OBSERVER_STATE_DTYPE)

    def set_rudder(self, delta: float) -> None:
        """The rudder command (rad) the ship was given in the previous step."""
        check_finite("ShipObserver.set_rudder", delta)
        self.state_array["delta"] = float(delta)

    def step(self, sensed6: np.ndarray) -> np.ndarray:
        """The estimate for one sample of the sensors; returns a new array."""
        z = np.ascontiguousarray(sensed6, dtype=np.float64)
        if z.shape != (NMOTION,):
            raise ValueError(f"sensed6: expected 6 values (x, y, theta, u, v, r), got shape {z.shape}")
        check_finite("ShipObserver.step", *z.tolist())
        self._kernel(self.kernel_params, self.state_array[0], z, self._out)
        return self._out.copy()

    @property
    def diverged(self) -> bool:
        """True once the estimate left the measurements (see the module docstring)."""
        return bool(self.state_array["diverged"][0])

    @property
    def bias(self) -> float:
        """The estimated yaw-acceleration disturbance, rad/s^2."""
        return float(self.state_array["b"][0])

    @property
    def wave_yaw(self) -> float:
        """The estimated wave-frequency yaw, rad."""
        return float(self.state_array["psi_w"][0])


__all__ = ["OBSERVER_STATE_DTYPE", "ObserverKernelParams", "ObserverParams", "ShipObserver", "observer_step"]
