"""Navigation: GPS/IMU sensor emulation (monograph section 5.4, eq. 5.5-5.6, appendix E.3) and the state
filters (section 2.2.2: the wave notch filter of eq. 2.14 cascaded with the 6th-order Butterworth low-pass at
0.10625 Hz), streaming, with all filter memory in the state array, angle-aware for theta.

Kernels (``@numba.njit(cache=True)``); the motion vectors are float64[6] in the order of
:data:`shipsim.state.MOTION` (x, y, theta, u, v, r), interface frame:

``sensor_step(p, true6, z, out6)``
    ``out6 = true6 + sigma * z``, theta wrapped to [0, 2pi).  ``z`` float64[6] standard-normal draws supplied
    by the caller, in the motion order.  ``p``: :class:`SensorKernelParams` (``enabled``, sigmas in m, rad,
    m/s, rad/s).  Disabled: out6 = true6 (theta wrapped).

``filter_step(p, s, meas6, out6)``
    One sample through the cascade, for each of the six channels.  ``p``: :class:`FilterKernelParams` (the
    second-order sections ``sos`` float64[n_sec, 6] in scipy's layout b0 b1 b2 a0 a1 a2, and ``zi``
    float64[n_sec, 2] from scipy.signal.sosfilt_zi); ``s``: a :data:`FILTER_STATE_DTYPE` record (initialised
    flag, previous unwrapped theta, delay lines ``z[channel, section, 2]``).  The first sample initialises the
    delay lines to the steady state for that sample (``zi * x0``, as E.7's ``sosfilt(..., zi=sig[0]*zi)``);
    theta is unwrapped before filtering and the output wrapped to [0, 2pi).  With both filters off n_sec = 0
    and the output equals the input.

The Python blocks: :class:`GpsImuSensor` owns a ``numpy.random.Generator`` (``default_rng(seed)``) and draws
``standard_normal(6)`` every step (also when disabled, so the stream does not depend on the switch); a fast
loop that pre-draws ``default_rng(seed).standard_normal((n_steps, 6))`` feeds row k to step k and gets the same
numbers bit for bit.  :class:`StateFilter` designs the SOS at construction with scipy.signal.
"""

from __future__ import annotations

import math
from typing import Literal, NamedTuple

import numba
import numpy as np
from pydantic import Field
from scipy import signal

from shipsim.conventions import wrap_2pi, wrap_pi
from shipsim.gnc._base import check_finite
from shipsim.models import StrictModel
from shipsim.numerics import FastCall
from shipsim.state import MOTION, NMOTION, Record

# ------------------------------------------------------------------------------------------- sensors


class SensorKernelParams(NamedTuple):
    """What :func:`sensor_step` takes (see :class:`SensorParams` for the meaning and units)."""

    enabled: bool
    sigma_x: float
    sigma_y: float
    sigma_theta: float
    sigma_xdot: float
    sigma_ydot: float
    sigma_r: float


class SensorParams(StrictModel):
    """GPS/IMU noise (eq. 5.5-5.6).  Defaults: the datasheet values of section 5.4 (see docs/gnc.md)."""

    enabled: bool = Field(default=True, description="add noise (False: the sensor passes the true state through)")
    sigma_x: float = Field(default=5.46112744197, ge=0.0, description="GPS horizontal accuracy, east, m")
    sigma_y: float = Field(default=5.46112744197, ge=0.0, description="GPS horizontal accuracy, north, m")
    sigma_theta: float = Field(default=0.0523599, ge=0.0, description="heading accuracy, rad (3 deg; text: 0.05)")
    sigma_xdot: float = Field(default=0.1, ge=0.0, description="GPS velocity accuracy, east, m/s")
    sigma_ydot: float = Field(default=0.1, ge=0.0, description="GPS velocity accuracy, north, m/s")
    sigma_r: float = Field(default=0.005, ge=0.0, description="IMU yaw-rate noise, rad/s (text; E.3 code has 0.0005)")

    def kernel_params(self) -> SensorKernelParams:
        """The kernel's record."""
        return SensorKernelParams(self.enabled, self.sigma_x, self.sigma_y, self.sigma_theta, self.sigma_xdot,
                                  self.sigma_ydot, self.sigma_r)


