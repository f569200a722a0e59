"""The closed loop: simulator + GNC blocks stepped in order every dt, compiled, fast-time or in chunks.

One 0.1 s step k at time t_k = k dt (the order the node graph reproduces in lockstep, see shipsim.gnc)::

    observe    -> true_k      reported state (LF + first-order wave motion), interface frame
    sensor     -> sensed_k    true_k + GPS/IMU noise (one standard_normal(6) draw per step)
    filter     -> filtered_k  notch + Butterworth cascade, streaming
    guidance   -> theta_d, u_d, waypoint index (waypoint manager + LOS on filtered_k); finished?
    metrics    -> cte_k, we_k on true_k against the leg the metric rules pick
    yaw        -> rudder command        (filtered theta, r, theta_d)
    surge      -> thrust command        (filtered u, v, theta, u_d, leg)
    allocation -> propeller command     (thrust, filtered u)
    advance    -> state at t_{k+1}      (RK4 with actuator saturation and rate limits)

Row k of the time series holds the values of step k (achieved actuators at t_k, commands sent at t_k).  The run
ends when the guidance reports the final waypoint reached (``finished``), at the time limit, when the
integration diverges, when the ship strays far from the path (``out_of_bounds``), or when in shallow water its
under-keel clearance reaches 0 (``grounded``); what was computed stays.  The squat and UKC of each row
(``sinkage_bow_m``, ``sinkage_stern_m``, ``ukc_m``) are those of the LF state at t_k (NaN in deep water).

Seeds: the run seed feeds a ``numpy.random.SeedSequence`` whose two children seed the wave phases and the
sensor noise (:func:`component_seeds`), so changing the noise does not change the sea and vice versa.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, NamedTuple

import numba
import numpy as np
import pandas as pd

from shipsim.environment import Environment
from shipsim.errors import ConfigError, InputError
from shipsim.gnc.monograph.autopilot import Autopilot, AutopilotParams, AutopilotState
from shipsim.gnc.profiles import step_autopilot
from shipsim.gnc.robust import RobustAutopilot, RobustAutopilotParams, RobustAutopilotState
from shipsim.gnc.robust.observer import ShipObserver
from shipsim.gnc.robust.ship_model import ManoeuvringModel
from shipsim.gnc.sensors import GpsImuSensor
from shipsim.identification import identify_manoeuvring
from shipsim.metrics import (
    MetricParams,
    along_track_error,
    limits,
    metric_params,
    metric_progress,
    metric_step,
    path_distance,
    path_frame,
    recovery,
    summarize,
)
from shipsim.results import RunResult
from shipsim.scenario import Scenario
from shipsim.signals import COLUMNS, INTEGER_COLUMNS, nan_rows
from shipsim.simulator import PlantParams, Simulator, advance, observe, squat_state
from shipsim.state import MOTION, NMOTION, Record
from shipsim.status import CODES, RunStatus
from shipsim.vessel import Vessel, load_vessel

HULL_POINTS = 60
"""Points of the hull outline used by the width error (the hull point farthest from the line)."""


def component_seeds(seed: int) -> tuple[int, int]:
    """(wave seed, sensor seed) derived from a run seed through ``numpy.random.SeedSequence`` children."""
    waves, sensor = np.random.SeedSequence(int(seed)).spawn(2)
    return int(waves.generate_state(1, np.uint64)[0] >> np.uint64(1)), int(
        sensor.generate_state(1, np.uint64)[0] >> np.uint64(1)
    )


def build_autopilot(scenario: Scenario, vessel: Vessel, sensor_seed: int) -> Autopilot | RobustAutopilot:
    """The scenario's autopilot: its ``[autopilot] profile`` (``monograph``: the monograph's GNC blocks with the
    scenario's radii, noise switch and overrides; ``robust``: :class:`~shipsim.gnc.robust.RobustAutopilot` set up
    from the vessel's identified manoeuvring model).  The same objects serve the compiled loop (their arrays) and
    the node graph (their ``step`` methods)."""
    ap = scenario.autopilot
    try:
        if ap.profile == "robust":
            from shipsim.environment.current_field import environment_current

            init = scenario.initial
            ce, cn = environment_current(scenario.environment_config(), vessel.draft, np.array([init.x]),
                                         np.array([init.y]), np.array([0.0]))  # a field's: at the start
            return RobustAutopilot.from_settings(
                vessel, pilot_model(scenario, vessel), scenario.waypoint_array(), R_w_final=scenario.R_w_final,
                sensor_noise=scenario.sensor_noise, seed=sensor_seed, dt=scenario.dt,
                end_at_final_line=ap.end_at_final_line, current=(float(ce[0]), float(cn[0])))
        return Autopilot.from_settings(
            vessel, scenario.waypoint_array(), R_w=scenario.R_w, R_w_final=scenario.R_w_final,
            sensor_noise=scenario.sensor_noise, seed=sensor_seed, R_los=ap.R_los, yaw_Kp=ap.yaw_Kp,
            yaw_Kd=ap.yaw_Kd, yaw_Ki=ap.yaw_Ki, surge_phi=ap.surge_phi, surge_F=ap.surge_F,
            wave_filter=ap.wave_filter, lowpass_filter=ap.lowpass_on(scenario.sensor_noise), dt=scenario.dt,
            end_at_final_line=ap.end_at_final_line,
        )
    except ValueError as exc:  # pydantic's ValidationError is a ValueError
        raise ConfigError(f"scenario {scenario.name!r}: autopilot settings: {exc}") from None


def pilot_model(scenario: Scenario, vessel: Vessel | None = None) -> ManoeuvringModel:
    """The ship's identified manoeuvring model where the run sails: in calm water of the scenario's depth, from an
    approach at its route's fastest set speed (:func:`shipsim.identification.identify_manoeuvring`, cached per
    vessel, depth and speed).  The robust autopilot plans with it, the route check and the limit-cycle metric use
    it."""
    v = load_vessel(scenario.vessel) if vessel is None else vessel
    speed = max(float(w.speed) for w in scenario.waypoints)
    return identify_manoeuvring(v, scenario.environment_config().water_depth, round(speed, 2))


def route_warnings(scenario: Scenario) -> list[str]:
    """Warnings about the scenario's route: each waypoint turn sharper than the vessel can sail inside its legs at its
    tightest turning radius (:func:`shipsim.gnc.robust.path.route_feasibility`), naming the waypoint.  In shallow water
    the turning is the ship's in that depth (its shallow-water coefficients, :mod:`shipsim.vessel.shallow`): a
    tanker turns on a much wider circle there, and a route it can sail in deep water may not be."""
    from shipsim.gnc.robust.path import route_feasibility

    vessel = load_vessel(scenario.vessel)
    depth = scenario.environment_config().water_depth
    model = pilot_model(scenario, vessel)
    where = f" (in {depth:g} m of water, h/T {depth / vessel.draft:.2f})" if math.isfinite(depth) else ""
    return [t.message() + where for t in route_feasibility(scenario.waypoint_array(), model) if not t.feasible]


def hull_points(vessel: Vessel) -> np.ndarray:
    """The hull outline the width error uses, float64[HULL_POINTS, 2] body coordinates (forward, port), m."""
    return np.ascontiguousarray(vessel.hull_outline(HULL_POINTS), dtype=np.float64)


@dataclass
class RunBlocks:
    """Everything one run steps: the simulator and the autopilot's blocks (the node graph wraps these)."""

    scenario: Scenario
    seed: int
    vessel: Vessel
    environment: Environment
    simulator: Simulator
    autopilot: Autopilot | RobustAutopilot
    hull: np.ndarray
    """Hull points of the width error, float64[HULL_POINTS, 2], body frame (forward, port), m."""

    @property
    def waypoints(self) -> np.ndarray:
        """Waypoint table float64[n, 3] (x, y, speed), the start point as row 0."""
        return self.autopilot.guidance.waypoints

    @property
    def sensor(self) -> GpsImuSensor:
        """GPS/IMU emulation block."""
        return self.autopilot.sensor

    @property
    def filter(self) -> Any:
        """Navigation block (monograph: wave notch + low-pass; robust: the observer)."""
        return self.autopilot.filter

    @property
    def guidance(self) -> Any:
        """Guidance block (monograph: waypoint manager + LOS; robust: route smoothing + ILOS)."""
        return self.autopilot.guidance

    @property
    def yaw(self) -> Any:
        """Heading control block (monograph: yaw PID; robust: reference model + Nomoto PID)."""
        return self.autopilot.yaw

    @property
    def surge(self) -> Any:
        """Surge control block (monograph: sliding mode; robust: speed PI with feed-forward)."""
        return self.autopilot.surge

    @property
    def allocation(self) -> Any:
        """Thrust allocation block."""
        return self.autopilot.allocation


