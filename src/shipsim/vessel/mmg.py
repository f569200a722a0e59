"""The MMG standard-method manoeuvring model (Yasukawa & Yoshimura 2015), compiled with numba.

Everything here works in the MODEL frame (x forward, y starboard, z down, r clockwise, rudder positive for a
starboard turn) on velocities RELATIVE TO THE WATER; :mod:`shipsim.simulator` converts from the interface frame
through :mod:`shipsim.conventions` before calling :func:`mmg_accelerations`.

A vessel is packed into a flat float64 vector ``vp`` (indices below) so that the kernels take only arrays.
Equations (YY15 eq. 4-20; see docs/vessel-model.md):

* (m+m_x) du - (m+m_y) v_m r - x_G m r^2 = X_H + X_P + X_R + X_E
* (m+m_y) dv_m + (m+m_x) u r + x_G m dr = Y_H + Y_R + Y_E
* (I_zG + x_G^2 m + J_z) dr + x_G m (dv_m + u r) = N_H + N_R + N_E     (moments about midship)

with v_m the sway velocity at midship and X_E, Y_E, N_E the environmental loads (wind, wave drift).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from shipsim.vessel.config import Vessel
from shipsim.vessel.fastmath import sincos

# ---- indices into the packed vessel vector vp ----
VP_L = 0
VP_B = 1
VP_D = 2
VP_RHO = 3
VP_M = 4
VP_XG = 5
VP_IZG = 6
VP_MX = 7
VP_MY = 8
VP_JZ = 9
VP_R0 = 10
VP_XVV = 11
VP_XVR = 12
VP_XRR = 13
VP_XVVVV = 14
VP_YV = 15
VP_YR = 16
VP_YVVV = 17
VP_YVVR = 18
VP_YVRR = 19
VP_YRRR = 20
VP_NV = 21
VP_NR = 22
VP_NVVV = 23
VP_NVVR = 24
VP_NVRR = 25
VP_NRRR = 26
VP_DP = 27
VP_K0 = 28
VP_K1 = 29
VP_K2 = 30
VP_TP = 31
VP_WP0 = 32
VP_XP = 33
VP_WAKE_MODEL = 34  # 0 = Yasukawa 2015 (C1/C2), 1 = Hirano exp(-4 beta_P^2)
VP_C1 = 35
VP_C2P = 36
VP_C2M = 37
VP_KT_ASTERN = 38
VP_AR = 39
VP_ETA = 40
VP_FALPHA = 41
VP_EPS = 42
VP_KAPPA = 43
VP_TR = 44
VP_AH = 45
VP_XH = 46  # dimensional, m
VP_XR = 47  # dimensional, m
VP_LR = 48  # non-dimensional l'_R
VP_GRP = 49
VP_GRM = 50
VP_DELTA_MAX = 51  # rad
VP_DELTA_RATE = 52  # rad/s
VP_N_MAX = 53  # rev/s
VP_N_MIN = 54  # rev/s (<= 0)
VP_N_RATE = 55  # rev/s^2
VP_AF = 56
VP_AL = 57
VP_SL = 58
VP_CDT = 59
VP_CDL_BOW = 60
VP_CDL_STERN = 61
VP_WDELTA = 62
VP_U_LIMIT = 63  # runaway bound on |u|, |v|, m/s
VP_R_LIMIT = 64  # runaway bound on |r|, rad/s
NVP = 65

U_MIN = 0.05
"""Floor of the relative speed U (m/s) in the non-dimensional hull terms (the MMG model is a cruising model)."""


def pack_vessel(vessel: Vessel) -> np.ndarray:
    """The vessel as the flat float64[NVP] parameter vector the compiled kernels take (SI, model frame)."""
    v = vessel
    q2 = 0.5 * v.rho * v.L_pp**2 * v.draft
    h, p, rd, w = v.hull, v.propeller, v.rudder, v.windage
    vp = np.zeros(NVP)
    vp[VP_L], vp[VP_B], vp[VP_D], vp[VP_RHO] = v.L_pp, v.beam, v.draft, v.rho
    vp[VP_M], vp[VP_XG], vp[VP_IZG] = v.mass, v.x_G, v.I_zG
    vp[VP_MX] = v.added_mass.m_x_dash * q2
    vp[VP_MY] = v.added_mass.m_y_dash * q2
    vp[VP_JZ] = v.added_mass.J_z_dash * q2 * v.L_pp**2
    vp[VP_R0:VP_NRRR + 1] = [
        h.R_0_dash, h.X_vv, h.X_vr, h.X_rr, h.X_vvvv,
        h.Y_v, h.Y_r, h.Y_vvv, h.Y_vvr, h.Y_vrr, h.Y_rrr,
        h.N_v, h.N_r, h.N_vvv, h.N_vvr, h.N_vrr, h.N_rrr,
    ]
    vp[VP_DP], vp[VP_K0], vp[VP_K1], vp[VP_K2] = p.diameter, p.k0, p.k1, p.k2
    vp[VP_TP], vp[VP_WP0], vp[VP_XP] = p.t_P, p.w_P0, p.x_P_dash
    vp[VP_WAKE_MODEL] = 0.0 if p.wake_model == "yasukawa2015" else 1.0
    vp[VP_C1], vp[VP_C2P], vp[VP_C2M], vp[VP_KT_ASTERN] = p.C1, p.C2_plus, p.C2_minus, p.astern_kt
    vp[VP_AR], vp[VP_ETA], vp[VP_FALPHA] = rd.area, v.eta, rd.f_alpha
    vp[VP_EPS], vp[VP_KAPPA], vp[VP_TR], vp[VP_AH] = rd.epsilon, rd.kappa, rd.t_R, rd.a_H
    vp[VP_XH], vp[VP_XR], vp[VP_LR] = rd.x_H_dash * v.L_pp, rd.x_R_dash * v.L_pp, rd.l_R_dash
    vp[VP_GRP], vp[VP_GRM] = rd.gamma_R_plus, rd.gamma_R_minus
    vp[VP_DELTA_MAX], vp[VP_DELTA_RATE] = rd.max_angle, rd.max_rate
    vp[VP_N_MAX], vp[VP_N_MIN], vp[VP_N_RATE] = p.max_rev_s, p.min_rev_s, p.max_rate
    vp[VP_AF], vp[VP_AL], vp[VP_SL] = w.frontal_area, w.lateral_area, w.centroid_x
    vp[VP_CDT], vp[VP_CDL_BOW], vp[VP_CDL_STERN], vp[VP_WDELTA] = w.CDt, w.CDl_AF_bow, w.CDl_AF_stern, w.delta
    # runaway bounds: far beyond anything a displacement ship can do (5x its hull speed sqrt(g L) / 2)
    vp[VP_U_LIMIT] = 2.5 * math.sqrt(9.81 * v.L_pp) + 10.0
    vp[VP_R_LIMIT] = 1.0
    return vp


@numba.njit(cache=True)
def propeller_thrust(u: float, beta: float, r_dash: float, n: float, vp: np.ndarray) -> tuple[float, float, float]:
    """Propeller: (X_P net surge force N, K_T, u_P inflow m/s) at surge u, drift angle beta, r' and n rev/s.

    Ahead (n > 0): X_P = (1-t_P) rho n^2 D^4 K_T(J), J = u_P/(n D), u_P = (1-w_P) u, with the wake fraction in
    manoeuvring after YY15 eq. 16, 1-w_P = (1-w_P0)[1 + (1-exp(-C1|beta_P|))(C2-1)], beta_P = beta - x'_P r'
    (or Hirano's w_P = w_P0 exp(-4 beta_P^2) when selected).  Astern rotation (n < 0), documented
    approximations without thrust deduction: ship going ahead (2nd quadrant) X_P = -astern_kt rho n^2 D^4;
    ship going astern (3rd quadrant) the ahead curve mirrored and scaled, X_P = -(astern_kt/k0) K_T(J_a) rho n^2 D^4
    with J_a = u_P/(n D) >= 0, so the astern speed stays bounded.  Going astern there is no wake (u_P = u).
    """
    if u >= 0.0:
        beta_p = beta - vp[VP_XP] * r_dash
        wp0 = vp[VP_WP0]
        if vp[VP_WAKE_MODEL] == 0.0:
            c2 = vp[VP_C2P] if beta_p > 0.0 else vp[VP_C2M]
            one_minus_w = (1.0 - wp0) * (1.0 + (1.0 - math.exp(-vp[VP_C1] * abs(beta_p))) * (c2 - 1.0))
        else:
            one_minus_w = 1.0 - wp0 * math.exp(-4.0 * beta_p * beta_p)
    else:
        one_minus_w = 1.0
    u_p = one_minus_w * u
    D = vp[VP_DP]
    D2 = D * D
    rho = vp[VP_RHO]
    if n > 0.0:
        J = u_p / (n * D)
        kt = vp[VP_K0] + vp[VP_K1] * J + vp[VP_K2] * J * J
        x_p = (1.0 - vp[VP_TP]) * rho * n * n * D2 * D2 * kt
    elif n < 0.0:
        kt = 0.0
        if u_p > 0.0:
            x_p = -vp[VP_KT_ASTERN] * rho * n * n * D2 * D2
        else:
            ja = u_p / (n * D)
            kt_a = max(vp[VP_K0] + vp[VP_K1] * ja + vp[VP_K2] * ja * ja, 0.0) * vp[VP_KT_ASTERN] / vp[VP_K0]
            x_p = -kt_a * rho * n * n * D2 * D2
    else:
        kt = 0.0
        x_p = 0.0
    return x_p, kt, u_p


@numba.njit(cache=True)
def mmg_forces(u: float, v_m: float, r: float, delta: float, n: float, vp: np.ndarray) -> tuple[float, float, float]:
    """Hull + propeller + rudder forces (X, Y N; N m about midship), model frame, relative velocities.

    ``u`` surge, ``v_m`` sway at midship (starboard), ``r`` yaw rate (clockwise), ``delta`` rudder (starboard
    turn positive), ``n`` propeller rev/s.
    """
    L = vp[VP_L]
    d = vp[VP_D]
    rho = vp[VP_RHO]
    U = math.sqrt(u * u + v_m * v_m)
    Us = max(U, U_MIN)
    vd = v_m / Us
    rd = r * L / Us
    q = 0.5 * rho * L * d * Us * Us
    vd2 = vd * vd
    rd2 = rd * rd
    # hull (YY15 eq. 10-12); going astern (u < 0) the resistance term changes sign so that it opposes the motion
    r0 = vp[VP_R0] if u >= 0.0 else -vp[VP_R0]
    x_h = q * (-r0 + vp[VP_XVV] * vd2 + vp[VP_XVR] * vd * rd + vp[VP_XRR] * rd2 + vp[VP_XVVVV] * vd2 * vd2)
    y_h = q * (vp[VP_YV] * vd + vp[VP_YR] * rd + vp[VP_YVVV] * vd2 * vd + vp[VP_YVVR] * vd2 * rd
               + vp[VP_YVRR] * vd * rd2 + vp[VP_YRRR] * rd2 * rd)
    n_h = q * L * (vp[VP_NV] * vd + vp[VP_NR] * rd + vp[VP_NVVV] * vd2 * vd + vp[VP_NVVR] * vd2 * rd
                   + vp[VP_NVRR] * vd * rd2 + vp[VP_NRRR] * rd2 * rd)
    if U < U_MIN:  # fade the hull terms out below the floor so that they vanish (not blow up) at rest
        f = U / U_MIN
        x_h *= f
        y_h *= f
        n_h *= f
    beta = math.atan2(-v_m, u) if U > 0.0 else 0.0  # drift angle at midship
    # propeller (YY15 eq. 13-16)
    x_p, kt, u_p = propeller_thrust(u, beta, rd, n, vp)
    # rudder (YY15 eq. 17-20); the slipstream term in a form without the J -> 0 singularity:
    # u_P sqrt(1 + 8 K_T / (pi J^2)) = sqrt(u_P^2 + 8 K_T n^2 D^2 / pi)
    D = vp[VP_DP]
    eta = vp[VP_ETA]
    if n > 0.0 and u_p >= 0.0:
        jet = math.sqrt(u_p * u_p + (8.0 / math.pi) * max(kt, 0.0) * n * n * D * D)
        us = u_p + vp[VP_KAPPA] * (jet - u_p)
        u_r = vp[VP_EPS] * math.sqrt(eta * us * us + (1.0 - eta) * u_p * u_p)
    else:
        u_r = vp[VP_EPS] * u_p
    if u >= 0.0:
        beta_r = beta - vp[VP_LR] * rd
        gamma_r = vp[VP_GRM] if beta_r < 0.0 else vp[VP_GRP]
        v_r = U * gamma_r * beta_r
    else:  # going astern: the kinematic cross-flow at the rudder, no flow straightening (outside YY15)
        v_r = -(v_m + vp[VP_XR] * r)
    # F_N = 0.5 rho A_R f_a U_R^2 sin(alpha_R), alpha_R = delta - atan2(v_R, u_R), written without atan2:
    # U_R^2 sin(alpha_R) = U_R (u_R sin(delta) - v_R cos(delta))
    sd, cd = sincos(delta)
    u_rr = math.sqrt(u_r * u_r + v_r * v_r)
    f_n = 0.5 * rho * vp[VP_AR] * vp[VP_FALPHA] * u_rr * (u_r * sd - v_r * cd)
    x_r = -(1.0 - vp[VP_TR]) * f_n * sd
    y_r = -(1.0 + vp[VP_AH]) * f_n * cd
    n_r = -(vp[VP_XR] + vp[VP_AH] * vp[VP_XH]) * f_n * cd
    return x_h + x_p + x_r, y_h + y_r, n_h + n_r


@numba.njit(cache=True)
def mmg_accelerations(
    u: float, v_m: float, r: float, X: float, Y: float, N: float, vp: np.ndarray
) -> tuple[float, float, float]:
    """Solve the MMG equations of motion (midship form, YY15 eq. 4) for (du, dv_m, dr), model frame."""
    m = vp[VP_M]
    xg = vp[VP_XG]
    mx = vp[VP_MX]
    my = vp[VP_MY]
    izz = vp[VP_IZG] + xg * xg * m + vp[VP_JZ]
    du = (X + (m + my) * v_m * r + xg * m * r * r) / (m + mx)
    b1 = Y - (m + mx) * u * r
    b2 = N - xg * m * u * r
    a11 = m + my
    a12 = xg * m
    det = a11 * izz - a12 * a12
    dv = (izz * b1 - a12 * b2) / det
    dr = (a11 * b2 - a12 * b1) / det
    return du, dv, dr
