"""The vessel as the compiled kernels take it: named records of floats, built once from the validated :class:`Vessel`.

Each record is a ``typing.NamedTuple`` (numba compiles attribute access to a fixed offset, and ``cache=True``
keeps working); the kernels read ``vp.hull.Y_v``, never a numbered slot.  Values are SI and, unlike the file,
dimensional where the kernel needs it (added masses in kg and kg m^2, rudder positions in m, limits in rad and
rad/s); the non-dimensional MMG coefficients stay non-dimensional (Yasukawa & Yoshimura 2015).  The frames are
those of :mod:`shipsim.vessel.mmg` (model frame) except :class:`WindageParams` (interface frame, see
:mod:`shipsim.vessel.windage`).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from shipsim.vessel.banks import NO_BANKS, BankParams
from shipsim.vessel.config import Vessel
from shipsim.vessel.shallow import NO_SQUAT, SquatParams


class HullParams(NamedTuple):
    """Rigid body, added masses (dimensional) and the non-dimensional hull derivatives (YY15 eq. 10-12)."""

    L: float
    """L_pp, m."""
    B: float
    """Beam, m."""
    d: float
    """Draught, m."""
    rho: float
    """Water density, kg/m^3."""
    m: float
    """Mass, kg."""
    x_G: float
    """Centre of gravity forward of midship, m."""
    I_zG: float
    """Yaw inertia about the CG, kg m^2."""
    m_x: float
    """Surge added mass, kg."""
    m_y: float
    """Sway added mass, kg."""
    J_z: float
    """Added yaw inertia, kg m^2."""
    R_0: float
    X_vv: float
    X_vr: float
    X_rr: float
    X_vvvv: float
    Y_v: float
    Y_r: float
    Y_vvv: float
    Y_vvr: float
    Y_vrr: float
    Y_rrr: float
    N_v: float
    N_r: float
    N_vvv: float
    N_vvr: float
    N_vrr: float
    N_rrr: float


class PropellerParams(NamedTuple):
    """Open-water K_T(J) = k0 + k1 J + k2 J^2, wake and thrust deduction (YY15 eq. 13-16), astern model."""

    D: float
    """Diameter D_P, m."""
    k0: float
    k1: float
    k2: float
    t_P: float
    w_P0: float
    x_P: float
    """x'_P of beta_P = beta - x'_P r' (non-dimensional)."""
    hirano_wake: bool
    """True: w_P = w_P0 exp(-4 beta_P^2) (Hirano); False: Yasukawa 2015's C1/C2 form."""
    C1: float
    C2_plus: float
    C2_minus: float
    astern_kt: float
    """|K_T| turning astern."""


class RudderParams(NamedTuple):
    """Rudder and hull-rudder interaction (YY15 eq. 17-20)."""

    A_R: float
    """Movable rudder area, m^2."""
    eta: float
    """D_P / H_R."""
    f_alpha: float
    epsilon: float
    kappa: float
    t_R: float
    a_H: float
    x_H: float
    """Acting point of the steering-induced hull force, m (x'_H L)."""
    x_R: float
    """Longitudinal rudder position, m (x'_R L)."""
    l_R: float
    """Effective rudder position l'_R in beta_R (non-dimensional)."""
    gamma_plus: float
    """Flow straightening for beta_R > 0."""
    gamma_minus: float
    """Flow straightening for beta_R < 0."""


class ActuatorParams(NamedTuple):
    """Saturation and rate limits of the rudder and the propeller."""

    delta_max: float
    """Rudder angle limit, rad."""
    delta_rate: float
    """Rudder rate limit, rad/s."""
    n_max: float
    """Maximum ahead rotation, rev/s."""
    n_min: float
    """Maximum astern rotation (<= 0), rev/s."""
    n_rate: float
    """Rotation rate limit, rev/s^2."""


class WindageParams(NamedTuple):
    """Above-water areas and Blendermann (1994) coefficients (see :mod:`shipsim.vessel.windage`)."""

    A_F: float
    """Transverse projected area, m^2."""
    A_L: float
    """Lateral projected area, m^2."""
    s_L: float
    """Centroid of A_L forward of midship, m."""
    CDt: float
    CDl_bow: float
    CDl_stern: float
    delta: float
    """Cross-force parameter."""
    L: float
    """L_pp, m (the moment arm's correction term)."""


NO_TABLE = np.zeros((0, 32))
"""No depth table (a run in one depth; :mod:`shipsim.vessel.depth_table` has the columns)."""


