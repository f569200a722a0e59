"""Standard manoeuvres (turning circle, initial turning, zigzag, stopping) and the IMO MSC.137(76) criteria.

Definitions (IMO MSC.137(76) section 4.2 and MSC/Circ.1053): distances of the MIDSHIP point; approach in steady
straight motion at the test speed with the propeller at self-propulsion; *advance* = travel along the original
course from the rudder order to a 90 deg heading change; *transfer* = lateral travel at 90 deg; *tactical diameter*
= lateral travel at 180 deg; *initial turning* = distance travelled (along the track) by the time the heading has
changed 10 deg with 10 deg rudder; *zigzag overshoot* = the heading excursion beyond the switch heading after each
rudder reversal; *track reach* = distance along the track from the full-astern order until the ship is dead in the
water (surge speed through the water reaches zero).

Angles at this edge are in degrees; rudder signs follow the interface (positive turns to PORT).  All runs use the
low-frequency state of :class:`shipsim.simulator.Simulator` through the compiled kernels.
"""

from __future__ import annotations

import copy
import math
import warnings
from dataclasses import asdict, dataclass, field, fields
from typing import Literal

import numba
import numpy as np

from shipsim.conventions import wrap_pi
from shipsim.environment import Environment, load_environment
from shipsim.environment.params import EnvironmentParams
from shipsim.errors import InputError
from shipsim.simulator import Simulator, advance, copy_state, squat_series
from shipsim.state import STATE_FIELDS, Record, ShipState
from shipsim.status import CODES, RunStatus
from shipsim.vessel.config import Vessel
from shipsim.vessel.params import VesselParams
from shipsim.vessel.shallow import ConfinedWaterWarning, shallow_water_vessel, validity_warnings

Side = Literal["port", "starboard"]


@dataclass(frozen=True)
class Track:
    """A manoeuvre's time series (LF state, midship point), SI units."""

    time: np.ndarray
    """s"""
    x: np.ndarray
    """midship east, m"""
    y: np.ndarray
    """midship north, m"""
    theta: np.ndarray
    """yaw from east CCW, rad (unwrapped)"""
    u: np.ndarray
    """surge, m/s"""
    rudder: np.ndarray
    """achieved rudder, rad (positive to port)"""
    propeller: np.ndarray
    """achieved propeller, rev/s"""


def _figures(result: object) -> dict[str, object]:
    """A result dataclass as a JSON-ready dict of its figures: every field but the ``track`` time series."""
    return {f.name: copy.deepcopy(getattr(result, f.name)) for f in fields(result)  # type: ignore[arg-type]
            if f.name != "track"}


@dataclass(frozen=True)
class TurningResult:
    vessel: str
    rudder_deg: float
    approach_speed_m_s: float
    propeller_rev_s: float
    advance_m: float
    transfer_m: float
    tactical_diameter_m: float
    advance_L: float
    transfer_L: float
    tactical_diameter_L: float
    time_to_90_s: float
    time_to_180_s: float
    final_speed_ratio: float
    status: str
    track: Track = field(repr=False)
    water_depth_m: float = math.inf
    """Water depth the manoeuvre was sailed in, m (inf: deep water)."""
    ukc_min_m: float = math.nan
    """Smallest under-keel clearance over the manoeuvre, m (NaN in deep water)."""
    warnings: list[str] = field(default_factory=list)
    """Where the ship, depth or speed leave the shallow-water and squat methods' ranges."""

    def to_dict(self) -> dict[str, object]:
        """JSON-ready figures (no time series)."""
        return _figures(self)


@dataclass(frozen=True)
class InitialTurningResult:
    vessel: str
    rudder_deg: float
    approach_speed_m_s: float
    distance_to_10deg_m: float
    distance_to_10deg_L: float
    time_to_10deg_s: float

    def to_dict(self) -> dict[str, object]:
        return asdict(self)


