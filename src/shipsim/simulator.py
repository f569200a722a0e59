"""The simulator: the compiled RK4 kernels and the public :class:`Simulator` (the open pydyna).

Kernels (``numba.njit(cache=True)``, no allocation), shared by every caller:

* :func:`advance` — one RK4 step of the low-frequency (LF) state record in place, actuators included;
* :func:`observe` — the REPORTED pose and velocities: LF state plus first-order wave-frequency motion;
* :func:`simulate` — an open-loop run over command arrays (manoeuvres, benchmark).

:func:`advance` and :func:`simulate` are compiled without numba's reference counting (``_nrt=False``): they
allocate nothing, and the atomic counts of the parameter records' arrays (the wave components, the bank
segments), taken each time a record was bound in an inlined right-hand side, were a third of a step
(``benchmarks/bare_mmg.py`` measures the loop against the same physics written bare).  :func:`advance` is inlined
into its callers by LLVM (``forceinline=True``): called, it took its two parameter records flattened into 230
arguments at every step, a fifth of a step (``Simulator.run`` over the bare loop 0.79, inlined 0.94), and LLVM's
inlining costs no compile time to speak of (numba's own, ``inline="always"``, made :func:`simulate` take 95 s to
compile instead of 2 s); the results are the same bit for bit.

The state is a :data:`shipsim.state.STATE_DTYPE` record (interface frame).  The parameters are two named
records: ``vp`` (:class:`~shipsim.vessel.params.VesselParams`) and ``ep``
(:class:`~shipsim.environment.params.EnvironmentParams`, which holds the wave components), bundled as
:class:`PlantParams`.

Physics of the right-hand side (docs/vessel-model.md): the MMG model acts on the velocity relative to the water
(u - u_c, v - v_c, r) for a uniform steady current; the rigid-body and added-mass equations hold in the relative
velocity for such a current (Fossen 2011, property 8.1), and the ground-frame velocity derivative adds the rotation
of the current vector in the body frame, d(u_c, v_c)/dt = (r v_c, -r u_c).  Wind (Blendermann 1994) acts on the
velocity relative to the air, as the change from still air (the resistance R'_0 / X_|u|u is that in still air),
wave drift on the wave direction relative to the bow.
"""

from __future__ import annotations

import functools
import math
import warnings
from collections.abc import Sequence
from typing import NamedTuple

import numba
import numpy as np

from shipsim.conventions import (
    interface_body_to_model,
    interface_rudder_to_model,
    model_body_to_interface,
    wrap_2pi,
)
from shipsim.environment.bathymetry import depth_at, grid_at
from shipsim.environment.config import Environment
from shipsim.environment.current_field import sample
from shipsim.environment.params import EnvironmentParams, environment_params
from shipsim.environment.waves import drift_loads, wf_motion
from shipsim.errors import InputError, SimulationDivergedError
from shipsim.numerics import FastCall, clip, rotate, sincos
from shipsim.state import MOTION, MOTION_DTYPE, NMOTION, STATE_DTYPE, STATE_FIELDS, Record, ShipState
from shipsim.status import CODES, RunStatus
from shipsim.vessel.banks import NO_BANKS, bank_distance_parameter, bank_loads, bank_params, range_warnings
from shipsim.vessel.config import Vessel
from shipsim.vessel.depth_table import depth_table, local_vessel
from shipsim.vessel.mmg import mmg_accelerations, mmg_forces
from shipsim.vessel.params import VesselParams, vessel_params
from shipsim.vessel.shallow import (
    ConfinedWaterWarning,
    check_depth,
    shallow_water_vessel,
    squat_params,
    validity_warnings,
)
from shipsim.vessel.windage import wind_loads


class PlantParams(NamedTuple):
    """What the simulator's kernels know of one run: the vessel and the environment for it."""

    vessel: VesselParams
    environment: EnvironmentParams


# the single definitions of the frame conversions (shipsim.conventions), compiled for the kernels
_rudder_to_model = numba.njit(cache=True)(interface_rudder_to_model)
_body_to_model = numba.njit(cache=True)(interface_body_to_model)
_body_to_interface = numba.njit(cache=True)(model_body_to_interface)


