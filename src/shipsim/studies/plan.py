"""From a study to its runs: which condition each run meets, its seed, its start and its scenario.

* Conditions: run ``i`` goes to the condition that Sainte-Laguë's apportionment picks next (the largest
  weight / (2 n_c + 1), ties to the lower index), so every prefix of the runs is split by weight as evenly as
  whole runs allow, and the condition of run ``i`` does not depend on how many runs the study has.
* Randomness: run ``i`` draws from ``numpy.random.default_rng(SeedSequence([study.seed, i]))``, in this order:
  the start's lateral offset and heading offset (standard normal, scaled), the condition's sampled values in the
  order current (speed, direction), wind (speed, direction), waves (height, period, direction), a current field's
  start time, the tide, each drawn only when it is a range, then the run's own seed (for the waves' phases and the
  sensor noise, :func:`shipsim.run.component_seeds`).  Any run can therefore be run alone (``--only i``) and gives
  the same result as in the whole study.
"""

from __future__ import annotations

import functools
import math
from typing import Any

import numpy as np

from shipsim.environment import Environment, load_environment
from shipsim.scenario import Scenario, scenario_from_dict
from shipsim.studies.config import Channel, Condition, Study


@functools.lru_cache(maxsize=64)
def underway_rev_s(vessel: str, depth: float | None, u: float) -> float:
    """The propeller rate (rev/s) of ``vessel`` underway at ``u`` m/s in water ``depth`` m deep (None: deep): its
    self-propulsion rate with the shallow-water wake and thrust deduction, held within the propeller's limits."""
    from shipsim.vessel import load_vessel
    from shipsim.vessel.shallow import shallow_water_vessel

    v = load_vessel(vessel)
    n = shallow_water_vessel(v, math.inf if depth is None else float(depth)).self_propulsion_rev_s(u)
    return float(min(max(n, 0.0), v.propeller.max_rev_s))


def conditions_of_runs(study: Study, runs: int | None = None) -> list[int]:
    """The condition index of runs 0 .. runs-1 (default: the study's ``runs``), by Sainte-Laguë."""
    n = study.runs if runs is None else int(runs)
    weights = [c.weight for c in study.conditions]
    counts = [0] * len(weights)
    out = []
    for _ in range(n):
        best = max(range(len(weights)), key=lambda c: (weights[c] / (2 * counts[c] + 1), -c))
        counts[best] += 1
        out.append(best)
    return out


def condition_of_run(study: Study, index: int) -> int:
    """The condition index of run ``index`` (the same whatever the study's number of runs)."""
    return conditions_of_runs(study, index + 1)[index]


def run_rng(study: Study, index: int) -> np.random.Generator:
    """The random generator of run ``index``."""
    return np.random.default_rng(np.random.SeedSequence([int(study.seed), int(index)]))


def _draw(rng: np.random.Generator, value: float | list[float]) -> float:
    """A fixed value as is; a [low, high] range drawn uniformly."""
    if isinstance(value, list):
        return float(rng.uniform(value[0], value[1]))
    return float(value)


def _directional(rng: np.random.Generator, section: Any, magnitude: str, extra: tuple[str, ...] = ()
                 ) -> dict[str, Any]:
    out: dict[str, Any] = {magnitude: _draw(rng, getattr(section, magnitude))}
    for key in extra:
        out[key] = _draw(rng, getattr(section, key))
    for key in ("toward_deg", "from_deg"):
        v = getattr(section, key)
        if v is not None:
            out[key] = _draw(rng, v)
    return out


@functools.lru_cache(maxsize=16)
def _fixed_environment(name: str) -> Environment:
    """A condition's fixed environment, read once per process (a validated model is frozen: safe to share)."""
    return load_environment(name)


def condition_environment(condition: Condition, rng: np.random.Generator, label: str,
                          channel: Channel | None = None) -> Environment:
    """The environment one run meets under ``condition`` (its ranges drawn from ``rng``); with the study's
    ``channel``, over its bathymetry (if it has one) in its CRS."""
    if condition.environment is not None:
        return _fixed_environment(condition.environment)
    data: dict[str, Any] = {"name": label}
    if condition.current is not None:
        data["current"] = _directional(rng, condition.current, "speed")
    if condition.current_field is not None:
        data["current_field"] = condition.current_field
    if condition.wind is not None:
        data["wind"] = _directional(rng, condition.wind, "speed")
    if condition.waves is not None:
        data["waves"] = _directional(rng, condition.waves, "height", ("period",))
    if isinstance(condition.start_time, list):  # the tide's phase: drawn uniformly between the two times
        from shipsim.environment.current_field import parse_time

        t0, t1 = (parse_time(t, "start_time") for t in condition.start_time)
        span = float((t1 - t0).astype("int64")) / 1e9
        start = t0 + np.timedelta64(round(rng.uniform(0.0, span) * 1e3), "ms")
        data["start_time"] = str(np.datetime_as_string(start, unit="ms")) + "Z"
    elif condition.start_time is not None:
        data["start_time"] = condition.start_time
    if condition.tide_m is not None:
        data["tide_m"] = _draw(rng, condition.tide_m)
    if channel is not None and channel.bathymetry is not None:
        data.update(bathymetry=channel.bathymetry, crs=channel.crs,
                    water_depth=channel.nominal_depth + float(data.get("tide_m", 0.0)))
    return Environment.model_validate(data)