@dataclass(frozen=True)
class ZigzagResult:
    vessel: str
    angle_deg: float
    heading_deg: float
    first: Side
    approach_speed_m_s: float
    L_over_V_s: float
    overshoot_deg: list[float]
    overshoot_time_s: list[float]
    status: str
    track: Track = field(repr=False)
    water_depth_m: float = math.inf
    """Water depth the manoeuvre was sailed in, m (inf: deep water)."""
    ukc_min_m: float = math.nan
    """Smallest under-keel clearance over the manoeuvre, m (NaN in deep water)."""
    warnings: list[str] = field(default_factory=list)
    """Where the ship, depth or speed leave the shallow-water and squat methods' ranges."""

    @property
    def first_overshoot_deg(self) -> float:
        return self.overshoot_deg[0] if self.overshoot_deg else math.nan

    @property
    def second_overshoot_deg(self) -> float:
        return self.overshoot_deg[1] if len(self.overshoot_deg) > 1 else math.nan

    def to_dict(self) -> dict[str, object]:
        """JSON-ready figures (no time series), with the first and second overshoots by name."""
        d = _figures(self)
        d["first_overshoot_deg"] = self.first_overshoot_deg
        d["second_overshoot_deg"] = self.second_overshoot_deg
        return d


@dataclass(frozen=True)
class StoppingResult:
    vessel: str
    approach_speed_m_s: float
    astern_rev_s: float
    track_reach_m: float
    track_reach_L: float
    head_reach_m: float
    head_reach_L: float
    lateral_deviation_m: float
    time_to_stop_s: float
    status: str
    track: Track = field(repr=False)
    water_depth_m: float = math.inf
    """Water depth the manoeuvre was sailed in, m (inf: deep water)."""
    ukc_min_m: float = math.nan
    """Smallest under-keel clearance over the manoeuvre, m (NaN in deep water)."""
    warnings: list[str] = field(default_factory=list)
    """Where the ship, depth or speed leave the shallow-water and squat methods' ranges."""

    def to_dict(self) -> dict[str, object]:
        """JSON-ready figures (no time series)."""
        return _figures(self)


def _approach(vessel: Vessel, speed: float | None, environment: Environment | None = None) -> tuple[float, float]:
    """(approach speed m/s, self-propulsion rev/s) at that speed in the environment's water depth."""
    u0 = vessel.service_speed if speed is None else float(speed)
    if not (math.isfinite(u0) and 0.0 < u0 <= 30.0):
        raise InputError(f"approach speed must be in (0, 30] m/s, got {speed!r}")
    if environment is not None and environment.is_shallow:
        if not environment.water_depth > vessel.draft:
            raise InputError(f"water_depth = {environment.water_depth:g} m must be above the vessel's draught "
                             f"{vessel.draft:g} m")
        n = shallow_water_vessel(vessel, environment.water_depth).self_propulsion_rev_s(u0)
    else:
        n = vessel.self_propulsion_rev_s(u0)
    if n > vessel.propeller.max_rev_s:
        raise InputError(
            f"approach speed {u0:.2f} m/s needs {n:.3f} rev/s, above the vessel's propeller.max_rev_s "
            f"{vessel.propeller.max_rev_s}"
        )
    return u0, n


def _env(environment: Environment | str | None, depth: float | None = None) -> Environment:
    if environment is None:
        env = load_environment("calm")
    elif isinstance(environment, str):
        env = load_environment(environment)
    else:
        env = environment
    return with_depth(env, depth)


def with_depth(environment: Environment, depth: float | None) -> Environment:
    """``environment`` with its water depth set to ``depth`` (m; None: unchanged), validated."""
    if depth is None:
        return environment
    from shipsim.environment import environment_from_dict

    d = float(depth)
    if not (math.isfinite(d) and d > 0.0):
        raise InputError(f"depth must be a finite water depth > 0 m, got {depth!r}")
    return environment_from_dict({**environment.model_dump(mode="json"), "water_depth": d}, "--depth")