@numba.njit(cache=True)
def velocity_sigmas(p: SensorKernelParams, theta: float, u: float, v: float) -> tuple[float, float]:
    """sigma_u, sigma_v (m/s) by error propagation of [u, v] = R(theta)^T [xdot, ydot] (eq. 5.6).

    d u / d theta = v and d v / d theta = -u, so the heading terms are (v sigma_theta)^2 and (u sigma_theta)^2.
    """
    c = math.cos(theta)
    s = math.sin(theta)
    sxd = p.sigma_xdot
    syd = p.sigma_ydot
    sth = p.sigma_theta
    su = math.sqrt((c * sxd) ** 2 + (s * syd) ** 2 + (v * sth) ** 2)
    sv = math.sqrt((s * sxd) ** 2 + (c * syd) ** 2 + (u * sth) ** 2)
    return su, sv


@numba.njit(cache=True)
def sensor_step(p: SensorKernelParams, true6: np.ndarray, z: np.ndarray, out6: np.ndarray) -> None:
    """Sensed motion = true motion + Gaussian noise (eq. 5.5); see the module docstring."""
    m = MOTION
    if not p.enabled:
        for i in range(NMOTION):
            out6[i] = true6[i]
        out6[m.theta] = wrap_2pi(true6[m.theta])
        return
    theta = true6[m.theta]
    su, sv = velocity_sigmas(p, theta, true6[m.u], true6[m.v])
    out6[m.x] = true6[m.x] + p.sigma_x * z[m.x]
    out6[m.y] = true6[m.y] + p.sigma_y * z[m.y]
    out6[m.theta] = wrap_2pi(theta + p.sigma_theta * z[m.theta])
    out6[m.u] = true6[m.u] + su * z[m.u]
    out6[m.v] = true6[m.v] + sv * z[m.v]
    out6[m.r] = true6[m.r] + p.sigma_r * z[m.r]


class GpsImuSensor:
    """Sensor emulation block.  ``step(true6) -> sensed6``; kernel :func:`sensor_step`.

    ``seed`` seeds the block's own ``numpy.random.Generator``; one ``standard_normal(6)`` draw per step.
    """

    def __init__(self, params: SensorParams | None = None, seed: int | None = 0) -> None:
        self.params = params if params is not None else SensorParams()
        self.kernel_params = self.params.kernel_params()
        self._out = np.zeros(NMOTION)
        self._kernel = FastCall(sensor_step)
        self.seed = seed
        self.rng = np.random.default_rng(seed)

    def reset(self, seed: int | None = None) -> None:
        """Restart the noise stream (from ``seed`` if given, else from the construction seed)."""
        if seed is not None:
            self.seed = seed
        self.rng = np.random.default_rng(self.seed)

    def step(self, true6: np.ndarray) -> np.ndarray:
        """Sensed (x, y, theta, u, v, r) for the true state (x, y, theta, u, v, r); returns a new array."""
        t = np.ascontiguousarray(true6, dtype=np.float64)
        if t.shape != (NMOTION,):
            raise ValueError(f"true6: expected 6 values (x, y, theta, u, v, r), got shape {t.shape}")
        check_finite("GpsImuSensor.step", *t.tolist())
        z = self.rng.standard_normal(NMOTION)
        self._kernel(self.kernel_params, t, z, self._out)
        return self._out.copy()


# ------------------------------------------------------------------------------------------- filters
MAX_SECTIONS = 12
"""Most second-order sections the cascade may have (a 12th-order low-pass and a 6th-order band-stop)."""

FILTER_STATE_DTYPE = np.dtype([
    ("initialised", np.bool_),
    ("theta_prev", np.float64),  # previous unwrapped theta, rad
    ("z", np.float64, (NMOTION, MAX_SECTIONS, 2)),  # delay lines: channel, section, 2
])
"""The filter's state record (one size for every cascade, so one compiled kernel serves them all)."""