def build_blocks(scenario: Scenario, seed: int | None = None) -> RunBlocks:
    """The simulator (reset to the scenario's initial state) and the autopilot of one run, seeded from
    ``seed`` (default: the scenario's) through :func:`component_seeds`."""
    run_seed = int(scenario.seed if seed is None else seed)
    if run_seed < 0:
        raise ConfigError(f"seed: must be >= 0, got {run_seed}")
    vessel = load_vessel(scenario.vessel)
    environment = scenario.environment_config()
    wave_seed, sensor_seed = component_seeds(run_seed)
    simulator = Simulator(vessel, environment, dt=scenario.dt, seed=wave_seed, record=False)
    if (why := vessel.propeller.rate_error(scenario.initial.propeller)) is not None:
        raise ConfigError(f"scenario {scenario.name!r}: initial.propeller = {why}")
    simulator.reset(scenario.initial.ship_state())
    return RunBlocks(scenario=scenario, seed=run_seed, vessel=vessel, environment=environment,
                     simulator=simulator, autopilot=build_autopilot(scenario, vessel, sensor_seed),
                     hull=hull_points(vessel))


class LoopSimulator(NamedTuple):
    """The simulator as the closed loop takes it: its parameter records, its live LF state record, the step."""

    plant: PlantParams
    state: Record
    """The :data:`~shipsim.state.STATE_DTYPE` record advanced in place."""
    dt: float
    """Step, s."""


