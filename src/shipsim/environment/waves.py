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

import numba
import numpy as np

from shipsim.conventions import G
from shipsim.environment.config import Waves

# columns of the wave component table
W_OMEGA = 0
W_K = 1
W_AMP = 2
W_PHASE = 3
NW = 4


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


def wave_components(waves: Waves, seed: int) -> np.ndarray:
    """The harmonic components (N, 4): omega rad/s, k rad/m (deep water), amplitude m, phase rad.

    Empty (0, 4) when H_s is zero.  Deterministic in ``seed`` (numpy Generator).
    """
    if waves.height <= 0.0:
        return np.zeros((0, NW))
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
    table = np.empty((n, NW))
    table[:, W_OMEGA] = omega
    table[:, W_K] = omega**2 / G
    table[:, W_AMP] = amp
    table[:, W_PHASE] = phase
    return table


def drift_sum(components: np.ndarray, draft: float) -> float:
    """S = sum_k A_k^2 (1 - exp(-2 k_k d)), m^2: the mean-drift weight of a sea on a hull of draft d (m)."""
    if components.shape[0] == 0:
        return 0.0
    a = components[:, W_AMP]
    k = components[:, W_K]
    return float(np.sum(a * a * (1.0 - np.exp(-2.0 * k * draft))))


@numba.njit(cache=True)
def drift_loads(chi: float, s_drift: float, rho: float, length: float, beam: float) -> tuple[float, float]:
    """Mean second-order drift (X forward, Y to port), N, for waves travelling at chi (rad, CCW from the bow)."""
    c = math.cos(chi)
    s = math.sin(chi)
    f = 0.5 * rho * G * s_drift
    return f * beam * c * abs(c), f * length * s * abs(s)


@numba.njit(cache=True)
def wf_motion(
    x: float, y: float, theta: float, xdot: float, ydot: float, t: float, mu: float, length: float,
    waves: np.ndarray,
) -> tuple[float, float, float, float, float, float]:
    """First-order WF motion of a ship at LF pose (x, y, theta) moving at (xdot, ydot) over ground, time t.

    ``mu``: wave travel direction (rad from east CCW).  Returns the body-frame WF surge, sway (port), yaw (CCW)
    displacements (m, m, rad) and their rates (m/s, m/s, rad/s).  No allocation.
    """
    chi = mu - theta
    cchi = math.cos(chi)
    schi = math.sin(chi)
    cm = math.cos(mu)
    sm = math.sin(mu)
    s_w = x * cm + y * sm
    v_w = xdot * cm + ydot * sm
    sx = 0.0
    sy = 0.0
    sp = 0.0
    vx = 0.0
    vy = 0.0
    vpsi = 0.0
    for i in range(waves.shape[0]):
        w = waves[i, W_OMEGA]
        k = waves[i, W_K]
        amp = waves[i, W_AMP]
        p = k * s_w - w * t + waves[i, W_PHASE]
        we = w - k * v_w
        a = k * cchi
        b = 0.5 * a * length
        if abs(b) < 1e-3:
            sinc = 1.0 - b * b / 6.0
            g3 = 1.0 - b * b / 10.0
        else:
            sb = math.sin(b)
            cb = math.cos(b)
            sinc = sb / b
            g3 = 3.0 * (sb - b * cb) / (b * b * b)
        spp = math.sin(p)
        cpp = math.cos(p)
        h = amp * sinc
        sx -= h * cchi * spp
        sy -= h * schi * spp
        vx += h * cchi * we * cpp
        vy += h * schi * we * cpp
        hy = amp * schi * a * g3
        sp -= hy * cpp
        vpsi -= hy * we * spp
    return sx, sy, sp, vx, vy, vpsi