class FilterKernelParams(NamedTuple):
    """What :func:`filter_step` takes: the cascade's sections and their steady-state initial conditions."""

    sos: np.ndarray
    """float64[n_sec, 6], scipy layout b0 b1 b2 a0 a1 a2 (a0 = 1)."""
    zi: np.ndarray
    """float64[n_sec, 2], scipy.signal.sosfilt_zi of ``sos`` (for a unit step)."""

# Continuous notch of eq. 2.14 (Fossen 2011), centred on the 0.083 Hz (0.52124 rad/s) wave frequency.
NOTCH_OMEGAS = (0.29124, 0.52124, 0.89124)
NOTCH_ZETA = 0.7
WAVE_FREQUENCY_HZ = 0.083


class FilterParams(StrictModel):
    """Wave notch + noise low-pass (section 2.2.2).  Defaults: the monograph's text (eq. 2.14, 2.17)."""

    notch: bool = Field(default=True, description="wave notch filter on")
    notch_kind: Literal["fossen", "butter_bandstop"] = Field(
        default="fossen",
        description="fossen: eq. 2.14 bilinear-transformed (text); butter_bandstop: the 6th-order Butterworth "
        "band-stop 0.04635-0.14185 Hz that E.7 actually runs",
    )
    notch_zeta: float = Field(default=NOTCH_ZETA, gt=0.0, description="zeta of eq. 2.14, -")
    notch_omegas: tuple[float, float, float] = Field(default=NOTCH_OMEGAS, description="w_1..w_3 of eq. 2.14, rad/s")
    bandstop_hz: tuple[float, float] = Field(default=(0.046352285679, 0.14184525164), description="band-stop edges, Hz")
    lowpass: bool = Field(default=True, description="Butterworth low-pass noise filter on")
    lowpass_order: int = Field(default=6, ge=1, le=12, description="Butterworth order")
    lowpass_cutoff_hz: float = Field(default=0.10625, gt=0.0, description="low-pass cut-off, Hz")
    dt: float = Field(default=0.1, gt=0.0, le=1.0, description="sampling period T_s, s")

    def notch_sos(self) -> np.ndarray:
        """Second-order sections of the wave filter, float64[k, 6] (k = 0 when off)."""
        fs = 1.0 / self.dt
        if not self.notch:
            return np.zeros((0, 6))
        if self.notch_kind == "butter_bandstop":
            return np.asarray(signal.butter(6, list(self.bandstop_hz), "bandstop", fs=fs, output="sos"))
        num = np.array([1.0])
        den = np.array([1.0])
        for w in self.notch_omegas:
            num = np.polymul(num, [1.0, 2.0 * self.notch_zeta * w, w * w])
            den = np.polymul(den, [1.0, 2.0 * w, w * w])
        z, p, k = signal.tf2zpk(num, den)
        zz, pz, kz = signal.bilinear_zpk(z, p, k, fs)  # s = 2 fs (1 - z^-1)/(1 + z^-1), eq. 2.15
        return np.asarray(signal.zpk2sos(zz, pz, kz))

    def lowpass_sos(self) -> np.ndarray:
        """Second-order sections of the noise low-pass, float64[k, 6] (k = 0 when off)."""
        if not self.lowpass:
            return np.zeros((0, 6))
        return np.asarray(signal.butter(self.lowpass_order, self.lowpass_cutoff_hz, fs=1.0 / self.dt, output="sos"))

    def sos(self) -> np.ndarray:
        """The cascade (notch first, then low-pass, eq. 2.19) as float64[n_sec, 6]."""
        return np.ascontiguousarray(np.vstack([self.notch_sos(), self.lowpass_sos()]))

    def kernel_params(self) -> FilterKernelParams:
        """The kernel's record: the cascade's sections and their ``sosfilt_zi``."""
        sos = self.sos()
        n = sos.shape[0]
        if n > MAX_SECTIONS:
            raise ValueError(f"the filter cascade has {n} second-order sections; at most {MAX_SECTIONS}")
        zi = signal.sosfilt_zi(sos) if n > 0 else np.zeros((0, 2))
        return FilterKernelParams(sos=np.ascontiguousarray(sos, dtype=np.float64),
                                  zi=np.ascontiguousarray(zi, dtype=np.float64))