def _field_current_at(env: Environment, study: Study, x: float, y: float) -> tuple[float, float]:
    """(speed m/s, direction toward rad from east CCW) of ``env``'s current field at (x, y) at the run's start."""
    from shipsim.environment.current_field import load_current_field, sample
    from shipsim.vessel import load_vessel

    cf, _ = load_current_field(str(env.current_field), sail_crs=env.crs or study.channel.crs,
                               draft=load_vessel(study.vessel).draft, start_time=env.start_time)
    ce, cn = sample(cf, x, y, 0.0)[:2]
    return math.hypot(ce, cn), math.atan2(cn, ce)


def passage_time_s(study: Study) -> float:
    """Time to sail the centreline at the legs' speeds, s."""
    pts = study.channel.centreline
    return sum(math.hypot(b[0] - a[0], b[1] - a[1]) / v
               for a, b, v in zip(pts[:-1], pts[1:], study.channel.leg_speeds(), strict=True))


def run_scenario(study: Study, index: int) -> tuple[Scenario, int]:
    """The scenario of run ``index`` (0-based) and its condition index.

    The waypoints are the centreline's vertices after the first, with each leg's speed; the start is the first
    vertex moved across leg 1 by the drawn lateral offset (positive to port of leg 1), heading along leg 1 plus
    the drawn heading offset, at ``start.u`` through the water, in the steady state of a ship that has been sailing
    in the current: drifting with it (its velocity over ground is that plus the current's) and heading into it by
    the crab angle asin(c_port / u) that keeps its course over ground along leg 1 (c_port: the current's component
    to port of leg 1).  A ship started with no crab angle and at rest across the current over ground is swept
    sideways through the water; its hull's sway force and Munk moment then yaw it for its first minutes whatever
    the rudder does (in the demo study's beam weather, 100-200 m off the centreline in the first kilometre).  The
    environment is the condition's in the channel's water depth (and with its banks when ``channel.banks`` is
    given).
    """
    if not 0 <= index < 10**9:
        raise ValueError(f"run index {index} must be >= 0")
    cond = condition_of_run(study, index)
    rng = run_rng(study, index)
    ch = study.channel
    (x0, y0), (x1, y1) = ch.centreline[0], ch.centreline[1]
    heading = math.atan2(y1 - y0, x1 - x0)
    lateral = study.start.lateral_sd_m * float(rng.standard_normal())
    dheading = math.radians(study.start.heading_sd_deg) * float(rng.standard_normal())
    condition = study.conditions[cond]
    env = condition_environment(condition, rng, condition.label(cond), ch)
    seed = int(rng.integers(0, 2**62))
    speeds = ch.leg_speeds()
    u0 = study.start.u if study.start.u is not None else speeds[0]
    n0 = (study.start.propeller if study.start.propeller is not None
          else underway_rev_s(study.vessel, ch.nominal_depth, u0))
    time_limit = study.time_limit_s or min(2.0 * passage_time_s(study) + 600.0, 86_400.0)
    c = env.current
    c_speed, c_dir = c.speed, c.direction
    if env.current_field is not None:  # the field's current at the start point and time
        c_speed, c_dir = _field_current_at(env, study, x0 - lateral * math.sin(heading),
                                           y0 + lateral * math.cos(heading))
    c_port = c_speed * math.sin(c_dir - heading)  # the current's component to port of leg 1, m/s
    crab = math.asin(max(-1.0, min(1.0, c_port / u0))) if u0 > 0.0 else 0.0  # heading into it, rad
    theta0 = (heading - crab + dheading) % (2.0 * math.pi)
    u_c = c_speed * math.cos(c_dir - theta0)  # the current in the body frame (u forward, v to port), m/s
    v_c = c_speed * math.sin(c_dir - theta0)
    data = {
        "name": f"{study.name}_run{index:05d}",
        "description": f"run {index} of study {study.name!r}, condition {condition.label(cond)!r}",
        "vessel": study.vessel,
        "environment": {**env.model_dump(mode="json"), "water_depth": ch.nominal_depth + env.tide_m,
                        "banks": ch.environment_banks(), "crs": ch.crs or env.crs,
                        "bathymetry": ch.bathymetry or env.bathymetry},
        "initial": {"x": x0 - lateral * math.sin(heading), "y": y0 + lateral * math.cos(heading),
                    "theta": theta0, "u": u0 + u_c, "v": v_c, "propeller": n0},
        "waypoints": [{"x": p[0], "y": p[1], "speed": v} for p, v in zip(ch.centreline[1:], speeds, strict=True)],
        "R_w": study.R_w,
        "R_w_final": study.R_w,
        "sensor_noise": study.sensor_noise,
        "seed": seed,
        "time_limit_s": time_limit,
        "autopilot": {"profile": study.autopilot, "end_at_final_line": True},  # the run ends at the channel's end
    }
    return scenario_from_dict(data, f"study {study.name!r} run {index}"), cond


__all__ = ["condition_environment", "condition_of_run", "conditions_of_runs", "passage_time_s", "run_rng",
           "run_scenario"]
