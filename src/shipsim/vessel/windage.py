"""The vessel's windage: wind loads after Blendermann (1994), compiled (the environment gives only the wind).

Blendermann, W. (1994) "Parameter identification of wind loads on ships", J. Wind Eng. Ind. Aerodyn. 51:339-351,
in the form tabulated in Fossen's MSS toolbox (``blendermann94.m``):

* C_X = -CDl cos(gamma) / D,  C_Y = CDt sin(gamma) / D,  D = 1 - 0.5 delta (1 - CDl/CDt) sin^2(2 gamma),
  CDl = CDl_AF(gamma) A_F / A_L (CDl_AF the bow value for |gamma| < 90 deg, the stern value otherwise);
* X = q C_X A_L, Y = q C_Y A_L, N = Y (s_L - 0.18 (|gamma| - pi/2) L), q = 0.5 rho_air V_A^2,

with gamma the angle the apparent wind comes FROM, relative to the bow (here positive from port, interface frame)
and the side force pushing the ship away from the wind.  Moment about midship.
"""

from __future__ import annotations

import math

import numba

from shipsim.vessel.params import WindageParams


@numba.njit(cache=True, inline="always")
def wind_loads(ua: float, va: float, rho_air: float, w: WindageParams) -> tuple[float, float, float]:
    """Wind loads (X forward N, Y to port N, N counterclockwise N m about midship), interface body frame.

    ``ua``, ``va``: the apparent air velocity relative to the ship in the body frame (m/s, forward / to port):
    a head wind has ``ua < 0``.
    """
    v2 = ua * ua + va * va
    if v2 <= 0.0:
        return 0.0, 0.0, 0.0
    gamma = math.atan2(-va, -ua)  # direction the wind comes from, CCW from the bow (port positive)
    vabs = math.sqrt(v2)
    cg = -ua / vabs
    sg = -va / vabs
    ag = abs(gamma)
    a_l = w.A_L
    cdl_af = w.CDl_bow if cg > 0.0 else w.CDl_stern
    cdl = cdl_af * w.A_F / a_l
    cdt = w.CDt
    s2g = 2.0 * sg * cg
    den = 1.0 - 0.5 * w.delta * (1.0 - cdl / cdt) * s2g * s2g
    q = 0.5 * rho_air * v2
    cx = -cdl * cg / den
    cy = -cdt * sg / den  # wind from port (gamma > 0) pushes to starboard
    x = q * cx * a_l
    y = q * cy * a_l
    n = y * (w.s_L - 0.18 * (ag - 0.5 * math.pi) * w.L)
    return x, y, n