@numba.njit(cache=True, inline="always")
def rhs(
    x: float, y: float, t: float, c_th: float, s_th: float, u: float, v: float, r: float, delta: float, n: float,
    vp: VesselParams, ep: EnvironmentParams,
) -> tuple[float, float, float, float, float, float]:
    """Time derivatives (dx, dy, dtheta, du, dv, dr) of the LF state, interface frame.

    ``x``, ``y``: position, m (the banks' distances, the current field, the bathymetry); ``t``: run time, s (the
    current field); ``c_th``, ``s_th``: cos and sin of the yaw theta; ``delta``: achieved rudder angle (rad,
    positive turns to port); ``n``: achieved propeller rev/s.  Over a bathymetry the vessel's coefficients are
    those at the local depth at (x, y) (:func:`at_depth`).
    """
    return rhs_local(x, y, t, c_th, s_th, u, v, r, delta, n, at_depth(vp, ep, x, y), ep)


@numba.njit(cache=True, inline="always")
def at_depth(vp: VesselParams, ep: EnvironmentParams, x: float, y: float) -> VesselParams:
    """``vp`` at the local depth at (x, y) m over a bathymetry (:mod:`shipsim.vessel.depth_table`), else ``vp``."""
    if ep.bathymetry.depth.shape[0] > 0:
        return local_vessel(vp, vp.depth_table, depth_at(ep.bathymetry, x, y))
    return vp


@numba.njit(cache=True, inline="always")
def rhs_local(
    x: float, y: float, t: float, c_th: float, s_th: float, u: float, v: float, r: float, delta: float, n: float,
    vp: VesselParams, ep: EnvironmentParams,
) -> tuple[float, float, float, float, float, float]:
    """:func:`rhs` with ``vp`` already at the local depth (what :func:`advance` calls: over a bathymetry it takes
    the coefficients at the step's start position for the four stages, 0.1 s in which the ship moves well under
    a survey cell)."""
    dx = u * c_th - v * s_th
    dy = u * s_th + v * c_th
    f = ep.field
    r_w = r  # the yaw rate relative to the water (the water's own rotation r_c is 0 in a uniform current)
    if f.u.shape[0] > 0:  # a current field: the current at midship, its gradient along the hull and its rate
        ce, cn, cex, cey, cnx, cny, cet, cnt = sample(f, x, y, t)
        # r_c = d v_c / d xi along the hull (xi forward): v_c = -c_e sin + c_n cos
        r_w = r - (-s_th * (c_th * cex + s_th * cey) + c_th * (c_th * cnx + s_th * cny))
        ae = cet + cex * dx + cey * dy  # the current's material derivative along the track, earth frame
        an = cnt + cnx * dx + cny * dy
    else:
        ce = ep.current_east
        cn = ep.current_north
        ae = 0.0
        an = 0.0
    # current in the body frame (interface: forward, port)
    u_c = ce * c_th + cn * s_th
    v_c = -ce * s_th + cn * c_th
    ur = u - u_c
    vr = v - v_c
    # to the model frame (starboard, clockwise), sway at midship
    xg = vp.hull.x_G
    ur_s, vr_s, r_s = _body_to_model(ur, vr, r_w)
    v_m = vr_s - xg * r_s
    delta_s = _rudder_to_model(delta)
    X, Y, N, kt = mmg_forces(ur_s, v_m, r_s, delta_s, n, vp)
    # environment loads, computed in the interface frame, moments about midship
    wx = ep.wind_east
    wy = ep.wind_north
    if wx != 0.0 or wy != 0.0:
        # the change from still air: X_|u|u (R'_0) is the resistance in still air, which already holds the
        # air drag of the ship's own motion, so F(apparent) - F(-u, -v); continuous as the wind -> 0
        ua = wx * c_th + wy * s_th - u
        va = -wx * s_th + wy * c_th - v
        xw, yw, nw = wind_loads(ua, va, ep.air_density, vp.windage)
        x0, y0, n0 = wind_loads(-u, -v, ep.air_density, vp.windage)
        xw_s, yw_s, nw_s = _body_to_model(xw - x0, yw - y0, nw - n0)
        X += xw_s
        Y += yw_s
        N += nw_s
    if ep.drift_weight > 0.0:
        # wave direction relative to the bow, chi = mu - theta, from cos/sin of both
        cchi = ep.wave_cos * c_th + ep.wave_sin * s_th
        schi = ep.wave_sin * c_th - ep.wave_cos * s_th
        h = vp.hull
        xd, yd = drift_loads(cchi, schi, ep.drift_weight, h.rho, h.L, h.B)
        xd_s, yd_s, _ = _body_to_model(xd, yd, 0.0)
        X += xd_s
        Y += yd_s
    bp = vp.banks
    if bp.active:  # never in deep water nor in open shallow water
        y_b = bank_distance_parameter(x, y, c_th, s_th, ep.bank_segments, ep.bank_half_width, bp.half_beam)
        if y_b != 0.0:
            d2 = vp.propeller.D * vp.propeller.D
            thrust = vp.hull.rho * n * n * d2 * d2 * kt if n > 0.0 else 0.0  # T_P ahead, N
            yb_s, nb_s = bank_loads(y_b, ur_s, thrust, bp)
            Y += yb_s
            N += nb_s
    du_s, dvm_s, dr_s = mmg_accelerations(ur_s, v_m, r_s, X, Y, N, vp.hull)
    dvg_s = dvm_s + xg * dr_s
    dur, dvr, dr = _body_to_interface(du_s, dvg_s, dr_s)
    du = dur + r * v_c
    dv = dvr - r * u_c
    if f.u.shape[0] > 0:
        du += ae * c_th + an * s_th
        dv += -ae * s_th + an * c_th
    return dx, dy, r, du, dv, dr