class LoopAutopilot(NamedTuple):
    """The autopilot as the closed loop takes it: its blocks' parameter and state records."""

    params: AutopilotParams | RobustAutopilotParams
    state: AutopilotState | RobustAutopilotState


@numba.njit(cache=True, _nrt=False)  # type: ignore[call-overload]  # numba's option, not in its stubs
def closed_loop(
    k0: int, n: int, n_total: int, hist: np.ndarray, sim: LoopSimulator, autopilot: LoopAutopilot,
    noise: np.ndarray, metrics: MetricParams, scratch: np.ndarray,
) -> tuple[int, int]:
    """Steps ``k0 .. k0+n-1`` of the closed loop (see the module docstring), writing rows of ``hist`` (records
    of :data:`shipsim.signals.ROW_DTYPE`).

    ``sim.state`` is advanced in place; ``noise[i]`` holds the sensor's standard-normal draws of step ``k0 + i``.
    Row ``n_total - 1`` (the time limit) is the last: the state is not advanced past it.  Returns (rows written
    so far, status code: ``CODES.running``, ``finished``, ``out_of_bounds``, ``diverged`` or ``grounded``).
    """
    m = MOTION
    true6 = scratch[0]
    sensed6 = scratch[1]
    filt6 = scratch[2]
    vp = sim.plant.vessel
    ep = sim.plant.environment
    ship = sim.state
    dt = sim.dt
    for i in range(n):
        k = k0 + i
        t = k * dt
        observe(ship, t, vp, ep, true6)
        c = step_autopilot(autopilot.params, autopilot.state, true6, noise[i], sensed6, filt6)
        g = c.guidance
        leg = metric_progress(metrics.waypoints, metrics.R_w, metrics.progress[0], true6[m.x], true6[m.y])
        e = metric_step(metrics.waypoints, metrics.hull, true6[m.x], true6[m.y], true6[m.theta], float(leg))
        row = hist[k]
        row.time = t
        row.x = true6[m.x]
        row.y = true6[m.y]
        row.theta = true6[m.theta]
        row.u = true6[m.u]
        row.v = true6[m.v]
        row.r = true6[m.r]
        row.x_s = sensed6[m.x]
        row.y_s = sensed6[m.y]
        row.theta_s = sensed6[m.theta]
        row.u_s = sensed6[m.u]
        row.v_s = sensed6[m.v]
        row.r_s = sensed6[m.r]
        row.x_f = filt6[m.x]
        row.y_f = filt6[m.y]
        row.theta_f = filt6[m.theta]
        row.u_f = filt6[m.u]
        row.v_f = filt6[m.v]
        row.r_f = filt6[m.r]
        row.theta_d = g.theta_d
        row.u_d = g.u_d
        row.thrust_cmd = c.thrust
        row.rudder_cmd = c.rudder
        row.propeller_cmd = c.propeller
        row.rudder = ship.rudder
        row.propeller = ship.propeller
        row.cte = e.cte
        row.we = e.we
        row.waypoint = g.waypoint_index
        if vp.squat.clearance == vp.squat.clearance:  # shallow water (deep: the rows' NaN stay)
            s_th, c_th = math.sin(ship.theta), math.cos(ship.theta)
            row.sinkage_bow_m, row.sinkage_stern_m, row.ukc_m = squat_state(
                ship.x, ship.y, t, c_th, s_th, ship.u, ship.v, vp, ep)
        row.cte_path = path_distance(metrics.waypoints, true6[m.x], true6[m.y])
        if c.fault:
            return k + 1, CODES.diverged
        if g.finished:
            return k + 1, CODES.finished
        if e.distance_to_final > metrics.bound:
            return k + 1, CODES.out_of_bounds
        if k + 1 >= n_total:
            return k + 1, CODES.running
        code = advance(ship, t, dt, c.rudder, c.propeller, vp, ep)
        if code != CODES.running:
            return k + 1, code
    return k0 + n, CODES.running