class VesselParams(NamedTuple):
    """Everything the simulator's kernels know of a vessel."""

    hull: HullParams
    propeller: PropellerParams
    rudder: RudderParams
    actuators: ActuatorParams
    windage: WindageParams
    u_limit: float
    """Runaway bound on |u| and |v|, m/s."""
    r_limit: float
    """Runaway bound on |r|, rad/s."""
    squat: SquatParams = NO_SQUAT
    """Squat at the run's water depth and channel (``squat.active`` False in deep water)."""
    banks: BankParams = NO_BANKS
    """Bank effects at the run's depth (:mod:`shipsim.vessel.banks`; ``banks.active`` False without banks)."""
    depth_table: np.ndarray = NO_TABLE
    """The depth-dependent coefficients over T/h for a run over a bathymetry (:mod:`shipsim.vessel.depth_table`;
    no rows: one depth)."""


def vessel_params(vessel: Vessel, squat: SquatParams = NO_SQUAT, banks: BankParams = NO_BANKS) -> VesselParams:
    """The kernels' record of ``vessel`` (SI, dimensional added masses and rudder positions); ``squat`` and
    ``banks`` are the squat and bank records of the water it sails (deep water without banks by default).  For
    shallow water pass the depth-corrected vessel (:func:`shipsim.vessel.shallow.shallow_water_vessel`)."""
    v = vessel
    q2 = 0.5 * v.rho * v.L_pp**2 * v.draft
    h, p, rud, w = v.hull, v.propeller, v.rudder, v.windage
    hull = HullParams(
        L=v.L_pp, B=v.beam, d=v.draft, rho=v.rho, m=v.mass, x_G=v.x_G, I_zG=v.I_zG,
        m_x=v.added_mass.m_x_dash * q2, m_y=v.added_mass.m_y_dash * q2, J_z=v.added_mass.J_z_dash * q2 * v.L_pp**2,
        R_0=h.R_0_dash, X_vv=h.X_vv, X_vr=h.X_vr, X_rr=h.X_rr, X_vvvv=h.X_vvvv,
        Y_v=h.Y_v, Y_r=h.Y_r, Y_vvv=h.Y_vvv, Y_vvr=h.Y_vvr, Y_vrr=h.Y_vrr, Y_rrr=h.Y_rrr,
        N_v=h.N_v, N_r=h.N_r, N_vvv=h.N_vvv, N_vvr=h.N_vvr, N_vrr=h.N_vrr, N_rrr=h.N_rrr,
    )
    propeller = PropellerParams(
        D=p.diameter, k0=p.k0, k1=p.k1, k2=p.k2, t_P=p.t_P, w_P0=p.w_P0, x_P=p.x_P_dash,
        hirano_wake=p.wake_model == "hirano", C1=p.C1, C2_plus=p.C2_plus, C2_minus=p.C2_minus,
        astern_kt=p.astern_kt,
    )
    rudder = RudderParams(
        A_R=rud.area, eta=v.eta, f_alpha=rud.f_alpha, epsilon=rud.epsilon, kappa=rud.kappa, t_R=rud.t_R,
        a_H=rud.a_H, x_H=rud.x_H_dash * v.L_pp, x_R=rud.x_R_dash * v.L_pp, l_R=rud.l_R_dash,
        gamma_plus=rud.gamma_R_plus, gamma_minus=rud.gamma_R_minus,
    )
    actuators = ActuatorParams(delta_max=rud.max_angle, delta_rate=rud.max_rate, n_max=p.max_rev_s,
                               n_min=p.min_rev_s, n_rate=p.max_rate)
    windage = WindageParams(A_F=w.frontal_area, A_L=w.lateral_area, s_L=w.centroid_x, CDt=w.CDt,
                            CDl_bow=w.CDl_AF_bow, CDl_stern=w.CDl_AF_stern, delta=w.delta, L=v.L_pp)
    # runaway bounds: far beyond anything a displacement ship can do (5x its hull speed sqrt(g L) / 2)
    return VesselParams(hull=hull, propeller=propeller, rudder=rudder, actuators=actuators, windage=windage,
                        u_limit=2.5 * math.sqrt(RUNAWAY_G * v.L_pp) + 10.0, r_limit=1.0, squat=squat,
                        banks=banks)


RUNAWAY_G = 9.81
"""g (m/s^2) of the runaway speed bound (a bound, not physics: kept at the value the bound was set with)."""

__all__ = ["ActuatorParams", "BankParams", "HullParams", "PropellerParams", "RudderParams", "SquatParams",
           "VesselParams", "WindageParams", "vessel_params"]