@numba.njit(cache=True, inline="always")
def squat_state(x: float, y: float, t: float, c_th: float, s_th: float, u: float, v: float, vp: VesselParams,
                ep: EnvironmentParams) -> tuple[float, float, float]:
    """(sinkage at the bow m, sinkage at the stern m, under-keel clearance m) at position (x, y) m, run time t s,
    yaw (cos, sin) and velocity (u, v) over ground: Romisch's squat (:mod:`shipsim.vessel.shallow`) at the speed
    through the water, UKC = h - T - max(bow, stern).  NaN, NaN, NaN in deep water (no bottom: no squat is
    modelled)."""
    if ep.bathymetry.depth.shape[0] > 0:  # the squat and clearance at the local depth at midship
        vp = local_vessel(vp, vp.depth_table, depth_at(ep.bathymetry, x, y))
    sq = vp.squat  # deep water: NaN bow, stern and clearance, so NaN out
    if ep.field.u.shape[0] > 0:
        ce, cn = sample(ep.field, x, y, t)[:2]
    else:
        ce = ep.current_east
        cn = ep.current_north
    ur = u - (ce * c_th + cn * s_th)
    vr = v - (-ce * s_th + cn * c_th)
    ratio = math.sqrt(ur * ur + vr * vr) * sq.inv_v_crit
    d = ratio - 0.5
    cv = 8.0 * ratio * ratio * (d * d * d * d + 0.0625)
    bow = cv * sq.bow
    stern = cv * sq.stern
    return bow, stern, sq.clearance - max(bow, stern)


@numba.njit(cache=True)
def grounded(x: float, y: float, t: float, theta: float, u: float, v: float, vp: VesselParams,
             ep: EnvironmentParams) -> bool:
    """True when the under-keel clearance of the state (position x, y at run time t, yaw theta, velocity u, v over
    ground) is <= 0 (not inlined: :func:`advance` calls it only above the screening speed of ``vp.squat``)."""
    s_th, c_th = sincos(theta)
    b = ep.bathymetry
    if b.depth.shape[0] == 0:
        return squat_state(x, y, t, c_th, s_th, u, v, vp, ep)[2] <= 0.0
    # over a bathymetry: the clearance at every check point of the hull's outline, with the sinkage there
    # interpolated between the stern's and the bow's (the squat from the depth at midship)
    bow, stern, _ = squat_state(x, y, t, c_th, s_th, u, v, vp, ep)
    draft = vp.hull.d
    if grid_at(b, b.shallowest, x, y) - draft - max(bow, stern) > 0.0:  # no outline point can touch
        return False
    length = vp.hull.L
    for k in range(b.outline.shape[0]):
        fw = b.outline[k, 0]
        pt = b.outline[k, 1]
        h = depth_at(b, x + fw * c_th - pt * s_th, y + fw * s_th + pt * c_th)
        if h - draft - (stern + (bow - stern) * (fw / length + 0.5)) <= 0.0:
            return True
    return False