_END_MESSAGE = {
    RunStatus.FINISHED: "reached the final waypoint",
    RunStatus.DIVERGED: "the integration produced NaN or infinity, or a speed or the yaw rate left the physical "
                        "bounds; states up to the step before are kept",
    RunStatus.OUT_OF_BOUNDS: "the ship strayed too far from the path",
    RunStatus.GROUNDED: "the ship grounded: the under-keel clearance of the next step would be <= 0; states up to "
                        "the step before are kept",
    RunStatus.STOPPED: "ended by the user",
}


def end_message(status: RunStatus, time_limit_s: float) -> str:
    """Why a run ended with ``status``, in words (the in-process loop's and the node graph's)."""
    return _END_MESSAGE.get(status, f"time limit {time_limit_s:g} s reached")


def out_of_bounds_radius(waypoints: list[tuple[float, float, float]]) -> float:
    """Distance from the final waypoint (m) beyond which a run is stopped as out of bounds:
    twice the farthest waypoint's distance from it, plus 5 km."""
    xl, yl, _ = waypoints[-1]
    return 2.0 * max(math.hypot(x - xl, y - yl) for x, y, _ in waypoints) + 5000.0


class LiveRun:
    """A closed-loop run that advances in chunks (for progress bars, live viewers and pacing).

    ``advance(n)`` runs up to ``n`` compiled steps and returns True once the run has ended;
    ``snapshot()`` is the latest step; ``result()`` what was computed so far.
    """

    def __init__(self, scenario: Scenario, seed: int | None = None) -> None:
        self.scenario = scenario
        self.blocks = build_blocks(scenario, seed)
        self.seed = self.blocks.seed
        self.vessel = self.blocks.vessel
        self.environment = self.blocks.environment
        self.simulator = self.blocks.simulator
        self.autopilot = self.blocks.autopilot
        self.hull = self.blocks.hull
        self.n_max = scenario.max_rows
        self._hist = nan_rows(self.n_max)
        self._scratch = np.empty((3, NMOTION))  # the loop's true, sensed and filtered motion vectors
        self._k = 0
        self._status = RunStatus.RUNNING
        self._message = ""
        self._metrics = metric_params(self.autopilot.guidance.waypoints, self.hull,
                                      out_of_bounds_radius(scenario.waypoint_array()), scenario.R_w)

    @property
    def status(self) -> RunStatus:
        """RUNNING until the run ends."""
        return self._status

    @property
    def steps(self) -> int:
        """Steps computed so far."""
        return self._k

    @property
    def done(self) -> bool:
        """True once the run has ended."""
        return self._status is not RunStatus.RUNNING

    @property
    def progress(self) -> float:
        """Rough progress in [0, 1]: simulated time over the time limit (1 when ended)."""
        return 1.0 if self.done else self._k / self.n_max

    def advance(self, n_steps: int) -> bool:
        """Run up to ``n_steps`` steps; True when the run has ended (finished, time limit, diverged, ...)."""
        if self.done:
            return True
        m = min(int(n_steps), self.n_max - self._k)
        if m <= 0:
            return self.done
        noise = self.autopilot.sensor.rng.standard_normal((m, NMOTION))
        sim = LoopSimulator(self.simulator.params, self.simulator.lf_record, self.scenario.dt)
        ap = LoopAutopilot(self.autopilot.kernel_params(), self.autopilot.kernel_state())
        k, code = closed_loop(self._k, m, self.n_max, self._hist, sim, ap, noise, self._metrics, self._scratch)
        advanced = int(k) - self._k  # state advances once per row, except after the row that ends the run
        self._k = int(k)
        status = RunStatus.from_code(code)
        nav = self.autopilot.filter
        if status is RunStatus.DIVERGED and isinstance(nav, ShipObserver) and nav.diverged:
            self._end(status, "the observer diverged: its position estimate left the GPS fixes (innovation above "
                              f"{nav.params.divergence_gate_m:g} m for {nav.params.divergence_steps} steps) or became "
                              "non-finite")
        elif status is not RunStatus.RUNNING:
            self._end(status, _END_MESSAGE[status])
        elif self._k >= self.n_max:
            self._end(RunStatus.TIME_LIMIT, end_message(RunStatus.TIME_LIMIT, self.scenario.time_limit_s))
        self.simulator.advanced_externally(
            advanced - 1 if self.done else advanced,
            status if status in (RunStatus.DIVERGED, RunStatus.GROUNDED) else RunStatus.RUNNING,
        )
        return self.done

    def run(self, progress: Callable[[float], None] | None = None, chunk_s: float = 60.0) -> RunResult:
        """Advance to the end (in chunks of ``chunk_s`` simulated seconds when reporting progress)."""
        chunk = self.n_max if progress is None else max(1, int(chunk_s / self.scenario.dt))
        while not self.advance(chunk):
            if progress is not None:
                progress(self.progress)
        if progress is not None:
            progress(1.0)
        return self.result()

    def stop(self, message: str = "ended by the user") -> None:
        """End the run now with status ``stopped`` (no-op once ended)."""
        if not self.done:
            self._end(RunStatus.STOPPED, message)

    def _end(self, status: RunStatus, message: str) -> None:
        self._status = status
        self._message = message

    def snapshot(self) -> dict[str, Any]:
        """The latest step: time, true pose and velocities, actuators, next waypoint, cte, status."""
        if self._k == 0:
            s = self.simulator.state
            out: dict[str, Any] = {"time": s.time, "x": s.x, "y": s.y, "theta": s.theta, "u": s.u, "v": s.v,
                                   "r": s.r, "rudder": s.rudder, "propeller": s.propeller, "waypoint": 1,
                                   "cte": 0.0}
        else:
            row = self._hist[self._k - 1]
            out = {name: float(row[name]) for name in ("time", "x", "y", "theta", "u", "v", "r", "rudder",
                                                       "propeller", "cte", "we", "theta_d", "u_d",
                                                       "rudder_cmd", "propeller_cmd")}
            out["waypoint"] = int(row["waypoint"])
        out["status"] = self._status.value
        out["step"] = self._k
        return out

    def timeseries(self) -> pd.DataFrame:
        """The rows computed so far as a DataFrame (columns :data:`shipsim.signals.COLUMNS`)."""
        return timeseries_frame(self._hist[: self._k])

    def result(self) -> RunResult:
        """What was computed so far, with metrics over those rows."""
        ts = self.timeseries()
        metrics = run_metrics(ts, self.scenario, self.vessel.beam, finished=self._status is RunStatus.FINISHED)
        return RunResult(scenario=self.scenario, seed=self.seed, status=self._status, metrics=metrics,
                         timeseries=ts, message=self._message, warnings=list(self.simulator.warnings))


