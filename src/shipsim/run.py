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
integration diverges, or when the ship strays far from the path (``out_of_bounds``); what was computed stays.

Seeds: the run seed feeds a ``numpy.random.SeedSequence`` whose two children seed the wave phases and the
sensor noise (:func:`component_seeds`), so changing the noise does not change the sea and vice versa.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numba
import numpy as np
import pandas as pd

from shipsim.environment import Environment, load_environment
from shipsim.errors import ConfigError
from shipsim.gnc.autopilot import AP_DELTA, AP_N, AP_NCMD, AP_TAU, Autopilot, autopilot_step
from shipsim.gnc.control import SurgeController, ThrustAllocation, YawController
from shipsim.gnc.guidance import GO_IDX, GO_THETA_D, GO_U_D, GUIDANCE_NOUT, LosGuidance
from shipsim.gnc.navigation import GpsImuSensor, StateFilter
from shipsim.metrics import METRIC_NOUT, MO_ATE, MO_CTE, MO_WE, metric_step, summarize
from shipsim.results import TIMESERIES_COLUMNS, RunResult, RunStatus
from shipsim.scenario import Scenario
from shipsim.simulator import SimStatus, Simulator, advance, observe
from shipsim.state import ShipState
from shipsim.vessel import Vessel, load_vessel

NCOL = len(TIMESERIES_COLUMNS)
C = {name: i for i, name in enumerate(TIMESERIES_COLUMNS)}

# loop return codes
LOOP_RUNNING = 0
LOOP_FINISHED = 1
LOOP_DIVERGED_NAN = 2
LOOP_DIVERGED_BOUNDS = 3
LOOP_OUT_OF_BOUNDS = 4

HULL_POINTS = 60
"""Points of the hull outline used by the width error (the hull point farthest from the line)."""


def component_seeds(seed: int) -> tuple[int, int]:
    """(wave seed, sensor seed) derived from a run seed through ``numpy.random.SeedSequence`` children."""
    waves, sensor = np.random.SeedSequence(int(seed)).spawn(2)
    return int(waves.generate_state(1, np.uint64)[0] >> np.uint64(1)), int(
        sensor.generate_state(1, np.uint64)[0] >> np.uint64(1)
    )


def build_autopilot(scenario: Scenario, vessel: Vessel, sensor_seed: int) -> Autopilot:
    """The scenario's autopilot: the monograph's GNC blocks with the scenario's radii, noise switch and
    ``[autopilot]`` overrides.  The same objects serve the compiled loop (their arrays) and the node graph
    (their ``step`` methods)."""
    ap = scenario.autopilot
    try:
        return Autopilot.from_settings(
            vessel, scenario.waypoint_array(), R_w=scenario.R_w, R_w_final=scenario.R_w_final,
            sensor_noise=scenario.sensor_noise, seed=sensor_seed, R_los=ap.R_los, yaw_Kp=ap.yaw_Kp,
            yaw_Kd=ap.yaw_Kd, yaw_Ki=ap.yaw_Ki, surge_phi=ap.surge_phi, surge_F=ap.surge_F,
            wave_filter=ap.wave_filter, lowpass_filter=ap.lowpass_on(scenario.sensor_noise), dt=scenario.dt,
        )
    except ValueError as exc:  # pydantic's ValidationError is a ValueError
        raise ConfigError(f"scenario {scenario.name!r}: autopilot settings: {exc}") from None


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
    autopilot: Autopilot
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
    def filter(self) -> StateFilter:
        """Wave notch + low-pass block."""
        return self.autopilot.filter

    @property
    def guidance(self) -> LosGuidance:
        """Waypoint manager + LOS block."""
        return self.autopilot.guidance

    @property
    def yaw(self) -> YawController:
        """Yaw PID block."""
        return self.autopilot.yaw

    @property
    def surge(self) -> SurgeController:
        """Sliding-mode surge block."""
        return self.autopilot.surge

    @property
    def allocation(self) -> ThrustAllocation:
        """Thrust allocation block."""
        return self.autopilot.allocation