@numba.njit(cache=True, _nrt=False, forceinline=True)  # type: ignore[call-overload]  # numba's options
def advance(state: Record, t: float, dt: float, rudder_cmd: float, propeller_cmd: float, vp: VesselParams,
            ep: EnvironmentParams) -> int:
    """Advance the LF ``state`` record (:data:`~shipsim.state.STATE_DTYPE`) at run time ``t`` s in place by one
    RK4 step of ``dt`` s.

    The commands (rad, positive to port; rev/s) are saturated and rate-limited per ``vp.actuators``; within the
    step the achieved rudder and propeller move linearly to their end-of-step values.  Returns
    ``CODES.running``, ``CODES.diverged`` (NaN or infinity, or a speed or the yaw rate beyond the runaway
    bounds) or ``CODES.grounded`` (in shallow water, the under-keel clearance of the new state is <= 0), in the
    last two cases with ``state`` left as it was before the step.
    """
    x0 = state.x
    y0 = state.y
    th0 = state.theta
    u0 = state.u
    v0 = state.v
    r0 = state.r
    d0 = state.rudder
    n0 = state.propeller
    if not math.isfinite(rudder_cmd * 0.0 + propeller_cmd * 0.0):  # 0 for finite commands, NaN otherwise
        return CODES.diverged
    act = vp.actuators
    dmax = act.delta_max
    dstep = act.delta_rate * dt
    d1 = d0 + clip(clip(rudder_cmd, -dmax, dmax) - d0, -dstep, dstep)
    nstep = act.n_rate * dt
    n1 = n0 + clip(clip(propeller_cmd, act.n_min, act.n_max) - n0, -nstep, nstep)
    dm = 0.5 * (d0 + d1)
    nm = 0.5 * (n0 + n1)
    h = 0.5 * dt
    s0, c0 = sincos(th0)
    vl = at_depth(vp, ep, x0, y0)  # over a bathymetry: the coefficients at the step's start
    k1x, k1y, k1t, k1u, k1v, k1r = rhs_local(x0, y0, t, c0, s0, u0, v0, r0, d0, n0, vl, ep)
    c2, s2 = rotate(c0, s0, h * k1t)
    k2x, k2y, k2t, k2u, k2v, k2r = rhs_local(x0 + h * k1x, y0 + h * k1y, t + h, c2, s2, u0 + h * k1u,
                                             v0 + h * k1v, r0 + h * k1r, dm, nm, vl, ep)
    c3, s3 = rotate(c0, s0, h * k2t)
    k3x, k3y, k3t, k3u, k3v, k3r = rhs_local(x0 + h * k2x, y0 + h * k2y, t + h, c3, s3, u0 + h * k2u,
                                             v0 + h * k2v, r0 + h * k2r, dm, nm, vl, ep)
    c4, s4 = rotate(c0, s0, dt * k3t)
    k4x, k4y, k4t, k4u, k4v, k4r = rhs_local(x0 + dt * k3x, y0 + dt * k3y, t + dt, c4, s4, u0 + dt * k3u,
                                             v0 + dt * k3v, r0 + dt * k3r, d1, n1, vl, ep)
    s = dt / 6.0
    x1 = x0 + s * (k1x + 2.0 * k2x + 2.0 * k3x + k4x)
    y1 = y0 + s * (k1y + 2.0 * k2y + 2.0 * k3y + k4y)
    th1 = th0 + s * (k1t + 2.0 * k2t + 2.0 * k3t + k4t)
    u1 = u0 + s * (k1u + 2.0 * k2u + 2.0 * k3u + k4u)
    v1 = v0 + s * (k1v + 2.0 * k2v + 2.0 * k3v + k4v)
    r1 = r0 + s * (k1r + 2.0 * k2r + 2.0 * k3r + k4r)
    # NaN or infinity anywhere, or a runaway speed or yaw rate (a NaN fails every comparison; the position and
    # heading, sums of finite velocities from a finite state, are finite unless those are not)
    ulim = vp.u_limit
    if not (abs(u1) <= ulim and abs(v1) <= ulim and abs(r1) <= vp.r_limit and math.isfinite(x1 + y1 + th1)):
        return CODES.diverged
    if u1 * u1 + v1 * v1 >= vp.squat.screen_sq and grounded(x1, y1, t + dt, th1, u1, v1, vp, ep):  # never in deep water
        return CODES.grounded
    state.x = x1
    state.y = y1
    state.theta = wrap_2pi(th1)
    state.u = u1
    state.v = v1
    state.r = r1
    state.rudder = d1
    state.propeller = n1
    return CODES.running