def timeseries_frame(rows: np.ndarray) -> pd.DataFrame:
    """A time series DataFrame (columns :data:`shipsim.signals.COLUMNS`, integer columns as int64) from history
    rows (records of :data:`shipsim.signals.ROW_DTYPE`); the rows are copied."""
    flat = np.ascontiguousarray(rows).view(np.float64).reshape(len(rows), len(COLUMNS))  # every field is float64
    df = pd.DataFrame(flat.copy(), columns=list(COLUMNS))
    for col in INTEGER_COLUMNS:
        df[col] = df[col].astype(np.int64)
    return df


def run_metrics(ts: pd.DataFrame, scenario: Scenario, beam: float, finished: bool) -> dict[str, Any]:
    """A run's metrics from its time series (columns :data:`shipsim.signals.COLUMNS`): mean/max |cte| and |we| (m),
    the along-track error at the end (m), ``reached_final`` = the guidance finished (it shuts the run down, as
    in the monograph), ``finish_time_s``, ``success`` (eq. 5.1-5.2), steps and simulated time.  The in-process
    loop and the node graph both compute their metrics here."""
    n = len(ts)
    last_t = float(ts["time"].iat[-1]) if n else None
    ate = along_track_error(float(ts["x"].iat[-1]), float(ts["y"].iat[-1]), scenario.waypoint_array()) if n else (
        math.nan)
    metrics = summarize(ts["cte"].to_numpy(), ts["we"].to_numpy(), ate=ate, R_w_final=scenario.R_w_final,
                        beam=beam, finish_time_s=last_t)
    metrics["reached_final"] = finished
    metrics["finish_time_s"] = last_t if (finished and n) else None
    metrics["success"] = bool(finished and metrics["cte_mean"] < 0.5 * beam)
    path = ts["cte_path"].to_numpy() if "cte_path" in ts else np.full(n, math.nan)
    metrics["cte_path_mean"] = float(np.mean(path)) if n else math.nan
    metrics["cte_path_max"] = float(np.max(path)) if n else math.nan
    rudder = ts["rudder"].to_numpy()
    metrics["rudder_rate_mean_deg_s"] = (float(np.degrees(np.mean(np.abs(np.diff(rudder)))) / scenario.dt)
                                         if n > 1 else math.nan)
    metrics["along_track_error"] = metrics.pop("ate")
    metrics["steps"] = n
    metrics["sim_time_s"] = last_t or 0.0
    metrics["ukc_min_m"] = ukc_min(ts)
    metrics["success_path"] = bool(finished and metrics["cte_path_mean"] < 0.5 * beam)
    metrics.update(pilot_figures(ts, scenario))
    return metrics


