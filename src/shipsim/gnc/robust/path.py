"""Guidance of the robust autopilot: the waypoint route smoothed into straight legs joined by circular turns that the
ship can sail (turn anticipation), followed by integral line-of-sight (ILOS) guidance with sideslip compensation
and a look-ahead distance that adapts to the ship's length and speed.  One block (``reset``/``step``), one kernel.

Route (Python, once per waypoint table, :func:`smooth_route`): at each interior waypoint i with course change
Delta chi_i, a circular arc of radius R_i tangent to both legs replaces the corner.  R_i is the ship's turning
radius at the design rudder (``ManoeuvringModel.R_turn``) unless the legs are too short for it; then R_i is the
largest radius whose tangent points d_i = R_i tan(|Delta chi_i| / 2) fit (a leg shared by two turns is shared in
proportion).  A turn whose R_i is below the ship's tightest turn (``R_min``, the largest rudder) cannot be sailed
inside its legs: :func:`route_feasibility` names it.

Wheel-over: the path direction chi_p is taken ``wheel_over_T * T(U_w) * V_g = wheel_over_T * T' * L * V_g / U_w``
metres ahead of the ship's nearest point along the route (U_w the speed through the water, V_g over ground), so
the ship starts each turn ``wheel_over_T`` Nomoto time constants before the arc's tangent point, since it needs
about its Nomoto time constant to build up its rate of turn (the pilots' wheel-over point; Fossen 2011 ch. 10.3.2).
The leads are set in the ship's own time and laid out over ground: the look-ahead Delta and the cross-track lead
get the same factor V_g / U_w (within 0.5-2; exactly 1 without a current).  The cross-track error is the one to
the segment the ship is on.

ILOS on the current segment (Borhaug, Pavlov & Pettersen 2008; Fossen 2011 eq. 10.73-10.74), interface frame::

    e       cross-track error, positive to the left of the path (m)
    chi_p   the path's direction at the ship's nearest point (rad from east CCW)
    Delta   = clip(lookahead_L * L * V_g / U_w + lookahead_s * V_g, Delta_min, Delta_max)        (m)
    psi_d   = chi_p - atan(e / Delta) - beta,   beta = atan2(v, u)

with u, v the estimated body-frame velocity over ground, so beta holds the current's crab angle.  With the current
known (``crab_known_current``, the default), beta is split in two: the hull's own drift through the water,
beta_w = atan2(v_w, u_w) with (u_w, v_w) the estimate less the known current, and the current's share, solved for the
LOS course chi_los = chi_p - atan(e / Delta) itself::

    psi_d = chi_los - asin(c_perp / U_w) - beta_w,   c_perp = -c_x sin chi_los + c_y cos chi_los

(the heading whose velocity through the water, U_w at the hull's drift, plus the current points along chi_los).
The measured atan2(v, u) depends on the heading itself (turning the ship turns the current's share of its course), so
the heading loop closed through it has a gain that changes with the current's direction; the known current takes
that coupling out.  (The ILOS
integral, a low-passed or adaptive crab angle, the turn's own drift, a virtual ship ahead and a time-varying
look-ahead were options, off by default and measured worse; they were removed on 2026-12-22, docs/gnc.md keeps
the measurements.)  After the final leg's end line the ship is steered straight at the final waypoint (it turns
back rather than sail away).

Approach terms (docs/gnc.md): ``cte_lead_T`` takes the approach angle on the error predicted
T_lead = cte_lead_T T' L / U_w ahead, e + T_lead V_g sin(course over ground - chi_here), chi_here the path's direction
at the nearest point.  Kick ahead: while
|wrap(psi_d - psi)| > ``kick_angle`` the desired speed is raised to ``kick_speed_ratio`` times the set speed (at most
the full-ahead speed n_max / rev_per_speed).

Kernel::

    path_step(p, s, x, y, theta, u, v, r) -> GuidanceOutput     (the outputs of the monograph's guidance_step)
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

import numba
import numpy as np
from pydantic import Field

from shipsim.conventions import earth_to_body, wrap_2pi, wrap_pi
from shipsim.gnc._base import check_finite
from shipsim.gnc.contract import GuidanceOutput, missed_waypoint, reached_waypoint
from shipsim.gnc.robust.ship_model import ManoeuvringModel
from shipsim.models import StrictModel
from shipsim.numerics import FastCall
from shipsim.state import Record
from shipsim.waypoints import check_waypoints

PATH_STATE_DTYPE = np.dtype([
    ("segment", np.int64),  # index of the segment followed
    ("beta", np.float64),  # the crab angle, rad
    ("initialised", np.bool_),
    ("no_more_waypoints", np.bool_),
    ("finished", np.bool_),
])
"""The path guidance's state record."""

