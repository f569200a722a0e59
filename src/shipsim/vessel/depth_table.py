"""The shallow-water coefficients tabled over depth, for a run over a bathymetry (the local depth at every step).

:func:`depth_table` evaluates :func:`~shipsim.vessel.shallow.shallow_water_vessel` and
:func:`~shipsim.vessel.shallow.squat_params` (open water) once per vessel at :data:`N_NODES` depths, equally
spaced in s = -ln(1 - T/h) from 0 (deep water) to s at :data:`Q_MAX` (h/T = 1.02): the corrections grow without
bound as h -> T (the tanker's Y_vvv six-fold between h/T 1.13 and 1.08), and in s the nodes crowd where they do.
Linear interpolation in s is within 0.31 % of every exact coefficient over h/T 1.05-10 (the largest where a
piecewise correction has its kink, near h/T 2; 0.07 % at h/T 1.1; tests/test_bathymetry.py).  The kernels'
:func:`local_vessel` builds, from a row pair of the table, the vessel record at the local depth h (m): the hull's
added masses, resistance and derivatives, the propeller's wake and thrust deduction, the rudder's interaction
coefficients, and the squat (clearance h - T).  Below h/T 1.02 the shallowest node holds (the grounding check
stops a run long before).  Bank effects keep the channel's nominal depth.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from shipsim.vessel.config import Vessel
from shipsim.vessel.params import (
    NO_TABLE,
    HullParams,
    PropellerParams,
    RudderParams,
    VesselParams,
    vessel_params,
)
from shipsim.vessel.shallow import SquatParams, shallow_water_vessel, squat_params

N_NODES = 161
"""Depth nodes of the table, equally spaced in s = -ln(1 - T/h) from 0 (deep) to S_MAX."""
Q_MAX = 0.98
"""The shallowest node's T/h (h/T = 1.0204)."""
S_MAX = -math.log(1.0 - Q_MAX)
"""The table's coordinate s = -ln(1 - T/h) at the shallowest node (s = 0: deep water)."""
HULL_FIELDS = (
    "m_x",
    "m_y",
    "J_z",
    "R_0",
    "X_vv",
    "X_vr",
    "X_rr",
    "X_vvvv",
    "Y_v",
    "Y_r",
    "Y_vvv",
    "Y_vvr",
    "Y_vrr",
    "Y_rrr",
    "N_v",
    "N_r",
    "N_vvv",
    "N_vvr",
    "N_vrr",
    "N_rrr",
)
PROPELLER_FIELDS = ("t_P", "w_P0")
RUDDER_FIELDS = ("epsilon", "kappa", "t_R", "a_H", "x_H", "gamma_plus", "gamma_minus")
SQUAT_FIELDS = ("inv_v_crit", "bow", "stern")
COLUMNS = HULL_FIELDS + PROPELLER_FIELDS + RUDDER_FIELDS + SQUAT_FIELDS
"""The table's columns, in order."""
assert NO_TABLE.shape[1] == len(COLUMNS)


def depth_table(vessel: Vessel) -> np.ndarray:
    """float64[N_NODES, len(COLUMNS)]: row k the coefficients at T/h = k Q_MAX / (N_NODES - 1)."""
    out = np.empty((N_NODES, len(COLUMNS)))
    for k in range(N_NODES):
        q = 1.0 - math.exp(-k * S_MAX / (N_NODES - 1))  # T/h at node k
        depth = math.inf if q == 0.0 else vessel.draft / q
        vp = vessel_params(shallow_water_vessel(vessel, depth))
        sq = squat_params(vessel, depth) if math.isfinite(depth) else SquatParams(math.nan, 0.0, 0.0, 0.0, 0.0)
        row = (
            [getattr(vp.hull, f) for f in HULL_FIELDS]
            + [getattr(vp.propeller, f) for f in PROPELLER_FIELDS]
            + [getattr(vp.rudder, f) for f in RUDDER_FIELDS]
            + [getattr(sq, f) for f in SQUAT_FIELDS]
        )
        out[k] = row
    return out


@numba.njit(cache=True, inline="always")
def _at(t: np.ndarray, k: int, w: float, j: int) -> float:
    """Column j of table t between rows k and k + 1, at fraction w."""
    a = t[k, j]
    return a + w * (t[k + 1, j] - a)


@numba.njit(cache=True, inline="always")
def local_vessel(vp: VesselParams, table: np.ndarray, h: float) -> VesselParams:
    """``vp`` with its depth-dependent coefficients and squat at the local depth ``h`` (m; T/h interpolated in
    ``table``); the squat's screening speed 0 (the clearance is checked every step over a bathymetry)."""
    q = vp.hull.d / h if h > 0.0 else Q_MAX
    if q >= Q_MAX:
        q = Q_MAX
    f = -math.log(1.0 - q) * ((N_NODES - 1) / S_MAX)
    if f >= N_NODES - 1.0:
        f = N_NODES - 1.0
    k = int(f)
    if k > N_NODES - 2:
        k = N_NODES - 2
    w = f - k
    t = table
    h0 = vp.hull
    hull = HullParams(
        h0.L,
        h0.B,
        h0.d,
        h0.rho,
        h0.m,
        h0.x_G,
        h0.I_zG,
        _at(t, k, w, 0),
        _at(t, k, w, 1),
        _at(t, k, w, 2),
        _at(t, k, w, 3),
        _at(t, k, w, 4),
        _at(t, k, w, 5),
        _at(t, k, w, 6),
        _at(t, k, w, 7),
        _at(t, k, w, 8),
        _at(t, k, w, 9),
        _at(t, k, w, 10),
        _at(t, k, w, 11),
        _at(t, k, w, 12),
        _at(t, k, w, 13),
        _at(t, k, w, 14),
        _at(t, k, w, 15),
        _at(t, k, w, 16),
        _at(t, k, w, 17),
        _at(t, k, w, 18),
        _at(t, k, w, 19),
    )
    p0 = vp.propeller
    prop = PropellerParams(
        p0.D,
        p0.k0,
        p0.k1,
        p0.k2,
        _at(t, k, w, 20),
        _at(t, k, w, 21),
        p0.x_P,
        p0.hirano_wake,
        p0.C1,
        p0.C2_plus,
        p0.C2_minus,
        p0.astern_kt,
    )
    r0 = vp.rudder
    rud = RudderParams(
        r0.A_R,
        r0.eta,
        r0.f_alpha,
        _at(t, k, w, 22),
        _at(t, k, w, 23),
        _at(t, k, w, 24),
        _at(t, k, w, 25),
        _at(t, k, w, 26),
        r0.x_R,
        r0.l_R,
        _at(t, k, w, 27),
        _at(t, k, w, 28),
    )
    sq = SquatParams(h - h0.d, _at(t, k, w, 29), _at(t, k, w, 30), _at(t, k, w, 31), 0.0)
    return VesselParams(hull, prop, rud, vp.actuators, vp.windage, vp.u_limit, vp.r_limit, sq, vp.banks, vp.depth_table)


__all__ = ["COLUMNS", "NO_TABLE", "N_NODES", "Q_MAX", "depth_table", "local_vessel"]
