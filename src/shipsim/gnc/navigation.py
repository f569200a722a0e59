"""Navigation: GPS/IMU sensor emulation (monograph section 5.4, eq. 5.5-5.6, appendix E.3) and the state
filters (section 2.2.2: the wave notch filter of eq. 2.14 cascaded with the 6th-order Butterworth low-pass at
0.10625 Hz), streaming, with all filter memory in the state array, angle-aware for theta.

Kernels (``@numba.njit(cache=True)``); the 6-vectors are ordered (x, y, theta, u, v, r), interface frame:

``sensor_step(params, state, true6, z, out6) -> int``
    ``out6 = true6 + sigma * z``, theta wrapped to [0, 2pi).  ``z`` float64[6] standard-normal draws supplied
    by the caller, in the order x, y, theta, u, v, r.  params float64[SENSOR_NPARAMS=7]:
    [enabled, sigma_x (m), sigma_y (m), sigma_theta (rad), sigma_xdot (m/s), sigma_ydot (m/s), sigma_r (rad/s)];
    state float64[SENSOR_NSTATE=1] (unused).  Disabled: out6 = true6 (theta wrapped).  Returns 0.

``filter_step(params, state, meas6, out6) -> int``
    One sample through the cascade, for each of the six channels.  params float64[2 + 8 n_sec]:
    [n_sec, 0, sos (n_sec x 6, scipy layout b0 b1 b2 a0 a1 a2), zi (n_sec x 2, scipy.signal.sosfilt_zi)].
    state float64[2 + 12 n_sec]: [initialised, previous unwrapped theta, delay lines (6 channels x n_sec x 2)].
    The first sample initialises the delay lines to the steady state for that sample (``zi * x0``, as E.7's
    ``sosfilt(..., zi=sig[0]*zi)``); theta is unwrapped before filtering and the output wrapped to [0, 2pi).
    Returns 0.  With both filters off n_sec = 0 and the output equals the input.

The Python blocks: :class:`GpsImuSensor` owns a ``numpy.random.Generator`` (``default_rng(seed)``) and draws
``standard_normal(6)`` every step (also when disabled, so the stream does not depend on the switch); a fast
loop that pre-draws ``default_rng(seed).standard_normal((n_steps, 6))`` feeds row k to step k and gets the same
numbers bit for bit.  :class:`StateFilter` designs the SOS at construction with scipy.signal.
"""

from __future__ import annotations

import math
from typing import Literal

import numba
import numpy as np
from pydantic import Field
from scipy import signal

from shipsim.conventions import wrap_2pi, wrap_pi
from shipsim.gnc._base import GncParams, check_finite

NCHAN = 6
"""Filtered channels: x, y, theta, u, v, r."""
CH_THETA = 2

# ------------------------------------------------------------------------------------------- sensors
SE_ON, SE_SX, SE_SY, SE_STH, SE_SXD, SE_SYD, SE_SR = range(7)
SENSOR_NPARAMS = 7
SENSOR_NSTATE = 1


class SensorParams(GncParams):
    """GPS/IMU noise (eq. 5.5-5.6).  Defaults: the datasheet values of section 5.4 (see docs/gnc.md)."""

    enabled: bool = Field(default=True, description="add noise (False: the sensor passes the true state through)")
    sigma_x: float = Field(default=5.46112744197, ge=0.0, description="GPS horizontal accuracy, east, m")
    sigma_y: float = Field(default=5.46112744197, ge=0.0, description="GPS horizontal accuracy, north, m")
    sigma_theta: float = Field(default=0.0523599, ge=0.0, description="heading accuracy, rad (3 deg; text: 0.05)")
    sigma_xdot: float = Field(default=0.1, ge=0.0, description="GPS velocity accuracy, east, m/s")
    sigma_ydot: float = Field(default=0.1, ge=0.0, description="GPS velocity accuracy, north, m/s")
    sigma_r: float = Field(default=0.005, ge=0.0, description="IMU yaw-rate noise, rad/s (text; E.3 code has 0.0005)")

    def to_array(self) -> np.ndarray:
        """The kernel's params vector float64[SENSOR_NPARAMS]."""
        return np.array(
            [1.0 if self.enabled else 0.0, self.sigma_x, self.sigma_y, self.sigma_theta, self.sigma_xdot,
             self.sigma_ydot, self.sigma_r], dtype=np.float64,
        )