def _simulator(vessel: Vessel, env: Environment, dt: float, seed: int) -> Simulator:
    """The manoeuvre's simulator; its range warnings are not raised, a result carries them (``warnings``)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConfinedWaterWarning)
        return Simulator(vessel, env, dt=dt, seed=seed, record=False)


def _confined(sim: Simulator, lf: np.ndarray, u0: float) -> dict[str, object]:
    """The shallow-water figures of a manoeuvre: its depth, smallest UKC over the LF records and the warnings."""
    env = sim.environment
    if not env.is_shallow:
        return {}
    n = lf.shape[0]
    bow, stern, ukc = np.empty(n), np.empty(n), np.empty(n)
    good = lf[np.isfinite(lf["x"])]
    k = good.shape[0]
    squat_series(good, 0.0, sim.dt, sim.params.vessel, sim.params.environment, bow[:k], stern[:k], ukc[:k])
    found = sim.warnings + validity_warnings(sim.vessel, env.water_depth, u0, env.channel_area,
                                             env.channel_surface_width)
    return {"water_depth_m": env.water_depth, "ukc_min_m": float(np.min(ukc[: good.shape[0]])),
            "warnings": list(dict.fromkeys(found))}


def _run_constant(sim: Simulator, rudder: float, prop: float, duration: float) -> tuple[np.ndarray, RunStatus]:
    """Constant commands for ``duration`` s; the LF records and how it ended (finished, or diverged)."""
    n = max(1, round(duration / sim.dt))
    lf, _ = sim.run(np.full(n, rudder), np.full(n, prop))
    return lf, _ended(sim.status)


def _ended(status: RunStatus) -> RunStatus:
    """A manoeuvre's status: ``finished`` unless the simulator diverged."""
    return RunStatus.FINISHED if status is RunStatus.RUNNING else status


def _track(lf: np.ndarray, dt: float, x_g: float) -> Track:
    """The midship track of LF records (:data:`~shipsim.state.STATE_DTYPE`), NaN rows dropped."""
    lf = lf[np.isfinite(lf["x"])]
    theta = np.unwrap(lf["theta"])
    return Track(
        time=np.arange(lf.shape[0]) * dt,
        x=lf["x"] - x_g * np.cos(theta),
        y=lf["y"] - x_g * np.sin(theta),
        theta=theta,
        u=lf["u"].copy(),
        rudder=lf["rudder"].copy(),
        propeller=lf["propeller"].copy(),
    )


def _crossing(values: np.ndarray, level: float) -> float:
    """Fractional index where ``values`` (increasing on the whole) first reaches ``level``; nan if never."""
    idx = np.nonzero(values >= level)[0]
    if idx.size == 0:
        return math.nan
    i = int(idx[0])
    if i == 0:
        return 0.0
    v0, v1 = float(values[i - 1]), float(values[i])
    return (i - 1) + (level - v0) / (v1 - v0)


def _interp(a: np.ndarray, fi: float) -> float:
    if not math.isfinite(fi):
        return math.nan
    i = min(int(fi), a.size - 2)
    f = fi - i
    return float(a[i] * (1.0 - f) + a[i + 1] * f)


def turning_circle(
    vessel: Vessel, rudder_deg: float = 35.0, *, environment: Environment | str | None = None,
    speed: float | None = None, dt: float = 0.1, seed: int = 0, duration: float | None = None,
    depth: float | None = None,
) -> TurningResult:
    """Turning circle with ``rudder_deg`` (positive to port) from a steady approach at ``speed`` (default service).

    The rudder is ordered at t = 0 and moves at the vessel's rate limit.  ``depth`` (m) overrides the
    environment's water depth; in shallow water the approach is at the self-propulsion point of that depth.
    """
    if not math.isfinite(rudder_deg) or rudder_deg == 0.0 or abs(rudder_deg) > vessel.rudder.max_angle_deg:
        raise InputError(f"rudder_deg must be non-zero and within +-{vessel.rudder.max_angle_deg}, got {rudder_deg}")
    env = _env(environment, depth)
    u0, n = _approach(vessel, speed, env)
    sim = _simulator(vessel, env, dt, seed)
    sim.reset(ShipState(u=u0, propeller=n))
    dur = duration if duration is not None else 30.0 * vessel.L_pp / u0  # ~1.5 turns of a full-form ship
    lf, status = _run_constant(sim, math.radians(rudder_deg), n, dur)
    tr = _track(lf, dt, vessel.x_G)
    sgn = 1.0 if rudder_deg > 0 else -1.0
    change = sgn * (tr.theta - tr.theta[0])
    # track axes: along the original course and to the side of the turn
    c0, s0 = math.cos(tr.theta[0]), math.sin(tr.theta[0])
    along = (tr.x - tr.x[0]) * c0 + (tr.y - tr.y[0]) * s0
    side = sgn * (-(tr.x - tr.x[0]) * s0 + (tr.y - tr.y[0]) * c0)
    i90 = _crossing(change, math.pi / 2)
    i180 = _crossing(change, math.pi)
    L = vessel.L_pp
    adv, trf, td = _interp(along, i90), _interp(side, i90), _interp(side, i180)
    return TurningResult(
        vessel=vessel.name, rudder_deg=float(rudder_deg), approach_speed_m_s=u0, propeller_rev_s=n,
        advance_m=adv, transfer_m=trf, tactical_diameter_m=td,
        advance_L=adv / L, transfer_L=trf / L, tactical_diameter_L=td / L,
        time_to_90_s=i90 * dt, time_to_180_s=i180 * dt,
        final_speed_ratio=float(tr.u[-1] / u0), status=status.value, track=tr, **_confined(sim, lf, u0),  # type: ignore[arg-type]
    )