@numba.njit(cache=True, inline="always")
def observe(state: Record, t: float, vp: VesselParams, ep: EnvironmentParams, out: np.ndarray) -> None:
    """Write the reported motion vector (x, y, theta, u, v, r; :data:`~shipsim.state.MOTION` order) into
    ``out``: the LF state plus the first-order wave motion at time ``t`` (s).

    theta is wrapped to [0, 2 pi).  With no wave components the LF values are copied.
    """
    x = state.x
    y = state.y
    th = state.theta
    u = state.u
    v = state.v
    r = state.r
    if ep.waves.omega.shape[0] == 0:
        out[MOTION.x] = x
        out[MOTION.y] = y
        out[MOTION.theta] = wrap_2pi(th)
        out[MOTION.u] = u
        out[MOTION.v] = v
        out[MOTION.r] = r
        return
    s_th, c_th = sincos(th)
    xdot = u * c_th - v * s_th
    ydot = u * s_th + v * c_th
    sx, sy, s_yaw, vx, vy, v_yaw = wf_motion(x, y, th, xdot, ydot, t, ep.wave_direction, vp.hull.L, ep.waves)
    out[MOTION.x] = x + sx * c_th - sy * s_th
    out[MOTION.y] = y + sx * s_th + sy * c_th
    out[MOTION.theta] = wrap_2pi(th + s_yaw)
    out[MOTION.u] = u + vx
    out[MOTION.v] = v + vy
    out[MOTION.r] = r + v_yaw


@numba.njit(cache=True, inline="always")
def copy_state(src: Record, dst: Record) -> None:
    """Copy every field of one :data:`~shipsim.state.STATE_DTYPE` record into another."""
    dst.x = src.x
    dst.y = src.y
    dst.theta = src.theta
    dst.u = src.u
    dst.v = src.v
    dst.r = src.r
    dst.rudder = src.rudder
    dst.propeller = src.propeller


@numba.njit(cache=True, _nrt=False)  # type: ignore[call-overload]  # numba's option, not in its stubs
def simulate(
    state: Record, t0: float, dt: float, rudder_cmds: np.ndarray, propeller_cmds: np.ndarray,
    vp: VesselParams, ep: EnvironmentParams, lf_out: np.ndarray, obs_out: np.ndarray,
) -> tuple[int, int]:
    """Open-loop run: step i uses ``rudder_cmds[i]``, ``propeller_cmds[i]``; ``state`` is advanced in place.

    ``lf_out`` (n+1 records of STATE_DTYPE) receives the LF states and ``obs_out`` float64[n+1, 6] the reported
    motion vectors, row 0 the initial state.  Returns (number of steps done, status code); on divergence the
    rows after the last good step are left untouched.
    """
    n = rudder_cmds.shape[0]
    copy_state(state, lf_out[0])
    observe(state, t0, vp, ep, obs_out[0])
    t = t0
    for i in range(n):
        code = advance(state, t, dt, rudder_cmds[i], propeller_cmds[i], vp, ep)
        if code != CODES.running:
            return i, code
        t = t0 + (i + 1) * dt
        copy_state(state, lf_out[i + 1])
        observe(state, t, vp, ep, obs_out[i + 1])
    return n, CODES.running


@numba.njit(cache=True)
def squat_series(lf: np.ndarray, t0: float, dt: float, vp: VesselParams, ep: EnvironmentParams, bow: np.ndarray,
                 stern: np.ndarray, ukc: np.ndarray) -> None:
    """:func:`squat_state` of every LF record of ``lf`` (STATE_DTYPE; record i at run time t0 + i dt s) into
    ``bow``, ``stern``, ``ukc`` (m)."""
    for i in range(lf.shape[0]):
        s_th, c_th = sincos(lf[i].theta)
        b, st, k = squat_state(lf[i].x, lf[i].y, t0 + i * dt, c_th, s_th, lf[i].u, lf[i].v, vp, ep)
        bow[i] = b
        stern[i] = st
        ukc[i] = k


@numba.njit(cache=True)
def report(state: np.ndarray, t: float, vp: VesselParams, ep: EnvironmentParams, reported: np.ndarray) -> None:
    """Write the REPORTED state of the one record of ``state`` (a one-element STATE_DTYPE array) at ``t`` into the
    one record of ``reported``: :func:`observe`'s pose and velocities with the achieved rudder and propeller."""
    m = MOTION
    s = state[0]
    out = reported[0]
    obs = np.empty(NMOTION)
    observe(s, t, vp, ep, obs)
    out.x = obs[m.x]
    out.y = obs[m.y]
    out.theta = obs[m.theta]
    out.u = obs[m.u]
    out.v = obs[m.v]
    out.r = obs[m.r]
    out.rudder = s.rudder
    out.propeller = s.propeller