@numba.njit(cache=True)
def velocity_sigmas(params: np.ndarray, theta: float, u: float, v: float) -> tuple[float, float]:
    """sigma_u, sigma_v (m/s) by error propagation of [u, v] = R(theta)^T [xdot, ydot] (eq. 5.6).

    d u / d theta = v and d v / d theta = -u, so the heading terms are (v sigma_theta)^2 and (u sigma_theta)^2.
    """
    c = math.cos(theta)
    s = math.sin(theta)
    sxd = params[SE_SXD]
    syd = params[SE_SYD]
    sth = params[SE_STH]
    su = math.sqrt((c * sxd) ** 2 + (s * syd) ** 2 + (v * sth) ** 2)
    sv = math.sqrt((s * sxd) ** 2 + (c * syd) ** 2 + (u * sth) ** 2)
    return su, sv


@numba.njit(cache=True)
def sensor_step(params: np.ndarray, state: np.ndarray, true6: np.ndarray, z: np.ndarray, out6: np.ndarray) -> int:
    """Sensed state = true state + Gaussian noise (eq. 5.5); see the module docstring."""
    if params[SE_ON] == 0.0:
        for i in range(NCHAN):
            out6[i] = true6[i]
        out6[CH_THETA] = wrap_2pi(true6[CH_THETA])
        return 0
    theta = true6[CH_THETA]
    su, sv = velocity_sigmas(params, theta, true6[3], true6[4])
    out6[0] = true6[0] + params[SE_SX] * z[0]
    out6[1] = true6[1] + params[SE_SY] * z[1]
    out6[2] = wrap_2pi(theta + params[SE_STH] * z[2])
    out6[3] = true6[3] + su * z[3]
    out6[4] = true6[4] + sv * z[4]
    out6[5] = true6[5] + params[SE_SR] * z[5]
    return 0


class GpsImuSensor:
    """Sensor emulation block.  ``step(true6) -> sensed6``; kernel :func:`sensor_step`.

    ``seed`` seeds the block's own ``numpy.random.Generator``; one ``standard_normal(6)`` draw per step.
    """

    def __init__(self, params: SensorParams | None = None, seed: int | None = 0) -> None:
        self.params = params if params is not None else SensorParams()
        self.params_array = self.params.to_array()
        self.state_array = np.zeros(SENSOR_NSTATE)
        self.out_array = np.zeros(NCHAN)
        self.seed = seed
        self.rng = np.random.default_rng(seed)

    def reset(self, seed: int | None = None) -> None:
        """Restart the noise stream (from ``seed`` if given, else from the construction seed)."""
        if seed is not None:
            self.seed = seed
        self.rng = np.random.default_rng(self.seed)

    def step(self, true6: np.ndarray) -> np.ndarray:
        """Sensed (x, y, theta, u, v, r) for the true state (x, y, theta, u, v, r); returns a new array."""
        t = np.asarray(true6, dtype=np.float64)
        if t.shape != (NCHAN,):
            raise ValueError(f"true6: expected 6 values (x, y, theta, u, v, r), got shape {t.shape}")
        check_finite("GpsImuSensor.step", *t.tolist())
        z = self.rng.standard_normal(NCHAN)
        sensor_step(self.params_array, self.state_array, t, z, self.out_array)
        return self.out_array.copy()


# ------------------------------------------------------------------------------------------- filters
FILTER_HEADER = 2  # params: [n_sec, reserved]; state: [initialised, previous unwrapped theta]

# Continuous notch of eq. 2.14 (Fossen 2011), centred on the 0.083 Hz (0.52124 rad/s) wave frequency.
NOTCH_OMEGAS = (0.29124, 0.52124, 0.89124)
NOTCH_ZETA = 0.7
WAVE_FREQUENCY_HZ = 0.083