def pilot_figures(ts: pd.DataFrame, scenario: Scenario) -> dict[str, Any]:
    """The pilot's figures of a run (issue 19), from its time series: how it returned to its path
    (:func:`shipsim.metrics.recovery`: ``settle_distance_m``, ``overshoot_m``, ``cte_path_settled_mean_m``) and
    whether it kept its limits (:func:`shipsim.metrics.limits`: ``rudder_at_limit_max_s`` and ``limit_cycle``
    against the ship's Nomoto time constant at its set speed in the run's depth, ``speed_ratio_max`` and
    ``overspeed`` of the surge through the water against the leg's set speed after the first minute)."""
    vessel = load_vessel(scenario.vessel)
    wp = np.asarray(scenario.waypoint_array(), dtype=np.float64)
    n = len(ts)
    if n == 0:
        return {"settle_distance_m": None, "overshoot_m": None, "cte_path_settled_mean_m": None,
                "rudder_at_limit_max_s": 0.0, "limit_cycle": False, "speed_ratio_max": None, "overspeed": False}
    chainage, offset = path_frame(wp, ts["x"].to_numpy(), ts["y"].to_numpy())
    out: dict[str, Any] = recovery(chainage, offset, vessel.beam)
    set_speed = wp[np.clip(ts["waypoint"].to_numpy(np.int64), 1, len(wp) - 1), 2]
    try:
        model = pilot_model(scenario, vessel)
    except InputError:  # too fast for the depth (it grounds in the identification): its deep-water model
        model = identify_manoeuvring(vessel)
    nomoto_T = model.T(float(np.mean(wp[1:, 2])))
    from shipsim.environment.current_field import environment_current

    theta = ts["theta"].to_numpy()
    env = scenario.environment_config()
    if env.current_field is None:
        cur = env.current
        surge_water = ts["u"].to_numpy() - cur.speed * np.cos(cur.direction - theta)  # surge through the water
    else:  # the field's current along the track
        ce, cn = environment_current(env, vessel.draft, ts["x"].to_numpy(), ts["y"].to_numpy(), ts["time"].to_numpy())
        surge_water = ts["u"].to_numpy() - (ce * np.cos(theta) + cn * np.sin(theta))
    out.update(limits(ts["time"].to_numpy(), ts["rudder"].to_numpy(), surge_water, set_speed,
                      vessel.rudder.max_angle, nomoto_T, ended=True))
    return out