@numba.njit(cache=True)
def filter_step(p: FilterKernelParams, s: Record, meas6: np.ndarray, out6: np.ndarray) -> None:
    """One streaming step of the SOS cascade for the six channels; see the module docstring."""
    nsec = p.sos.shape[0]
    sos = p.sos
    zi = p.zi
    z = s.z
    th_c = MOTION.theta
    # unwrap theta against the previous unwrapped value
    th = meas6[th_c] if not s.initialised else s.theta_prev + wrap_pi(meas6[th_c] - s.theta_prev)
    s.theta_prev = th
    if not s.initialised:
        s.initialised = True
        for c in range(NMOTION):
            x0 = th if c == th_c else meas6[c]
            for j in range(nsec):
                z[c, j, 0] = zi[j, 0] * x0
                z[c, j, 1] = zi[j, 1] * x0
    for c in range(NMOTION):
        xv = th if c == th_c else meas6[c]
        for j in range(nsec):
            # transposed direct form II, as scipy.signal.sosfilt (a0 = 1)
            yv = sos[j, 0] * xv + z[c, j, 0]
            z[c, j, 0] = sos[j, 1] * xv - sos[j, 4] * yv + z[c, j, 1]
            z[c, j, 1] = sos[j, 2] * xv - sos[j, 5] * yv
            xv = yv
        out6[c] = xv
    out6[th_c] = wrap_2pi(out6[th_c])


class StateFilter:
    """Wave notch + low-pass cascade on (x, y, theta, u, v, r).  ``step(meas6) -> filtered6``.

    Kernel :func:`filter_step`; the SOS are designed once at construction.
    """

    def __init__(self, params: FilterParams | None = None) -> None:
        self.params = params if params is not None else FilterParams()
        self.kernel_params = self.params.kernel_params()
        self.state_array = np.zeros(1, FILTER_STATE_DTYPE)
        """The block's state: one :data:`FILTER_STATE_DTYPE` record."""
        self._out = np.zeros(NMOTION)
        self._kernel = FastCall(filter_step)

    @property
    def sos(self) -> np.ndarray:
        """The cascade's second-order sections, float64[n_sec, 6]."""
        return self.kernel_params.sos.copy()

    def reset(self) -> None:
        """Empty the delay lines (the next sample re-initialises them to its steady state)."""
        self.state_array[:] = np.zeros(1, FILTER_STATE_DTYPE)

    def step(self, meas6: np.ndarray) -> np.ndarray:
        """Filtered (x, y, theta, u, v, r) for one sensed sample; returns a new array."""
        m = np.ascontiguousarray(meas6, dtype=np.float64)
        if m.shape != (NMOTION,):
            raise ValueError(f"meas6: expected 6 values (x, y, theta, u, v, r), got shape {m.shape}")
        check_finite("StateFilter.step", *m.tolist())
        self._kernel(self.kernel_params, self.state_array[0], m, self._out)
        return self._out.copy()

    def frequency_response(self, f_hz: np.ndarray) -> np.ndarray:
        """Complex response of the cascade at frequencies ``f_hz`` (Hz)."""
        sos = self.sos
        if sos.shape[0] == 0:
            return np.ones_like(np.asarray(f_hz, dtype=np.float64), dtype=complex)
        _, h = signal.sosfreqz(sos, worN=np.asarray(f_hz, dtype=np.float64), fs=1.0 / self.params.dt)
        return np.asarray(h)


__all__ = [
    "FILTER_STATE_DTYPE",
    "FilterKernelParams",
    "FilterParams",
    "GpsImuSensor",
    "SensorKernelParams",
    "SensorParams",
    "StateFilter",
    "filter_step",
    "sensor_step",
    "velocity_sigmas",
]
