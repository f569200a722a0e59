"""Waves: JONSWAP spectrum, harmonic components from the seed, first-order wave-frequency (WF) motion, mean drift.

* Spectrum (DNV-RP-C205 / Fossen 2021 eq. 10.60 form):
  S(w) = (1 - 0.287 ln g) (5/16) H_s^2 w_p^4 w^-5 exp(-1.25 (w_p/w)^4) g^exp(-(w-w_p)^2 / (2 s^2 w_p^2)),
  s = 0.07 (w <= w_p) or 0.09, with g the peak enhancement gamma.
* Components: N frequencies, one drawn uniformly inside each of N equal bins of [w_min, w_max] (so the record does
  not repeat), amplitude A_k = sqrt(2 S(w_k) dw), rescaled so that 4 sqrt(sum A_k^2 / 2) = H_s exactly, phases
  uniform in [0, 2 pi): all drawn from ``numpy.random.default_rng(seed)``.  Long-crested (one direction).
* First-order motion, superposed on the low-frequency (LF) manoeuvring state (motion superposition, Fossen 2021
  section 10.4): the kinematic long-wave RAO.  The ship's horizontal displacement is the least-squares rigid-body
  fit (surge, sway, yaw) to the deep-water particle displacement xi = -A sin(phase) along its waterline
  s in [-L/2, L/2], which gives, with chi the wave direction relative to the bow, a = k cos(chi), b = a L/2:
  surge = -A cos(chi) sinc(b) sin(p), sway = -A sin(chi) sinc(b) sin(p), yaw = -A sin(chi) a G(b) cos(p),
  G(b) = 3 (sin b - b cos b) / b^3.  The phase p = k (x cos mu + y sin mu) - w t + phi is evaluated at the ship's
  LF position, so the motion oscillates at the encounter frequency w_e = w - k U cos(chi) by construction.
  Exact as kL -> 0 (the ship follows the water), a low-pass for waves shorter than the ship; added-mass and
  resonance effects are neglected (documented in docs/vessel-model.md).
* Second-order mean drift: the short-wave asymptote for a wall-sided hull (Faltinsen 1990, eq. 5.45) per unit
  projected length, 0.5 rho g A^2 R^2, with the reflection R^2 = 1 - exp(-2 k d) (the share of the wave energy
  flux above the keel), summed over the components: X = 0.5 rho g B S cos(chi)|cos(chi)|,
  Y = 0.5 rho g L S sin(chi)|sin(chi)|, S = sum A_k^2 (1 - exp(-2 k_k d)); no yaw moment.  It acts along the
  direction of wave travel.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np

from shipsim.conventions import G
from shipsim.environment.config import Waves
from shipsim.numerics import sincos

N_TABLE = 129
"""Points of the hull transfer tables over cos(chi) in [-1, 1]."""


class WaveComponents(NamedTuple):
    """The harmonic components of a sea, one entry per component (float64[N] each)."""

    omega: np.ndarray
    """Frequency, rad/s."""
    k: np.ndarray
    """Wave number (deep water), rad/m."""
    amplitude: np.ndarray
    """Amplitude, m."""
    phase: np.ndarray
    """Phase, rad."""


class WaveField(NamedTuple):
    """The components with their hull transfer tables for one ship length: what :func:`wf_motion` takes."""

    omega: np.ndarray
    """Frequency, rad/s, float64[N]."""
    k: np.ndarray
    """Wave number, rad/m, float64[N]."""
    amplitude: np.ndarray
    """Amplitude, m, float64[N]."""
    phase: np.ndarray
    """Phase, rad, float64[N]."""
    sinc: np.ndarray
    """sinc(b) on the cos(chi) grid, float64[N, N_TABLE] (N_TABLE columns: tabulated; 0 columns: exact)."""
    ag: np.ndarray
    """a G(b) on the cos(chi) grid, rad/m, float64[N, N_TABLE] (or [N, 0])."""


def jonswap(omega: np.ndarray, hs: float, tp: float, gamma: float = 3.3) -> np.ndarray:
    """JONSWAP spectral density S(omega), m^2 s/rad, for H_s (m), T_p (s), peak enhancement gamma."""
    w = np.asarray(omega, dtype=float)
    wp = 2.0 * math.pi / tp
    sigma = np.where(w <= wp, 0.07, 0.09)
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        s_pm = (5.0 / 16.0) * hs**2 * wp**4 * w**-5.0 * np.exp(-1.25 * (wp / w) ** 4)
        peak = gamma ** np.exp(-((w - wp) ** 2) / (2.0 * sigma**2 * wp**2))
        s = (1.0 - 0.287 * math.log(gamma)) * s_pm * peak
    return np.where(w > 0.0, s, 0.0)


def wave_components(waves: Waves, seed: int) -> WaveComponents:
    """The harmonic components: omega rad/s, k rad/m (deep water), amplitude m, phase rad.

    Empty (N = 0) when H_s is zero.  Deterministic in ``seed`` (numpy Generator).
    """
    if waves.height <= 0.0:
        empty = np.zeros(0)
        return WaveComponents(empty, empty.copy(), empty.copy(), empty.copy())
    rng = np.random.default_rng(seed)
    n = waves.components
    wp = 2.0 * math.pi / waves.period
    lo, hi = waves.omega_min_ratio * wp, waves.omega_max_ratio * wp
    edges = np.linspace(lo, hi, n + 1)
    dw = edges[1] - edges[0]
    omega = edges[:-1] + dw * rng.uniform(0.0, 1.0, n)
    phase = rng.uniform(0.0, 2.0 * math.pi, n)
    amp = np.sqrt(2.0 * jonswap(omega, waves.height, waves.period, waves.gamma) * dw)
    amp *= waves.height / (4.0 * math.sqrt(0.5 * float(np.sum(amp**2))))
    return WaveComponents(omega=omega, k=omega**2 / G, amplitude=amp, phase=phase)


def _hull_factors(k: np.ndarray, c: np.ndarray, length: float) -> tuple[np.ndarray, np.ndarray]:
    """sinc(b) and a G(b) with a = k c, b = a L / 2 (the kinematic RAO factors), vectorised, exact forms."""
    a = k * c
    b = 0.5 * a * length
    small = np.abs(b) < 0.05
    bs = np.where(small, 1.0, b)
    sinc = np.where(small, 1.0 - b * b / 6.0 + b**4 / 120.0, np.sin(bs) / bs)
    g3 = np.where(small, 1.0 - b * b / 10.0 + b**4 / 280.0, 3.0 * (np.sin(bs) - bs * np.cos(bs)) / bs**3)
    return sinc, a * g3


def wave_field(components: WaveComponents, length: float, *, tabulated: bool = True) -> WaveField:
    """The components with the hull transfer tables for a ship of length L (m).

    ``sinc`` and ``ag`` hold sinc(b) and a G(b) (rad/m) on the grid cos(chi) = -1 + 2 j / (N_TABLE - 1);
    :func:`wf_motion` interpolates them linearly (error below 3e-4 of the component amplitude at the spectral
    peak), which saves a sine, a cosine and two divisions per component per step.  ``tabulated=False`` gives
    empty tables, and :func:`wf_motion` then evaluates the exact forms.
    """
    n = components.omega.shape[0]
    m = N_TABLE if tabulated else 0
    sinc_t = np.zeros((n, m))
    ag_t = np.zeros((n, m))
    if tabulated:
        c = np.linspace(-1.0, 1.0, N_TABLE)
        for i in range(n):
            sinc_t[i], ag_t[i] = _hull_factors(np.full(N_TABLE, components.k[i]), c, length)
    return WaveField(omega=np.ascontiguousarray(components.omega), k=np.ascontiguousarray(components.k),
                     amplitude=np.ascontiguousarray(components.amplitude),
                     phase=np.ascontiguousarray(components.phase), sinc=sinc_t, ag=ag_t)


def drift_sum(components: WaveComponents, draft: float) -> float:
    """S = sum_k A_k^2 (1 - exp(-2 k_k d)), m^2: the mean-drift weight of a sea on a hull of draft d (m)."""
    if components.omega.shape[0] == 0:
        return 0.0
    a = components.amplitude
    k = components.k
    return float(np.sum(a * a * (1.0 - np.exp(-2.0 * k * draft))))


@numba.njit(cache=True, inline="always")
def drift_loads(c: float, s: float, s_drift: float, rho: float, length: float, beam: float) -> tuple[float, float]:
    """Mean second-order drift (X forward, Y to port), N, for waves travelling at chi CCW from the bow.

    ``c``, ``s``: cos(chi), sin(chi); ``s_drift``: :func:`drift_sum`, m^2.
    """
    f = 0.5 * rho * G * s_drift
    return f * beam * c * abs(c), f * length * s * abs(s)


@numba.njit(cache=True, fastmath={"contract", "reassoc"})
def wf_motion(
    x: float, y: float, theta: float, xdot: float, ydot: float, t: float, mu: float, length: float,
    waves: WaveField,
) -> tuple[float, float, float, float, float, float]:
    """First-order WF motion of a ship at LF pose (x, y, theta) moving at (xdot, ydot) over ground, time t.

    ``mu``: wave travel direction (rad from east CCW).  Returns the body-frame WF surge, sway (port), yaw (CCW)
    displacements (m, m, rad) and their rates (m/s, m/s, rad/s).  No allocation.  Compiled with the
    reassociation and contraction fast-math flags only (so the component sum vectorises; no NaN/inf
    assumptions): results are bit-for-bit reproducible on one machine, and may differ in the last bits on a CPU
    with other vector instructions.
    """
    chi = mu - theta
    schi, cchi = sincos(chi)
    sm, cm = sincos(mu)
    s_w = x * cm + y * sm
    v_w = xdot * cm + ydot * sm
    tabulated = waves.sinc.shape[1] == N_TABLE
    fj = (cchi + 1.0) * 0.5 * (N_TABLE - 1)
    j = min(max(int(fj), 0), N_TABLE - 2)
    fr = fj - j
    # sums over the components of A sinc(b) sin(p), A sinc(b) w_e cos(p), A a G(b) cos(p), A a G(b) w_e sin(p)
    s_sin = 0.0
    s_cos_we = 0.0
    y_cos = 0.0
    y_sin_we = 0.0
    omega = waves.omega
    wk = waves.k
    wamp = waves.amplitude
    wphase = waves.phase
    n = omega.shape[0]
    if tabulated:  # the hot path: its own loop, without branches, so that it vectorises
        sinc_t = waves.sinc
        ag_t = waves.ag
        for i in range(n):
            w = omega[i]
            k = wk[i]
            amp = wamp[i]
            p = k * s_w - w * t + wphase[i]
            we = w - k * v_w
            sinc = sinc_t[i, j] + fr * (sinc_t[i, j + 1] - sinc_t[i, j])
            ag = ag_t[i, j] + fr * (ag_t[i, j + 1] - ag_t[i, j])
            spp, cpp = sincos(p)
            h = amp * sinc
            hy = amp * ag
            s_sin += h * spp
            s_cos_we += h * we * cpp
            y_cos += hy * cpp
            y_sin_we += hy * we * spp
    else:
        for i in range(n):
            w = omega[i]
            k = wk[i]
            amp = wamp[i]
            p = k * s_w - w * t + wphase[i]
            we = w - k * v_w
            a = k * cchi
            b = 0.5 * a * length
            if abs(b) < 0.05:  # series: sinc = 1 - b^2/6 + b^4/120, G = 1 - b^2/10 + b^4/280
                b2 = b * b
                sinc = 1.0 - b2 * (1.0 / 6.0 - b2 / 120.0)
                ag = a * (1.0 - b2 * (0.1 - b2 / 280.0))
            else:
                sb, cb = sincos(b)
                sinc = sb / b
                ag = a * 3.0 * (sb - b * cb) / (b * b * b)
            spp, cpp = sincos(p)
            h = amp * sinc
            hy = amp * ag
            s_sin += h * spp
            s_cos_we += h * we * cpp
            y_cos += hy * cpp
            y_sin_we += hy * we * spp
    sx = -cchi * s_sin
    sy = -schi * s_sin
    vx = cchi * s_cos_we
    vy = schi * s_cos_we
    s_yaw = -schi * y_cos
    v_yaw = -schi * y_sin_we
    return sx, sy, s_yaw, vx, vy, v_yaw