def ukc_min(ts: pd.DataFrame) -> float | None:
    """The smallest under-keel clearance of a time series, m (None in deep water or without the column)."""
    if "ukc_m" not in ts.columns:
        return None
    v = ts["ukc_m"].to_numpy(np.float64)
    v = v[np.isfinite(v)]
    return float(v.min()) if v.size else None


def run_scenario(
    scenario: Scenario, seed: int | None = None, progress: Callable[[float], None] | None = None
) -> RunResult:
    """Run ``scenario`` to its end in-process (fast-time) and return its result."""
    return LiveRun(scenario, seed=seed).run(progress=progress)


def run_seeds(scenario: Scenario, runs: int, seed: int | None = None) -> list[int]:
    """Seeds of repeated runs of one scenario: the first run's seed (the scenario's unless given), then +1, +2, ..."""
    first = scenario.seed if seed is None else int(seed)
    return [first + i for i in range(runs)]


def run_many(scenario: Scenario, runs: int = 1, seed: int | None = None, progress: bool = False) -> list[RunResult]:
    """Run ``scenario`` ``runs`` times with seeds ``seed, seed+1, ...`` (:func:`run_seeds`); a progress bar on
    stderr if asked (``shipsim run --runs``, ``shipsim cases``; a channel study is :mod:`shipsim.studies`)."""
    seeds = run_seeds(scenario, runs, seed)
    if not progress:
        return [run_scenario(scenario, seed=s) for s in seeds]
    from rich.progress import BarColumn, Progress, TaskID, TextColumn, TimeElapsedColumn

    results: list[RunResult] = []
    with Progress(
        TextColumn("[bold]{task.description}"), BarColumn(), TextColumn("{task.percentage:>5.1f}%"),
        TimeElapsedColumn(), transient=True,
    ) as bar:
        for i, s in enumerate(seeds):
            task = bar.add_task(f"{scenario.name} run {i + 1}/{len(seeds)}", total=1.0)

            def report(fraction: float, task: TaskID = task) -> None:
                bar.update(task, completed=fraction)

            results.append(run_scenario(scenario, seed=s, progress=report))
            bar.update(task, completed=1.0)
    return results


__all__ = [
    "LiveRun",
    "LoopAutopilot",
    "LoopSimulator",
    "RunBlocks",
    "RunResult",
    "RunStatus",
    "build_autopilot",
    "build_blocks",
    "closed_loop",
    "component_seeds",
    "end_message",
    "hull_points",
    "route_warnings",
    "run_many",
    "run_metrics",
    "run_scenario",
    "run_seeds",
    "timeseries_frame",
]