def initial_turning(
    vessel: Vessel, rudder_deg: float = 10.0, *, environment: Environment | str | None = None,
    speed: float | None = None, dt: float = 0.1, seed: int = 0, depth: float | None = None,
) -> InitialTurningResult:
    """IMO initial turning ability: track distance when the heading has changed 10 deg with 10 deg rudder."""
    env = _env(environment, depth)
    u0, n = _approach(vessel, speed, env)
    sim = _simulator(vessel, env, dt, seed)
    sim.reset(ShipState(u=u0, propeller=n))
    lf, _ = _run_constant(sim, math.radians(rudder_deg), n, 20.0 * vessel.L_pp / u0)
    tr = _track(lf, dt, vessel.x_G)
    change = math.copysign(1.0, rudder_deg) * (tr.theta - tr.theta[0])
    path = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(tr.x), np.diff(tr.y)))])
    i10 = _crossing(change, math.radians(10.0))
    dist = _interp(path, i10)
    return InitialTurningResult(
        vessel=vessel.name, rudder_deg=float(rudder_deg), approach_speed_m_s=u0,
        distance_to_10deg_m=dist, distance_to_10deg_L=dist / vessel.L_pp, time_to_10deg_s=i10 * dt,
    )


@numba.njit(cache=True)
def _zigzag_loop(
    state: Record, dt: float, angle: float, switch: float, sign0: float, prop: float, n_switch: int,
    vp: VesselParams, ep: EnvironmentParams, out: np.ndarray,
) -> tuple[int, int]:
    """Zigzag: rudder sign*angle until the heading change reaches sign*switch, then reverse; LF records into out."""
    n_max = out.shape[0] - 1
    copy_state(state, out[0])
    th0 = state.theta
    prev = th0
    change = 0.0
    sign = sign0
    switches = 0
    for i in range(n_max):
        code = advance(state, i * dt, dt, sign * angle, prop, vp, ep)
        if code != CODES.running:
            return i, code
        change += wrap_pi(state.theta - prev)
        prev = state.theta
        copy_state(state, out[i + 1])
        if sign * change >= switch:
            sign = -sign
            switches += 1
            if switches > n_switch:
                return i + 1, CODES.finished
    return n_max, CODES.finished


def zigzag_overshoots(
    change_deg: np.ndarray, heading_deg: float, first_sign: float, n: int = 4
) -> tuple[list[float], list[int]]:
    """Overshoot angles (deg) of a zigzag record and the sample index of each peak.

    ``change_deg``: heading change from the approach heading, deg, positive counterclockwise (to port);
    ``first_sign``: +1 if the first rudder order was to port, -1 to starboard.  Overshoot k is the excursion
    beyond the switch heading +-``heading_deg`` after the k-th reversal, up to the heading's turning point.
    """
    overshoots: list[float] = []
    index: list[int] = []
    sign = first_sign
    i = 0
    n_pts = change_deg.size
    while i < n_pts and len(overshoots) < n:
        hit = np.nonzero(sign * change_deg[i:] >= heading_deg)[0]
        if hit.size == 0:
            break
        k = i + int(hit[0])  # the reversal order; the heading keeps going until its turning point
        while k + 1 < n_pts and sign * change_deg[k + 1] >= sign * change_deg[k]:
            k += 1
        if k + 1 >= n_pts:
            break
        overshoots.append(float(sign * change_deg[k] - heading_deg))
        index.append(k)
        sign = -sign
        i = k
    return overshoots, index