def build_blocks(scenario: Scenario, seed: int | None = None) -> RunBlocks:
    """The simulator (reset to the scenario's initial state) and the autopilot of one run, seeded from
    ``seed`` (default: the scenario's) through :func:`component_seeds`."""
    run_seed = int(scenario.seed if seed is None else seed)
    if run_seed < 0:
        raise ConfigError(f"seed: must be >= 0, got {run_seed}")
    vessel = load_vessel(scenario.vessel)
    environment = load_environment(scenario.environment)
    wave_seed, sensor_seed = component_seeds(run_seed)
    simulator = Simulator(vessel, environment, dt=scenario.dt, seed=wave_seed, record=False)
    ini = scenario.initial
    simulator.reset(ShipState(x=ini.x, y=ini.y, theta=ini.theta, u=ini.u, v=ini.v, r=ini.r))
    return RunBlocks(scenario=scenario, seed=run_seed, vessel=vessel, environment=environment,
                     simulator=simulator, autopilot=build_autopilot(scenario, vessel, sensor_seed),
                     hull=hull_points(vessel))


@numba.njit(cache=True)
def closed_loop(
    k0: int, n: int, dt: float, hist: np.ndarray, st: np.ndarray,
    vp: np.ndarray, ep: np.ndarray, waves: np.ndarray, noise: np.ndarray,
    sp: np.ndarray, ss: np.ndarray, fp: np.ndarray, fs: np.ndarray,
    gp: np.ndarray, gs: np.ndarray, wps: np.ndarray,
    yp: np.ndarray, ys: np.ndarray, up: np.ndarray, us: np.ndarray, alp: np.ndarray, als: np.ndarray,
    hull: np.ndarray, bound: float, n_total: int,
) -> tuple[int, int]:
    """Steps ``k0 .. k0+n-1`` of the closed loop (see the module docstring), writing rows of ``hist``.

    ``st`` is the simulator's LF state (advanced in place); ``noise[i]`` the standard-normal draws of step
    ``k0 + i``; the other arrays are the blocks' params and states.  Row ``n_total - 1`` (the time limit) is the
    last: the state is not advanced past it.  Returns (rows written so far, code).
    """
    true6 = np.empty(6)
    sensed6 = np.empty(6)
    filt6 = np.empty(6)
    gout = np.empty(GUIDANCE_NOUT)
    mout = np.empty(METRIC_NOUT)
    cmd = np.empty(AP_NCMD)
    for i in range(n):
        k = k0 + i
        t = k * dt
        observe(st, t, vp, ep, waves, true6)
        finished = autopilot_step(sp, ss, fp, fs, gp, gs, wps, yp, ys, up, us, alp, als, true6, noise[i],
                                  sensed6, filt6, gout, cmd)
        metric_step(wps, hull, true6[0], true6[1], true6[2], gout[GO_IDX], mout)
        delta = cmd[AP_DELTA]
        ncmd = cmd[AP_N]
        tau = cmd[AP_TAU]
        row = hist[k]
        row[0] = t
        for j in range(6):
            row[1 + j] = true6[j]
            row[7 + j] = sensed6[j]
            row[13 + j] = filt6[j]
        row[19] = gout[GO_THETA_D]
        row[20] = gout[GO_U_D]
        row[21] = tau
        row[22] = delta
        row[23] = ncmd
        row[24] = st[6]
        row[25] = st[7]
        row[26] = mout[MO_CTE]
        row[27] = mout[MO_WE]
        row[28] = gout[GO_IDX]
        if finished != 0:
            return k + 1, LOOP_FINISHED
        if mout[MO_ATE] > bound:
            return k + 1, LOOP_OUT_OF_BOUNDS
        if k + 1 >= n_total:
            return k + 1, LOOP_RUNNING
        code = advance(st, t, dt, delta, ncmd, vp, ep, waves)
        if code == 1:
            return k + 1, LOOP_DIVERGED_NAN
        if code != 0:
            return k + 1, LOOP_DIVERGED_BOUNDS
    return k0 + n, LOOP_RUNNING


assert [C[c] for c in ("time", "x", "x_s", "x_f", "theta_d", "u_d", "thrust_cmd", "rudder_cmd", "propeller_cmd",
                       "rudder", "propeller", "cte", "we", "waypoint")] == [
    0, 1, 7, 13, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28], "closed_loop writes columns by these positions"