class FilterParams(GncParams):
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

    def to_array(self) -> np.ndarray:
        """The kernel's params vector float64[2 + 8 n_sec]."""
        sos = self.sos()
        n = sos.shape[0]
        zi = signal.sosfilt_zi(sos) if n > 0 else np.zeros((0, 2))
        return np.concatenate([[float(n), 0.0], sos.ravel(), np.asarray(zi).ravel()]).astype(np.float64)


def filter_state_size(params_array: np.ndarray) -> int:
    """Length of the filter state array for a params vector: 2 + 12 n_sec."""
    return FILTER_HEADER + NCHAN * 2 * int(params_array[0])


@numba.njit(cache=True)
def filter_step(params: np.ndarray, state: np.ndarray, meas6: np.ndarray, out6: np.ndarray) -> int:
    """One streaming step of the SOS cascade for the six channels; see the module docstring."""
    nsec = int(params[0])
    sos0 = FILTER_HEADER
    zi0 = FILTER_HEADER + 6 * nsec
    z0 = FILTER_HEADER
    # unwrap theta against the previous unwrapped value
    th = meas6[CH_THETA] if state[0] == 0.0 else state[1] + wrap_pi(meas6[CH_THETA] - state[1])
    state[1] = th
    if state[0] == 0.0:
        state[0] = 1.0
        for c in range(NCHAN):
            x0 = th if c == CH_THETA else meas6[c]
            for j in range(nsec):
                base = z0 + (c * nsec + j) * 2
                state[base] = params[zi0 + 2 * j] * x0
                state[base + 1] = params[zi0 + 2 * j + 1] * x0
    for c in range(NCHAN):
        xv = th if c == CH_THETA else meas6[c]
        for j in range(nsec):
            k = sos0 + 6 * j
            base = z0 + (c * nsec + j) * 2
            # transposed direct form II, as scipy.signal.sosfilt (a0 = 1)
            yv = params[k] * xv + state[base]
            state[base] = params[k + 1] * xv - params[k + 4] * yv + state[base + 1]
            state[base + 1] = params[k + 2] * xv - params[k + 5] * yv
            xv = yv
        out6[c] = xv
    out6[CH_THETA] = wrap_2pi(out6[CH_THETA])
    return 0


class StateFilter:
    """Wave notch + low-pass cascade on (x, y, theta, u, v, r).  ``step(meas6) -> filtered6``.

    Kernel :func:`filter_step`; the SOS are designed once at construction.
    """

    def __init__(self, params: FilterParams | None = None) -> None:
        self.params = params if params is not None else FilterParams()
        self.params_array = self.params.to_array()
        self.state_array = np.zeros(filter_state_size(self.params_array))
        self.out_array = np.zeros(NCHAN)

    @property
    def sos(self) -> np.ndarray:
        """The cascade's second-order sections, float64[n_sec, 6]."""
        n = int(self.params_array[0])
        return self.params_array[FILTER_HEADER:FILTER_HEADER + 6 * n].reshape(n, 6).copy()

    def reset(self) -> None:
        """Empty the delay lines (the next sample re-initialises them to its steady state)."""
        self.state_array[:] = 0.0

    def step(self, meas6: np.ndarray) -> np.ndarray:
        """Filtered (x, y, theta, u, v, r) for one sensed sample; returns a new array."""
        m = np.asarray(meas6, dtype=np.float64)
        if m.shape != (NCHAN,):
            raise ValueError(f"meas6: expected 6 values (x, y, theta, u, v, r), got shape {m.shape}")
        check_finite("StateFilter.step", *m.tolist())
        filter_step(self.params_array, self.state_array, m, self.out_array)
        return self.out_array.copy()

    def frequency_response(self, f_hz: np.ndarray) -> np.ndarray:
        """Complex response of the cascade at frequencies ``f_hz`` (Hz)."""
        sos = self.sos
        if sos.shape[0] == 0:
            return np.ones_like(np.asarray(f_hz, dtype=np.float64), dtype=complex)
        _, h = signal.sosfreqz(sos, worN=np.asarray(f_hz, dtype=np.float64), fs=1.0 / self.params.dt)
        return np.asarray(h)


__all__ = [
    "FilterParams",
    "GpsImuSensor",
    "SensorParams",
    "StateFilter",
    "filter_state_size",
    "filter_step",
    "sensor_step",
    "velocity_sigmas",
]