@numba.njit(cache=True)
def step_and_report(state: np.ndarray, reported: np.ndarray, t_next: float, dt: float, rudder_cmd: float,
                    propeller_cmd: float, vp: VesselParams, ep: EnvironmentParams) -> int:
    """:func:`advance` the one record of ``state`` (a one-element STATE_DTYPE array), then, unless it diverged,
    :func:`report` it at ``t_next``: one call for :meth:`Simulator.step` (the parameters are unboxed once).
    Returns :func:`advance`'s code."""
    code = advance(state[0], t_next - dt, dt, rudder_cmd, propeller_cmd, vp, ep)
    if code == CODES.running:
        report(state, t_next, vp, ep, reported)
    return code


def plant_params(vessel: Vessel, environment: Environment, seed: int) -> PlantParams:
    """The kernels' records of ``vessel`` and of ``environment`` for it (waves from ``seed``).

    In shallow water (a finite ``environment.water_depth``) the vessel's record holds its depth-corrected
    coefficients and its squat for that depth and channel (:mod:`shipsim.vessel.shallow`) and, with banks, the bank
    effects' record (:mod:`shipsim.vessel.banks`), computed here once; deep water takes the vessel's record as it
    is.  Raises :class:`InputError` for a depth not above the draught or a channel narrower than the beam; warns
    (:class:`~shipsim.vessel.shallow.ConfinedWaterWarning`) where the ship or the depth leave a method's range.
    """
    if environment.bathymetry is not None and not environment.is_shallow:
        raise InputError("environment.bathymetry needs a finite water_depth (the nominal depth; "
                         "environment_from_dict sets the raster's median)")
    ep = environment_params(environment, draft=vessel.draft, length=vessel.L_pp, seed=seed, beam=vessel.beam)
    if not environment.is_shallow:
        return PlantParams(vessel=vessel_params(vessel), environment=ep)
    depth = environment.water_depth
    try:
        check_depth(vessel, depth)
    except ValueError as exc:
        raise InputError(str(exc)) from None
    banks = environment.banks
    if banks is not None and banks.width <= vessel.beam:
        raise InputError(f"banks.width = {banks.width:g} m must be above the vessel's beam {vessel.beam:g} m")
    for message in confined_water_warnings(vessel, environment):
        warnings.warn(message, ConfinedWaterWarning, stacklevel=3)
    squat = squat_params(vessel, depth, environment.channel_area, environment.channel_surface_width,
                         environment.current.speed)
    bank_record = NO_BANKS if banks is None else bank_params(vessel, depth)
    if environment.current_field is not None:  # the current varies: no speed bound screens the clearance check
        squat = squat._replace(screen_sq=0.0)
    vp = vessel_params(shallow_water_vessel(vessel, depth), squat, bank_record)
    if environment.bathymetry is not None:  # the local depth at every step: the coefficients tabled over T/h
        vp = vp._replace(squat=squat._replace(screen_sq=0.0), depth_table=_depth_table(vessel.model_dump_json()))
    return PlantParams(vessel=vp, environment=ep)


@functools.lru_cache(maxsize=8)
def _depth_table(vessel_json: str) -> np.ndarray:
    """:func:`~shipsim.vessel.depth_table.depth_table` of a vessel (by its JSON), once per process."""
    return depth_table(Vessel.model_validate_json(vessel_json))


def confined_water_warnings(vessel: Vessel, environment: Environment) -> list[str]:
    """The warnings of a run of ``vessel`` in ``environment`` where the ship or the depth leave a shallow-water,
    squat or bank method's range (:func:`~shipsim.vessel.shallow.validity_warnings`,
    :func:`~shipsim.vessel.banks.range_warnings`), one string each; none in deep water."""
    if not environment.is_shallow:
        return []
    out = validity_warnings(vessel, environment.water_depth, None, environment.channel_area,
                            environment.channel_surface_width)
    if environment.banks is not None:
        out += range_warnings(vessel, environment.water_depth, environment.banks.bank)
    return out


def _check_finite(name: str, value: float) -> float:
    try:
        f = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a finite number, got {value!r}") from None
    if not math.isfinite(f):
        raise InputError(f"{name} must be finite, got {value!r}")
    return f