def zigzag(
    vessel: Vessel, angle_deg: float = 10.0, heading_deg: float | None = None, *, first: Side = "starboard",
    environment: Environment | str | None = None, speed: float | None = None, dt: float = 0.1, seed: int = 0,
    n_overshoots: int = 4, depth: float | None = None,
) -> ZigzagResult:
    """Zigzag angle/heading (e.g. 10/10): rudder to ``first`` side, reversed at each +-heading change."""
    if not (math.isfinite(angle_deg) and 0.0 < angle_deg <= vessel.rudder.max_angle_deg):
        raise InputError(f"angle_deg must be in (0, {vessel.rudder.max_angle_deg}], got {angle_deg}")
    if first not in ("port", "starboard"):
        raise InputError(f"first must be 'port' or 'starboard', got {first!r}")
    hd = float(angle_deg) if heading_deg is None else float(heading_deg)
    if not (math.isfinite(hd) and 0.0 < hd <= 90.0):
        raise InputError(f"heading_deg must be in (0, 90], got {heading_deg}")
    env = _env(environment, depth)
    u0, n = _approach(vessel, speed, env)
    sim = _simulator(vessel, env, dt, seed)
    sim.reset(ShipState(u=u0, propeller=n))
    n_steps = round((40.0 + 30.0 * n_overshoots) * vessel.L_pp / u0 / dt)
    out = np.full((n_steps + 1, len(STATE_FIELDS)), np.nan).view(sim.lf_record.dtype)[:, 0]
    state = sim.lf_state.to_record()[0]
    sign0 = 1.0 if first == "port" else -1.0
    done, code = _zigzag_loop(state, dt, math.radians(angle_deg), math.radians(hd), sign0, n, n_overshoots,
                              sim.params.vessel, sim.params.environment, out)
    tr = _track(out[: done + 1], dt, vessel.x_G)
    overshoots, idx = zigzag_overshoots(np.degrees(tr.theta - tr.theta[0]), hd, sign0, n_overshoots)
    times = [float(tr.time[i]) for i in idx]
    return ZigzagResult(
        vessel=vessel.name, angle_deg=float(angle_deg), heading_deg=hd, first=first, approach_speed_m_s=u0,
        L_over_V_s=vessel.L_pp / u0, overshoot_deg=overshoots, overshoot_time_s=times,
        status=RunStatus.from_code(code).value, track=tr,
        **_confined(sim, out[: done + 1], u0),  # type: ignore[arg-type]
    )


def stopping(
    vessel: Vessel, *, environment: Environment | str | None = None, speed: float | None = None, dt: float = 0.1,
    seed: int = 0, astern_rev_s: float | None = None, depth: float | None = None,
) -> StoppingResult:
    """Crash stop: full astern (``propeller.min_rev_s`` unless given) at t = 0, rudder amidships."""
    env = _env(environment, depth)
    u0, n = _approach(vessel, speed, env)
    n_ast = vessel.propeller.min_rev_s if astern_rev_s is None else float(astern_rev_s)
    if not (math.isfinite(n_ast) and n_ast < 0.0):
        raise InputError(f"astern_rev_s must be negative, got {astern_rev_s!r}")
    sim = _simulator(vessel, env, dt, seed)
    sim.reset(ShipState(u=u0, propeller=n))
    lf, status = _run_constant(sim, 0.0, n_ast, 200.0 * vessel.L_pp / u0)
    tr = _track(lf, dt, vessel.x_G)
    i_stop = _crossing(-tr.u, 0.0)
    path = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(tr.x), np.diff(tr.y)))])
    c0, s0 = math.cos(tr.theta[0]), math.sin(tr.theta[0])
    along = (tr.x - tr.x[0]) * c0 + (tr.y - tr.y[0]) * s0
    lateral = -(tr.x - tr.x[0]) * s0 + (tr.y - tr.y[0]) * c0
    reach = _interp(path, i_stop)
    head = _interp(along, i_stop)
    L = vessel.L_pp
    return StoppingResult(
        vessel=vessel.name, approach_speed_m_s=u0, astern_rev_s=n_ast,
        track_reach_m=reach, track_reach_L=reach / L, head_reach_m=head, head_reach_L=head / L,
        lateral_deviation_m=_interp(lateral, i_stop), time_to_stop_s=i_stop * dt, status=status.value, track=tr,
        **_confined(sim, lf, u0),  # type: ignore[arg-type]
    )