_CODE_STATUS = {
    LOOP_FINISHED: RunStatus.FINISHED,
    LOOP_DIVERGED_NAN: RunStatus.DIVERGED,
    LOOP_DIVERGED_BOUNDS: RunStatus.DIVERGED,
    LOOP_OUT_OF_BOUNDS: RunStatus.OUT_OF_BOUNDS,
}
_CODE_MESSAGE = {
    LOOP_FINISHED: "reached the final waypoint",
    LOOP_DIVERGED_NAN: "the integration produced NaN or infinity; states up to the step before are kept",
    LOOP_DIVERGED_BOUNDS: "a speed or the yaw rate left the physical bounds; states up to the step before are kept",
    LOOP_OUT_OF_BOUNDS: "the ship strayed too far from the path",
}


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
        self.n_max = math.floor(scenario.time_limit_s / scenario.dt + 1e-9) + 1
        self._hist = np.full((self.n_max, NCOL), np.nan)
        self._k = 0
        self._status = RunStatus.RUNNING
        self._message = ""
        self._bound = out_of_bounds_radius(scenario.waypoint_array())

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
        noise = self.autopilot.sensor.rng.standard_normal((m, 6))
        vp, ep, waves = self.simulator.kernel_args()
        k, code = closed_loop(  # type: ignore[call-arg]
            self._k, m, self.scenario.dt, self._hist, self.simulator.lf_array, vp, ep, waves, noise,
            *self.autopilot.kernel_args(), self.hull, self._bound, self.n_max,  # type: ignore[arg-type]
        )
        advanced = int(k) - self._k  # state advances once per row, except after the row that ends the run
        self._k = int(k)
        if code != LOOP_RUNNING:
            self._end(_CODE_STATUS[code], _CODE_MESSAGE[code])
        elif self._k >= self.n_max:
            self._end(RunStatus.TIME_LIMIT, f"time limit {self.scenario.time_limit_s:g} s reached")
        sim_status = SimStatus.OK
        if code == LOOP_DIVERGED_NAN:
            sim_status = SimStatus.DIVERGED_NAN
        elif code == LOOP_DIVERGED_BOUNDS:
            sim_status = SimStatus.DIVERGED_BOUNDS
        self.simulator.advanced_externally(advanced - 1 if self.done else advanced, sim_status)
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
            out = {name: float(row[C[name]]) for name in ("time", "x", "y", "theta", "u", "v", "r", "rudder",
                                                            "propeller", "cte", "we", "theta_d", "u_d",
                                                            "rudder_cmd", "propeller_cmd")}
            out["waypoint"] = int(row[C["waypoint"]])
        out["status"] = self._status.value
        out["step"] = self._k
        return out

    def timeseries(self) -> pd.DataFrame:
        """The rows computed so far as a DataFrame (columns :data:`TIMESERIES_COLUMNS`)."""
        df = pd.DataFrame(self._hist[: self._k].copy(), columns=list(TIMESERIES_COLUMNS))
        df["waypoint"] = df["waypoint"].astype(np.int64)
        return df

    def result(self) -> RunResult:
        """What was computed so far, with metrics over those rows."""
        ts = self.timeseries()
        metrics = run_metrics(ts, self.scenario, self.vessel.beam, finished=self._status is RunStatus.FINISHED)
        return RunResult(scenario=self.scenario, seed=self.seed, status=self._status, metrics=metrics,
                         timeseries=ts, message=self._message)


def run_metrics(ts: pd.DataFrame, scenario: Scenario, beam: float, finished: bool) -> dict[str, Any]:
    """A run's metrics from its time series (columns :data:`TIMESERIES_COLUMNS`): mean/max |cte| and |we| (m),
    the along-track error at the end (m), ``reached_final`` = the guidance finished (it shuts the run down, as
    in the monograph), ``finish_time_s``, ``success`` (eq. 5.1-5.2), steps and simulated time.  The in-process
    loop and the node graph both compute their metrics here."""
    n = len(ts)
    last_t = float(ts["time"].iat[-1]) if n else None
    wl = scenario.waypoint_array()[-1]
    ate = math.hypot(float(ts["x"].iat[-1]) - wl[0], float(ts["y"].iat[-1]) - wl[1]) if n else math.nan
    metrics = summarize(ts["cte"].to_numpy(), ts["we"].to_numpy(), ate=ate, R_w_final=scenario.R_w_final,
                        beam=beam, finish_time_s=last_t)
    metrics["reached_final"] = finished
    metrics["finish_time_s"] = last_t if (finished and n) else None
    metrics["success"] = bool(finished and metrics["cte_mean"] < 0.5 * beam)
    metrics["along_track_error"] = metrics.pop("ate")
    metrics["steps"] = n
    metrics["sim_time_s"] = last_t or 0.0
    return metrics


def run_scenario(
    scenario: Scenario, seed: int | None = None, progress: Callable[[float], None] | None = None
) -> RunResult:
    """Run ``scenario`` to its end in-process (fast-time) and return its result."""
    return LiveRun(scenario, seed=seed).run(progress=progress)


__all__ = [
    "LiveRun", "RunBlocks", "RunResult", "RunStatus", "build_autopilot", "build_blocks", "closed_loop",
    "component_seeds", "hull_points", "run_metrics", "run_scenario",
]