(SEG_KIND, SEG_X0, SEG_Y0, SEG_X1, SEG_Y1, SEG_CHI, SEG_CX, SEG_CY, SEG_R, SEG_DIR, SEG_SWEEP, SEG_WP,
 SEG_LEN) = range(13)
SEG_FIELDS = 13
"""Columns of the segment table: kind (0 line, 1 arc), start and end point (m), line direction or arc start tangent
(rad), arc centre (m), radius (m), turn direction (+1 CCW, -1 CW), sweep (rad), waypoint index, length (m)."""


@dataclass(frozen=True)
class TurnCheck:
    """One interior waypoint's turn: what it needs and what the ship can do."""

    waypoint: int
    """Row of the waypoint table (1 = the first waypoint after the start point)."""
    x: float
    y: float
    turn_deg: float
    """Course change, deg (positive to port)."""
    radius_m: float
    """Largest radius that fits the legs (at most the design radius), m."""
    R_min_m: float
    """The ship's tightest steady turn, m."""
    legs_m: tuple[float, float]
    """Lengths of the legs before and after, m."""

    @property
    def feasible(self) -> bool:
        """The turn fits inside its legs at a radius the ship can sail."""
        return self.radius_m >= self.R_min_m

    def message(self) -> str:
        """A warning naming the waypoint."""
        return (f"waypoint {self.waypoint} ({self.x:g}, {self.y:g}): a {abs(self.turn_deg):.0f} deg turn between legs "
                f"of {self.legs_m[0]:.0f} m and {self.legs_m[1]:.0f} m needs a turning radius of at most "
                f"{self.radius_m:.0f} m, but the ship's tightest turn is {self.R_min_m:.0f} m: it cannot be sailed "
                f"inside the legs")