class Simulator:
    """A ship in an environment, stepped with fixed-step RK4 (the open pydyna).

    ``step(rudder_cmd, propeller_cmd)`` takes the commanded rudder angle (rad, positive turns the ship to PORT,
    counterclockwise) and propeller rotation (rev/s) and returns the REPORTED state (low-frequency manoeuvring
    state plus first-order wave motion); :attr:`lf_state` is the manoeuvring state alone.  Commands outside the
    actuator limits are saturated, and rate-limited; non-finite commands raise :class:`InputError`.
    A step that diverges (NaN, speeds beyond physical bounds) sets :attr:`status` to ``diverged``, keeps the
    state and history computed so far and raises :class:`SimulationDivergedError`.
    """

    def __init__(
        self, vessel: Vessel, environment: Environment, dt: float = 0.1, seed: int = 0, *, record: bool = True
    ) -> None:
        dt_f = _check_finite("dt", dt)
        if not 0.0 < dt_f <= 10.0:
            raise InputError(f"dt must be in (0, 10] s, got {dt!r}")
        if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
            raise InputError(f"seed must be a non-negative integer, got {seed!r}")
        self.vessel = vessel
        self.environment = environment
        self.dt = dt_f
        self.seed = int(seed)
        self.record = record
        self.params = plant_params(vessel, environment, self.seed)
        """The kernels' records of the vessel and the environment (:class:`PlantParams`)."""
        self.warnings: list[str] = confined_water_warnings(vessel, environment)
        """Where the ship or the depth leave a shallow-water, squat or bank method's range (also raised as
        :class:`~shipsim.vessel.shallow.ConfinedWaterWarning` when the simulator is made), one string each."""
        self._state = np.zeros(1, STATE_DTYPE)
        self._reported = np.zeros(1, STATE_DTYPE)  # the reported state (LF + wave motion, achieved actuators)
        self._step_fn = FastCall(step_and_report)  # bound on the first step (a run of the compiled loop has none)
        self._time = 0.0
        self._steps = 0
        self._status = RunStatus.RUNNING
        self.history: list[ShipState] = []
        """Reported states, one per step, starting with the initial state (when ``record``)."""
        self.lf_history: list[ShipState] = []
        """Low-frequency states, aligned with :attr:`history` (when ``record``)."""
        self.reset()

    def _observe(self) -> None:
        report(self._state, self._time, self.params.vessel, self.params.environment, self._reported)

    # ---- state ----
    def reset(self, initial_state: ShipState | None = None) -> ShipState:
        """Start again from ``initial_state`` (interface frame; default: at rest at the origin heading east).

        The achieved rudder and propeller start at the state's values (clipped to their limits).
        Returns the reported initial state.
        """
        s = initial_state if initial_state is not None else ShipState()
        for name in ("x", "y", "theta", "u", "v", "r", "time", "rudder", "propeller"):
            _check_finite(f"initial_state.{name}", getattr(s, name))
        act = self.params.vessel.actuators
        self._state[:] = s.to_record()
        rec = self._state[0]
        rec["theta"] = wrap_2pi(rec["theta"])
        rec["rudder"] = min(max(rec["rudder"], -act.delta_max), act.delta_max)
        rec["propeller"] = min(max(rec["propeller"], act.n_min), act.n_max)
        self._time = float(s.time)
        self._steps = 0
        self._t0 = self._time
        self._status = RunStatus.RUNNING
        self.history = []
        self.lf_history = []
        self._observe()
        rep = self.state
        if self.record:
            self.history.append(rep)
            self.lf_history.append(self.lf_state)
        return rep

    @property
    def time(self) -> float:
        """Simulation time, s."""
        return self._time

    @property
    def status(self) -> RunStatus:
        """``running``, or ``diverged`` / ``grounded`` once a step has diverged or grounded."""
        return self._status

    @property
    def state(self) -> ShipState:
        """The reported state (LF + wave-frequency motion) at :attr:`time`."""
        return ShipState.from_values(self._reported[0].tolist(), self._time)

    @property
    def lf_record(self) -> Record:
        """The live LF state record (:data:`~shipsim.state.STATE_DTYPE`) that :func:`advance` updates in place.

        For compiled loops that drive this simulator's state directly (e.g. :mod:`shipsim.run`); writing to it
        bypasses the checks of :meth:`set_lf_state`.
        """
        return self._state[0]

    @property
    def lf_state(self) -> ShipState:
        """The low-frequency manoeuvring state at :attr:`time`."""
        return ShipState.from_values(self._state[0].tolist(), self._time)

    @property
    def shallow(self) -> bool:
        """True in finite water depth (squat and under-keel clearance are modelled)."""
        return bool(math.isfinite(self.params.vessel.squat.clearance))

    def squat(self) -> tuple[float, float, float]:
        """(sinkage at the bow m, sinkage at the stern m, under-keel clearance m) of the current LF state, as the
        closed loop's rows have them (:func:`squat_state`); NaN, NaN, NaN in deep water."""
        out = np.empty(3)
        squat_series(self._state, self._time, self.dt, self.params.vessel, self.params.environment, out[0:1],
                     out[1:2], out[2:3])
        return float(out[0]), float(out[1]), float(out[2])

    def set_lf_state(self, state: ShipState) -> None:
        """Overwrite the current LF state (pose, velocities and actuators) without resetting time or history."""
        for name in STATE_FIELDS:
            _check_finite(f"state.{name}", getattr(state, name))
        self._state[:] = state.to_record()
        self._state[0]["theta"] = wrap_2pi(self._state[0]["theta"])
        self._observe()

    def advanced_externally(self, steps: int, status: RunStatus = RunStatus.RUNNING) -> None:
        """Record that a compiled loop advanced :attr:`lf_record` by ``steps`` steps of ``dt`` (ending with
        ``status``): updates :attr:`time`, :attr:`status` and the reported state.  History is not recorded."""
        self._steps += int(steps)
        self._time = self._t0 + self._steps * self.dt
        self._status = status
        self._observe()

    def step(self, rudder_cmd: float, propeller_cmd: float) -> ShipState:
        """Advance one ``dt`` with the commanded rudder (rad, positive to port) and propeller (rev/s).

        Returns the reported state.  Raises :class:`InputError` for non-finite commands and
        :class:`SimulationDivergedError` (after setting :attr:`status`) when the integration diverges.
        """
        d = _check_finite("rudder_cmd", rudder_cmd)
        n = _check_finite("propeller_cmd", propeller_cmd)
        if self._status is not RunStatus.RUNNING:
            raise SimulationDivergedError(f"the run has stopped ({self._status.value}); call reset() first")
        t_next = self._t0 + (self._steps + 1) * self.dt
        code = self._step_fn(self._state, self._reported, t_next, self.dt, d, n, self.params.vessel,
                             self.params.environment)
        if code != CODES.running:
            self._status = RunStatus.from_code(code)
            if self._status is RunStatus.GROUNDED:
                raise SimulationDivergedError(
                    f"the ship grounded at t = {self._time:.1f} s (status grounded: the under-keel clearance of the "
                    f"next step would be <= 0); the state and history are kept up to that time"
                )
            raise SimulationDivergedError(
                f"simulation diverged at t = {self._time:.1f} s (status {self._status.value}: the state became NaN "
                f"or a speed or the yaw rate left the physical bounds); the state and history are kept up to that "
                f"time"
            )
        self._steps += 1
        self._time = t_next
        rep = self.state
        if self.record:
            self.history.append(rep)
            self.lf_history.append(self.lf_state)
        return rep

    def run(self, rudder_cmds: Sequence[float] | np.ndarray, propeller_cmds: Sequence[float] | np.ndarray
            ) -> tuple[np.ndarray, np.ndarray]:
        """Open-loop run through the compiled :func:`simulate`; returns the LF states (n+1 records of
        :data:`~shipsim.state.STATE_DTYPE`) and the reported ones (n+1 records of
        :data:`~shipsim.state.MOTION_DTYPE`), read by name (``lf["x"]``).

        Rows after a divergence are NaN, and :attr:`status` says why.  History is not recorded by this method.
        """
        rc = np.ascontiguousarray(rudder_cmds, dtype=np.float64)
        pc = np.ascontiguousarray(propeller_cmds, dtype=np.float64)
        if rc.shape != pc.shape or rc.ndim != 1:
            raise InputError(f"rudder_cmds and propeller_cmds must be 1-D and equal length, got {rc.shape}, {pc.shape}")
        if not (np.all(np.isfinite(rc)) and np.all(np.isfinite(pc))):
            raise InputError("rudder_cmds and propeller_cmds must be finite")
        if self._status is not RunStatus.RUNNING:
            raise SimulationDivergedError(f"the run has stopped ({self._status.value}); call reset() first")
        lf = np.empty((rc.size + 1, len(STATE_FIELDS))).view(STATE_DTYPE)[:, 0]
        obs = np.empty((rc.size + 1, NMOTION))
        done, code = simulate(self._state[0], self._time, self.dt, rc, pc, self.params.vessel,
                              self.params.environment, lf, obs)
        if done < rc.size:  # the rows the run did not reach
            lf[done + 1:] = np.nan
            obs[done + 1:] = np.nan
        self._steps += done
        self._time = self._t0 + self._steps * self.dt
        self._status = RunStatus.from_code(code)
        self._observe()
        return lf, obs.view(MOTION_DTYPE)[:, 0]