# ---------------------------------------------------------------- IMO MSC.137(76) criteria
@dataclass(frozen=True)
class Criterion:
    """One IMO criterion: the measured value, its limit (value must be <= limit) and the verdict."""

    name: str
    value: float
    limit: float
    unit: str

    @property
    def passed(self) -> bool:
        return bool(math.isfinite(self.value) and self.value <= self.limit)

    def to_dict(self) -> dict[str, object]:
        return {"name": self.name, "value": self.value, "limit": self.limit, "unit": self.unit,
                "passed": self.passed}


@dataclass(frozen=True)
class ImoLimits:
    """The IMO MSC.137(76) limits (a value passes when it is <= its limit); the 10/10 zigzag's depend on L/V
    (:func:`zigzag_10_limits`)."""

    advance_L: float = 4.5
    """Turning: advance, ship lengths (5.3.1)."""
    tactical_diameter_L: float = 5.0
    """Turning: tactical diameter, ship lengths (5.3.1)."""
    initial_turning_L: float = 2.5
    """Initial turning: track to a 10 deg heading change with 10 deg rudder, ship lengths (5.3.2)."""
    zigzag_20_first_deg: float = 25.0
    """20/20 zigzag: first overshoot, deg (5.3.3.3)."""
    stopping_track_reach_L: float = 15.0
    """Full astern stopping: track reach, ship lengths (5.3.4)."""


IMO = ImoLimits()
"""The limits :func:`imo_criteria` applies (the CLI prints these, never its own numbers)."""


def zigzag_10_limits(L_over_V: float) -> tuple[float, float]:
    """IMO MSC.137(76) 5.3.3.1: (first, second) overshoot limits of the 10/10 zigzag, deg, for L/V in s."""
    if L_over_V < 10.0:
        return 10.0, 25.0
    if L_over_V < 30.0:
        return 5.0 + 0.5 * L_over_V, 17.5 + 0.75 * L_over_V
    return 20.0, 40.0


def imo_criteria(vessel: Vessel, *, speed: float | None = None, dt: float = 0.1) -> list[Criterion]:
    """Evaluate every IMO MSC.137(76) criterion in calm deep water at ``speed`` (default service speed).

    Turning and zigzags are run to port and starboard; the worse side is reported.
    """
    turns = [turning_circle(vessel, s * vessel.rudder.max_angle_deg, speed=speed, dt=dt) for s in (1.0, -1.0)]
    init = [initial_turning(vessel, s * 10.0, speed=speed, dt=dt) for s in (1.0, -1.0)]
    z10 = [zigzag(vessel, 10.0, first=f, speed=speed, dt=dt) for f in ("starboard", "port")]
    z20 = [zigzag(vessel, 20.0, first=f, speed=speed, dt=dt) for f in ("starboard", "port")]
    stop = stopping(vessel, speed=speed, dt=dt)
    lim1, lim2 = zigzag_10_limits(z10[0].L_over_V_s)
    return [
        Criterion("turning: advance", max(t.advance_L for t in turns), IMO.advance_L, "L"),
        Criterion("turning: tactical diameter", max(t.tactical_diameter_L for t in turns), IMO.tactical_diameter_L,
                  "L"),
        Criterion("initial turning: track to 10 deg", max(i.distance_to_10deg_L for i in init),
                  IMO.initial_turning_L, "L"),
        Criterion("zigzag 10/10: first overshoot", max(z.first_overshoot_deg for z in z10), lim1, "deg"),
        Criterion("zigzag 10/10: second overshoot", max(z.second_overshoot_deg for z in z10), lim2, "deg"),
        Criterion("zigzag 20/20: first overshoot", max(z.first_overshoot_deg for z in z20), IMO.zigzag_20_first_deg,
                  "deg"),
        Criterion("stopping: track reach (full astern)", stop.track_reach_L, IMO.stopping_track_reach_L, "L"),
    ]