def _turns(wp: np.ndarray, R_design: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(course change rad, radius m, tangent distance m) of each interior waypoint (index 1 .. n-2)."""
    n = wp.shape[0]
    legs = np.hypot(np.diff(wp[:, 0]), np.diff(wp[:, 1]))
    chis = np.arctan2(np.diff(wp[:, 1]), np.diff(wp[:, 0]))
    dchi = np.array([wrap_pi(chis[i] - chis[i - 1]) for i in range(1, n - 1)])
    tan_half = np.tan(np.abs(dchi) / 2.0)
    d_des = R_design * tan_half
    d = d_des.copy()
    for j, i in enumerate(range(1, n - 1)):  # vertex i joins leg i-1 (index i-1) and leg i (index i)
        for leg, other in ((i - 1, i - 1), (i, i + 1)):  # the other vertex on that leg (vertex index)
            other_d = d_des[other - 1] if 1 <= other <= n - 2 and other != i else 0.0
            share = legs[leg] * d_des[j] / (d_des[j] + other_d) if d_des[j] + other_d > 0 else legs[leg]
            d[j] = min(d[j], share)
    with np.errstate(divide="ignore", invalid="ignore"):
        R = np.where(tan_half > 1e-9, d / tan_half, R_design)
    return dchi, R, d


def route_feasibility(waypoints: object, model: ManoeuvringModel) -> list[TurnCheck]:
    """The turn at each interior waypoint of a waypoint table (start point first) against the ship's turning."""
    wp = check_waypoints(waypoints)
    dchi, R, _ = _turns(wp, model.R_turn)
    legs = np.hypot(np.diff(wp[:, 0]), np.diff(wp[:, 1]))
    return [TurnCheck(waypoint=i, x=float(wp[i, 0]), y=float(wp[i, 1]), turn_deg=math.degrees(float(dchi[i - 1])),
                      radius_m=float(R[i - 1]), R_min_m=model.R_min, legs_m=(float(legs[i - 1]), float(legs[i])))
            for i in range(1, wp.shape[0] - 1)]


def _tangent(c1: np.ndarray, r1: float, s1: float, c2: np.ndarray, r2: float, s2: float
             ) -> tuple[np.ndarray, np.ndarray, float] | None:
    """The line leaving circle 1 (centre, radius m, direction +1 CCW / -1 CW) and joining circle 2 in its direction:
    (exit point, entry point, line direction rad), or None when the circles overlap too much for one.

    Travelling with the centre on the left (CCW) or right (CW): c = P + s r n(t), n the left normal of the line's
    direction t, so c2 - c1 = L t + (s2 r2 - s1 r1) n(t) (the Dubins tangents, Dubins 1957)."""
    D = c2 - c1
    rho = s2 * r2 - s1 * r1
    d2 = float(D @ D) - rho * rho
    if d2 <= 1e-9:
        return None
    ang = math.atan2(float(D[1]), float(D[0])) - math.atan2(rho, math.sqrt(d2))
    t = np.array([math.cos(ang), math.sin(ang)])
    nrm = np.array([-t[1], t[0]])
    return c1 - s1 * r1 * nrm, c2 - s2 * r2 * nrm, ang


@dataclass
class _Vertex:
    """A corner of the route: the intersection of the lines in and out, and the first waypoint it stands for."""

    p: np.ndarray
    chi_in: float
    chi_out: float
    wp_in: int
    """Waypoint index of the leg that arrives at this corner."""
    wp: int
    """Waypoint index of the leg that leaves this corner (the speed and index the turn sails with)."""
    tight: bool = False
    """Two turns merged: sail it at the feasible radius, not the design radius."""

    @property
    def turn(self) -> float:
        return wrap_pi(self.chi_out - self.chi_in)


def _merge(a: _Vertex, b: _Vertex) -> _Vertex | None:
    """One corner for two consecutive turns the same way: where a's line in meets b's line out (None if parallel
    or a U-turn)."""
    t1 = np.array([math.cos(a.chi_in), math.sin(a.chi_in)])
    t2 = np.array([math.cos(b.chi_out), math.sin(b.chi_out)])
    total = wrap_pi(b.chi_out - a.chi_in)
    if abs(total) < 1e-6 or abs(a.turn + b.turn) >= math.pi - 1e-3:
        return None
    M = np.column_stack([t1, -t2])
    sol = np.linalg.solve(M, b.p - a.p)
    return _Vertex(a.p + sol[0] * t1, a.chi_in, b.chi_out, a.wp_in, b.wp, tight=True)


def turn_growths(chi_in: float, chi_out: float, cx_u: float, cy_u: float, samples: int = 9) -> np.ndarray:
    """How much wider (> 1) or tighter (< 1) a turn from course ``chi_in`` to ``chi_out`` (rad) is over ground than
    through the water, for a ship turning at a steady rate in a uniform current of ``(cx_u, cy_u)`` (the current's
    east and north components over the ship's speed through the water U, -): at ``samples`` headings evenly over
    the turn, float64[samples].

    Through the water the ship sails a circle of radius R at rate r = U / R; over ground its velocity is V = U t + c
    (t its heading's unit vector) and its acceleration U r n (n the normal), so where it heads along t its track's
    radius of curvature is |V|^3 / (U r (U + c.t)) = R (1 + 2 a + q)^(3/2) / (1 + a), a = c.t / U, q = |c|^2 / U^2:
    wider where the current follows the ship, tighter where it stems it.  Needs |c| < U (a current slower than the
    ship, as the generated scenarios and any sailable passage have)."""
    sweep = wrap_pi(chi_out - chi_in)
    t = chi_in + sweep * np.linspace(0.0, 1.0, max(int(samples), 2))
    a = cx_u * np.cos(t) + cy_u * np.sin(t)
    q = cx_u * cx_u + cy_u * cy_u
    return np.asarray((1.0 + 2.0 * a + q) ** 1.5 / np.maximum(1.0 + a, 1e-3), dtype=np.float64)


def smooth_route(waypoints: np.ndarray, R_design: float | Callable[[float, float], float], R_feasible: float = 0.0,
                 share: float = 1.0) -> np.ndarray:
    """The segment table (float64[n_seg, SEG_FIELDS]) of a checked waypoint table: straight lines joined by arcs.

    Each interior waypoint (a corner) gets a circle tangent to both its legs' lines, of the design radius where the
    legs allow it, else the largest that fits (legs shared in proportion).  Where that is below ``R_feasible`` (m, a
    turn the ship can sail), the circle gets ``R_feasible`` and consecutive circles are joined by their common
    tangent (Dubins 1957), so the ship is given a route it can sail; two turns the same way too close for that
    become one turn at the corner where their outer legs meet.  The start point and the final waypoint are circles
    of radius 0.  ``R_design`` may be a function of a corner's incoming and outgoing course (rad) instead (the
    design radius of that turn, as in a current: :func:`turn_growths`).  Should that not give every circle
    its tangents (circles forced to R_feasible overlapping near the route's ends), the route falls back to
    the largest circles that fit inside 99.9 % of the legs (``share``)."""
    wp = waypoints
    n = wp.shape[0]
    chis = np.arctan2(np.diff(wp[:, 1]), np.diff(wp[:, 0]))
    verts = [_Vertex(wp[i, :2].astype(float), float(chis[i - 1]), float(chis[i]), i, i + 1) for i in range(1, n - 1)]
    start, final = wp[0, :2].astype(float), wp[n - 1, :2].astype(float)
    forced: set[int] = set()
    for _ in range(4 * n + 4):
        pts = [start, *[v.p for v in verts], final]
        legs = [float(np.hypot(*(pts[j + 1] - pts[j]))) for j in range(len(pts) - 1)]
        tan_half = [math.tan(abs(v.turn) / 2.0) for v in verts]
        d_des = [(R_design(v.chi_in, v.chi_out) if callable(R_design) else R_design) * th
                 for v, th in zip(verts, tan_half, strict=True)]
        radii, fits = [], []
        for j, v in enumerate(verts):
            d = d_des[j]
            for leg, other in ((j, j - 1), (j + 1, j + 1)):  # leg j comes in, leg j+1 goes out
                od = d_des[other] if 0 <= other < len(verts) else 0.0
                if d_des[j] + od > 0.0:
                    d = min(d, share * legs[leg] * d_des[j] / (d_des[j] + od))
            if tan_half[j] < 1e-9:  # no turn: the corner is a point on a straight route
                fits.append(0.0)
                radii.append(0.0)
                continue
            r_fit = d / tan_half[j]
            if v.tight and R_feasible > 0.0:  # two turns in one: as tight as the ship can sail, no tighter
                r_fit = min(r_fit, R_feasible)
            fits.append(r_fit)
            radii.append(r_fit if (r_fit >= R_feasible or j in forced) else R_feasible)
        circ: list[tuple[np.ndarray, float, float]] = [(start, 0.0, 1.0)]
        for j, v in enumerate(verts):
            sgn = 1.0 if v.turn > 0 else -1.0
            t_in = np.array([math.cos(v.chi_in), math.sin(v.chi_in)])
            tp = v.p - radii[j] * tan_half[j] * t_in
            circ.append((tp + sgn * radii[j] * np.array([-t_in[1], t_in[0]]), radii[j], sgn))
        circ.append((final, 0.0, 1.0))
        links = [_tangent(*circ[j], *circ[j + 1]) for j in range(len(circ) - 1)]
        sweeps = []
        for j in range(len(verts)):
            c, r, sgn = circ[j + 1]
            if links[j] is None or links[j + 1] is None:
                sweeps.append(math.nan)
                continue
            e_pt, x_pt = links[j][1], links[j + 1][0]  # type: ignore[index]
            a_e = math.atan2(e_pt[1] - c[1], e_pt[0] - c[0])
            a_x = math.atan2(x_pt[1] - c[1], x_pt[0] - c[0])
            sw = (sgn * (a_x - a_e)) % (2.0 * math.pi)
            sweeps.append(0.0 if sw > 2.0 * math.pi - 1e-6 else sw)
        bad = [j for j in range(len(verts)) if not (sweeps[j] <= abs(verts[j].turn) + 0.5) and radii[j] > 0.0]
        if not bad:
            break
        j = bad[0]
        nb = j + 1 if ((j + 1 < len(verts) and j + 1 in bad) or links[j + 1] is None) else j - 1
        a, b = (j, nb) if nb > j else (nb, j)
        merged = None
        if a >= 0 and b < len(verts) and verts[a].turn * verts[b].turn > 0 and radii[a] > 0 and radii[b] > 0:
            merged = _merge(verts[a], verts[b])
        if merged is not None:
            verts[a:b + 1] = [merged]
            forced = {k if k < a else k - 1 for k in forced if k != b}
        else:
            forced.update(k for k in (a, b) if 0 <= k < len(verts))
            forced.add(j)
    if any(lk is None for lk in links):
        if R_feasible > 0.0 or share >= 1.0:
            return smooth_route(waypoints, R_design, 0.0, 0.999)
        raise ValueError("smooth_route: no tangent joins the route's turns")  # not reached for a checked table
    rows: list[list[float]] = []
    for j, lk in enumerate(links):
        p1, p2, ang = lk  # type: ignore[misc]
        if j > 0 and circ[j][1] > 0.0 and sweeps[j - 1] > 1e-9:
            c, r, sgn = circ[j]
            e_pt = links[j - 1][1]  # type: ignore[index]
            a_e = math.atan2(e_pt[1] - c[1], e_pt[0] - c[0])
            rows.append([1.0, float(e_pt[0]), float(e_pt[1]), float(p1[0]), float(p1[1]), a_e + sgn * 0.5 * math.pi,
                         float(c[0]), float(c[1]), r, sgn, sweeps[j - 1], float(verts[j - 1].wp), r * sweeps[j - 1]])
        length = float(math.hypot(p2[0] - p1[0], p2[1] - p1[1]))
        if length > 1e-6 or j == len(links) - 1:
            wp_idx = verts[j].wp_in if j < len(verts) else n - 1
            rows.append([0.0, float(p1[0]), float(p1[1]), float(p2[0]), float(p2[1]), float(ang), 0.0, 0.0, 0.0, 0.0,
                         0.0, float(wp_idx), max(length, 1e-6)])
    return np.ascontiguousarray(np.array(rows, dtype=np.float64))


class PathKernelParams(NamedTuple):
    """What :func:`path_step` takes."""

    segments: np.ndarray
    """float64[n_seg, SEG_FIELDS], see :data:`SEG_FIELDS`."""
    waypoints: np.ndarray
    """float64[n, 3] (x, y, speed), start point first."""
    L: float
    lookahead_L: float
    lookahead_s: float
    lookahead_min: float
    lookahead_max: float
    max_intercept: float
    wheel_over_s: float
    R_w_final: float
    end_at_final_line: bool
    crab: bool
    kick_angle: float
    kick_speed: float
    kick_ratio: float
    cte_lead: float
    cte_rate_lead: float
    crab_known_current: bool
    current_x: float
    current_y: float
    dt: float


class PathParams(StrictModel):
    """ILOS and turn-anticipation settings; lengths scale with the ship (see the module docstring)."""

    lookahead_L: float = Field(default=1.99, ge=0.0, le=20.0,
                               description="look-ahead per ship length, -, times V_g / U_w (laid out over ground)")
    lookahead_s: float = Field(default=0.0, ge=0.0, le=600.0, description="look-ahead per speed over ground, s")
    lookahead_min_L: float = Field(default=0.8, gt=0.0, le=20.0, description="smallest look-ahead over L, -")
    lookahead_max_L: float = Field(default=4.0, gt=0.0, le=50.0, description="largest look-ahead over L, -")
    cte_lead_T: float = Field(
        default=0.15, ge=0.0, le=5.0,
        description="the approach angle is taken on the cross-track error predicted this many Nomoto time constants"
        " ahead, e + T_lead de/dt (damps the approach of a ship that turns slowly; 0: the present error), -")
    cte_rate_lead_T: float = Field(
        default=0.0, ge=0.0, le=5.0,
        description="the predicted error also takes the ship's turning into account: + U T_r^2 (r - r_path) / 2 with "
        "T_r this many Nomoto time constants, r_path the path's own rate U / R (a ship already turning back toward "
        "its path eases off before it overshoots; 0: off), -")
    kick_angle: float = Field(
        default=math.radians(34.0), ge=0.0, le=math.pi,
        description="kick ahead: while the heading is this far from the desired one, the desired speed is the ship's"
        " full-ahead speed (more slipstream over the rudder turns the ship sooner; 0: never), rad")
    kick_speed_ratio: float = Field(
        default=1.1, ge=1.0, le=10.0,
        description="the kick ahead's desired speed at most this times the leg's set speed (a burst of the engine for "
        "the rudder's slipstream, not a race: the speed stays within 15 % of the set speed), -")
    max_intercept: float = Field(default=math.radians(90.0), gt=0.0, le=math.pi / 2,
                                 description="largest angle the LOS steers toward the path, rad")
    wheel_over_T: float = Field(default=0.4, ge=0.0, le=5.0,
                                description="wheel-over lead per Nomoto time constant, - (lead = this * T(U_w) * V_g,"
                                " U_w the speed through the water, V_g over ground)")
    feasible_factor: float = Field(default=1.05, ge=1.0, le=5.0,
                                   description="radius of a turn the legs are too short for, over R_min, -")
    radius_factor: float = Field(default=1.03, ge=0.5, le=5.0,
                                 description="turn radius over the ship's radius at the design rudder, -")
    crab_compensation: bool = Field(default=True, description="subtract the estimated crab angle atan2(v, u)")
    crab_known_current: bool = Field(
        default=True,
        description="take the current's share of the crab angle from the known current (the heading whose water "
        "velocity plus the current points along the LOS course) and only the hull's own drift from the estimate")
    R_w_final: float = Field(default=50.0, ge=0.0, description="acceptance radius of the final waypoint, m")
    end_at_final_line: bool = Field(default=False, description="also finish past the final waypoint's line")
    dt: float = Field(default=0.1, gt=0.0, le=1.0, description="step, s")

    def kernel_params(self, waypoints: np.ndarray, model: ManoeuvringModel,
                      current: tuple[float, float] = (0.0, 0.0)) -> PathKernelParams:
        """The kernel's record for a checked waypoint table and the ship ``model`` in a known uniform ``current``
        (east, north components, m/s): each turn's radius over ground is the design radius times
        :func:`turn_growths` averaged over the turn's course directions (the ship's rudder makes up the rest: a
        little more where the current follows it, less where it stems it), with U the route's lowest set speed (the
        speed through the water the speed control holds)."""
        L = model.L
        cx, cy = float(current[0]), float(current[1])
        c = math.hypot(cx, cy)
        u_low = float(np.min(waypoints[1:, 2])) if waypoints.shape[0] > 1 else 0.0
        R0 = self.radius_factor * model.R_turn
        R_design: float | Callable[[float, float], float] = R0
        if c > 0.0 and u_low > 0.5:
            def R_design(chi_in: float, chi_out: float) -> float:
                # the mean over nine headings evenly over the turn: a measured choice (docs/gnc.md), close to,
                # not equal to, the arc-length mean that would give the turn's equivalent circle exactly
                return R0 * float(np.mean(turn_growths(chi_in, chi_out, cx / u_low, cy / u_low)))
        segments = smooth_route(waypoints, R_design, self.feasible_factor * model.R_min)
        return PathKernelParams(
            segments, waypoints, L, self.lookahead_L, self.lookahead_s, self.lookahead_min_L * L,
            self.lookahead_max_L * L, self.max_intercept, self.wheel_over_T * model.T_prime * L,
            self.R_w_final, self.end_at_final_line, self.crab_compensation, self.kick_angle,
            model.n_max / model.rev_per_speed, self.kick_speed_ratio,
            self.cte_lead_T * model.T_prime * L, self.cte_rate_lead_T * model.T_prime * L,
            self.crab_known_current, cx, cy, self.dt,
        )


@numba.njit(cache=True)
def _segment_error(seg: np.ndarray, x: float, y: float) -> tuple[float, float, float, float]:
    """(cross-track e positive left m, path direction rad, progress along m, remaining m) on one segment."""
    if seg[SEG_KIND] == 0.0:
        chi = seg[SEG_CHI]
        tx = math.cos(chi)
        ty = math.sin(chi)
        px = x - seg[SEG_X0]
        py = y - seg[SEG_Y0]
        along = px * tx + py * ty
        return -px * ty + py * tx, chi, along, seg[SEG_LEN] - along
    cx = seg[SEG_CX]
    cy = seg[SEG_CY]
    sgn = seg[SEG_DIR]
    R = seg[SEG_R]
    rho = math.sqrt((x - cx) ** 2 + (y - cy) ** 2)
    ang = math.atan2(y - cy, x - cx)
    a0 = math.atan2(seg[SEG_Y0] - cy, seg[SEG_X0] - cx)
    phi = sgn * wrap_pi(ang - a0)  # angle swept so far
    if phi < -0.5 * math.pi:
        phi += 2.0 * math.pi
    chi = ang + sgn * 0.5 * math.pi
    return sgn * (R - rho), chi, phi * R, (seg[SEG_SWEEP] - phi) * R


@numba.njit(cache=True)
def _tangent_ahead(segs: np.ndarray, k: int, along: float, lead: float) -> float:
    """The path's direction (rad) ``lead`` metres along the path ahead of the ship's point ``along`` of segment k."""
    j = k
    pos = along if along > 0.0 else 0.0
    dist = lead
    while j < segs.shape[0] - 1 and pos + dist > segs[j, SEG_LEN]:
        dist -= segs[j, SEG_LEN] - pos
        pos = 0.0
        j += 1
    if segs[j, SEG_KIND] == 0.0:
        return segs[j, SEG_CHI]
    a = pos + dist
    if a > segs[j, SEG_LEN]:
        a = segs[j, SEG_LEN]
    return segs[j, SEG_CHI] + segs[j, SEG_DIR] * a / segs[j, SEG_R]


@numba.njit(cache=True)
def _through_water(p: PathKernelParams, theta: float, u: float, v: float) -> tuple[float, float, float]:
    """(u_w, v_w, U_w): the estimated body-frame velocity over ground (u, v, m/s) less the known current, and its
    magnitude, the speed through the water, m/s."""
    u_c, v_c = earth_to_body(p.current_x, p.current_y, theta)
    u_w = u - u_c
    v_w = v - v_c
    return u_w, v_w, math.sqrt(u_w * u_w + v_w * v_w)


@numba.njit(cache=True)
def _crab_parts(p: PathKernelParams, u: float, v: float, u_w: float, v_w: float, U_w: float, chi_los: float
                ) -> tuple[float, float]:
    """The crab angle of the LOS heading in two parts (rad): the drift measured from the estimate (u, v over ground,
    m/s; u_w, v_w, U_w through the water, :func:`_through_water`) and the known current's share for the LOS course
    ``chi_los`` (see the module docstring).  Without ``crab_known_current`` the first is atan2(v, u), the whole
    crab, and the second 0; with it the first is the hull's own drift through the water and the second
    asin(c_perp / U_w), c_perp held within 0.95 U_w (a current as fast as the ship across its course leaves no
    heading that holds the course).  Below 0.5 m/s both are 0."""
    if not p.crab_known_current:
        return (math.atan2(v, u) if math.sqrt(u * u + v * v) > 0.5 else 0.0), 0.0
    if U_w <= 0.5:
        return 0.0, 0.0
    c_perp = -p.current_x * math.sin(chi_los) + p.current_y * math.cos(chi_los)
    ratio = min(max(c_perp / U_w, -0.95), 0.95)
    return math.atan2(v_w, u_w), math.asin(ratio)


@numba.njit(cache=True)
def path_step(p: PathKernelParams, s: Record, x: float, y: float, theta: float, u: float, v: float, r: float
              ) -> GuidanceOutput:
    """One guidance step; see the module docstring."""
    segs = p.segments
    nseg = segs.shape[0]
    wps = p.waypoints
    n = wps.shape[0]
    U = math.sqrt(u * u + v * v)
    k = s.segment
    e, chi, along, remaining = _segment_error(segs[k], x, y)
    while k < nseg - 1 and remaining <= 0.0:  # past the segment's end: follow the next one
        k += 1
        e, chi, along, remaining = _segment_error(segs[k], x, y)
    s.segment = k
    chi_here = chi  # the path's direction at the ship's nearest point
    idx = int(segs[k, SEG_WP])
    last = k == nseg - 1
    xf = wps[n - 1, 0]
    yf = wps[n - 1, 1]
    if last:
        s.no_more_waypoints = True
        if reached_waypoint(x, y, xf, yf, p.R_w_final) or (
            p.end_at_final_line and missed_waypoint(x, y, wps[n - 2, 0], wps[n - 2, 1], xf, yf)):
            s.finished = True
    u_w, v_w, U_w = _through_water(p, theta, u, v)
    # the leads are set in the ship's own time (its T at its speed through the water) and laid out over ground:
    # times V_g / U_w, within 0.5-2 (both speeds floored at 0.5 m/s: exactly 1 without a current)
    ground = min(max(max(U, 0.5) / max(U_w, 0.5), 0.5), 2.0)
    chi = _tangent_ahead(segs, k, along, ground * p.wheel_over_s)  # wheel-over: the path's direction lead m ahead
    delta = p.L * p.lookahead_L * ground + p.lookahead_s * U  # lookahead_s s at the speed over ground
    if delta < p.lookahead_min:
        delta = p.lookahead_min
    elif delta > p.lookahead_max:
        delta = p.lookahead_max
    turning_back = last and remaining < 0.0  # past the final waypoint's line outside R_w_final: turn back to it
    if turning_back:
        chi = math.atan2(yf - y, xf - x)
        e = 0.0
    z_lead = e
    if p.cte_lead > 0.0 and U > 0.5 and not turning_back:
        # the error predicted T_lead = cte_lead_T T' L / U_w ahead: e + T_lead V_g sin(course over ground - chi)
        z_lead += ground * p.cte_lead * math.sin(theta + math.atan2(v, u) - chi_here)
    if p.cte_rate_lead > 0.0 and U > 0.5 and not turning_back:
        # and the ship's turning relative to the path's: V_g T_r^2 (r - r_path) / 2, T_r = cte_rate_lead_T T' L / U_w
        r_path = segs[k, SEG_DIR] * U / segs[k, SEG_R] if segs[k, SEG_KIND] != 0.0 else 0.0
        t_r = p.cte_rate_lead / max(U_w, 0.5)
        z_lead += 0.5 * U * t_r * t_r * (r - r_path) * math.cos(theta + math.atan2(v, u) - chi_here)
    approach = math.atan(z_lead / delta)
    if approach > p.max_intercept:
        approach = p.max_intercept
    elif approach < -p.max_intercept:
        approach = -p.max_intercept
    chi_look = chi - approach
    beta = 0.0
    if p.crab:
        b_now, share = _crab_parts(p, u, v, u_w, v_w, U_w, chi_look)
        if not s.initialised:
            s.beta = b_now
        s.beta += wrap_pi(b_now - s.beta)  # the measured drift, unwrapped across +-pi as a state
        beta = s.beta + share
    s.initialised = True
    psi_d = chi_look - beta
    x0 = wps[idx - 1, 0]
    y0 = wps[idx - 1, 1]
    x1 = wps[idx, 0]
    y1 = wps[idx, 1]
    u_d = wps[idx, 2]
    if (p.kick_angle > 0.0 and abs(wrap_pi(psi_d - theta)) > p.kick_angle and p.kick_speed > u_d
            and not turning_back):  # no kick for the turn back to a missed final waypoint
        u_d = min(p.kick_speed, p.kick_ratio * u_d)
    return GuidanceOutput(
        wrap_2pi(psi_d), u_d, idx, math.sqrt((x1 - x0) ** 2 + (y1 - y0) ** 2), math.atan2(y1 - y0, x1 - x0),
        x + delta * math.cos(chi_look), y + delta * math.sin(chi_look), s.finished, s.no_more_waypoints, True,
    )


class PathGuidance:
    """Route smoothing + ILOS block.  ``step(x, y, theta, u, v) -> GuidanceOutput``; kernel :func:`path_step`.

    ``waypoints`` is float64[n, 3] with the start point as row 0; ``model`` the ship's manoeuvring data.
    """

    def __init__(self, waypoints: object, model: ManoeuvringModel, params: PathParams | None = None,
                 current: tuple[float, float] = (0.0, 0.0)) -> None:
        self.model = model
        self.params = params if params is not None else PathParams()
        self.current = (float(current[0]), float(current[1]))
        self.state_array = np.zeros(1, PATH_STATE_DTYPE)
        """The block's state: one :data:`PATH_STATE_DTYPE` record."""
        self._kernel = FastCall(path_step)
        self.reset(waypoints)

    @property
    def waypoints(self) -> np.ndarray:
        """The waypoint table float64[n, 3] (x, y, speed), the start point as row 0."""
        return self.kernel_params.waypoints

    @property
    def segments(self) -> np.ndarray:
        """The smoothed route, float64[n_seg, SEG_FIELDS]."""
        return self.kernel_params.segments

    def reset(self, waypoints: object | None = None) -> None:
        """Back to the first leg (optionally with a new waypoint table)."""
        if waypoints is not None:
            self.kernel_params = self.params.kernel_params(check_waypoints(waypoints), self.model, self.current)
        self.state_array[:] = np.zeros(1, PATH_STATE_DTYPE)

    def step(self, x: float, y: float, theta: float, u: float, v: float, r: float = 0.0) -> GuidanceOutput:
        """Setpoints for the (estimated) state (m, rad, m/s, rad/s); see
        :class:`~shipsim.gnc.contract.GuidanceOutput`."""
        check_finite("PathGuidance.step", x, y, theta, u, v, r)
        out: GuidanceOutput = self._kernel(self.kernel_params, self.state_array[0], float(x), float(y), float(theta),
                                           float(u), float(v), float(r))
        return out

    @property
    def waypoint_index(self) -> int:
        """Index of the waypoint whose leg (or turn into it) is followed."""
        return int(self.segments[int(self.state_array["segment"][0]), SEG_WP])

    @property
    def finished(self) -> bool:
        """True once the ship is inside R_w_final of the last waypoint."""
        return bool(self.state_array["finished"][0])


__all__ = [
    "PATH_STATE_DTYPE",
    "PathGuidance",
    "PathKernelParams",
    "PathParams",
    "TurnCheck",
    "path_step",
    "route_feasibility",
    "smooth_route",
    "turn_growths",
]
