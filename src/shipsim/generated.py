"""Generated scenarios (issue 19): routes and weather drawn from a seeded generator, to measure how a pilot fares
on what it was not tuned on (``shipsim cases --suite generated [--count N] [--seed S]``).

Scenario ``seed`` draws from ``numpy.random.default_rng(SeedSequence([GENERATOR_VERSION, seed]))``, in this order:
the ship, the depth, the set speed, the number of legs, each turn and leg, the current, the wind, the waves and
the run's own seed.  ``--seed S --count N`` gives scenarios S, S+1, ..., S+N-1.  Tune on seeds 0-999 only; report
on seeds from 10000 on.

What is drawn, and the rules that keep it a passage a pilot would be asked to sail.  Every rule is derived from the
ship and the physics (its identified turning, its squat, the range of its model), never from how an autopilot fares:

* **Ship**: tanker_l186 or kvlcc2.
* **Depth**: deep, or h/T 3, 2, 1.5 or 1.3.
* **Speed** (the same set speed on every leg): 3-5 m/s, at most 70 % of the speed at which the ship's Romisch squat
  in open water of that depth would use up the static under-keel clearance
  (:func:`shipsim.identification.default_speed`).
* **Route**: 2-6 legs (1-5 turns) of 10-90 deg each way.  Each leg is at least as long as its two turns' tangent
  distances at the ship's design radius in that depth (its steady turn at 20 deg of rudder, identified there;
  the route check of :func:`shipsim.gnc.robust.path.route_feasibility` asks for the tightest radius only), plus a
  straight
  of 3-10 ship lengths to settle on.
* **Current**: uniform, any direction, up to 1.5 m/s and at most 0.34 of the set speed (a crab angle of at most
  20 deg on any leg: the hull polynomials of the MMG model are fitted to drift angles up to about 20-30 deg, and a
  turn adds its own drift).
* **Wind**: any direction, 0-15 m/s; then the steady course on each leg in that wind
  (:func:`shipsim.steady.straight_course`, with the ship's windage) must need at most half the rudder, else the
  wind is scaled down until it does (a pilot keeps half the rudder for the manoeuvre).
* **Waves**: JONSWAP, any direction, H_s 0-2.5 m, T_p 5-10 s, and H_s at most 0.4 of the water depth; then the
  steady course on each leg in the wind and the waves' mean second-order drift (the sway force of a beam sea is of
  the order of a strong beam wind's on a 186 m tanker) must need at most half the rudder, else H_s is scaled down
  until it does (version 2: version 1 held the wind alone to the rule, and 11 of its first 200 scenarios needed
  more than half the rudder, two of them more than all of it, to hold a leg in their sea).
* **Start**: underway on the first leg's line at the set speed through the water, the self-propulsion propeller
  rate of that depth, heading into the current by its crab angle (the steady state of a ship sailing in it).
* **End**: the run finishes within 50 m of the final waypoint or once past the line through it across the last leg
  (a passage, as in a channel study: a ship that passes its last waypoint 60 m off does not turn back to it).

Success on the path (``success_path``): the run reaches the final waypoint and its mean distance to the route
(``cte_path_mean``) is below half the beam.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from typing import Any

import numpy as np

from shipsim.environment import environment_from_dict
from shipsim.identification import default_speed, identify_manoeuvring
from shipsim.scenario import Scenario, scenario_from_dict
from shipsim.steady import straight_course
from shipsim.vessel import Vessel, load_vessel
from shipsim.vessel.shallow import shallow_water_vessel

GENERATOR_VERSION = 2
"""Part of every scenario's seed sequence: a change to what the generator draws gets a new version."""
SHIPS = ("tanker_l186", "kvlcc2")
H_OVER_T = (math.inf, 3.0, 2.0, 1.5, 1.3)
MAX_CROSS_CURRENT = 0.34
"""Largest current over the set speed: sin(20 deg), a crab angle of at most 20 deg on any leg."""
MAX_STEADY_RUDDER = 0.5
"""Largest steady rudder in the scenario's wind and waves' mean drift, over the rudder limit."""
MAX_WIND_RUDDER = MAX_STEADY_RUDDER
"""Deprecated: the name of :data:`MAX_STEADY_RUDDER` before the waves' drift joined the rule (generator version
1), kept for scripts that import it."""
TUNING_SEEDS = range(0, 1000)
"""The seeds a pilot may be tuned on; report on seeds from 10000 on."""


def _leg_heading(p: tuple[float, float], q: tuple[float, float]) -> float:
    return math.atan2(q[1] - p[1], q[0] - p[0])


def _steady_rudder(v: Vessel, depth: float, speed: float, wind: dict[str, float], headings: list[float],
                  waves: dict[str, float] | None = None) -> float:
    """The largest steady rudder (rad) of ship ``v`` over the legs' headings in ``wind`` and, if given, the mean
    drift of ``waves`` (no current; the drift of the spectrum's components drawn with seed 0)."""
    conf: dict[str, Any] = {"water_depth": depth, "wind": wind}
    if waves is not None:
        conf["waves"] = waves
    env = environment_from_dict(conf, "generated")
    worst = 0.0
    for h in headings:
        s = straight_course(v, env, speed, heading=h)
        worst = max(worst, abs(math.radians(s.rudder_deg)) if s.converged else math.inf)
    return worst


def _scaled_down(value: float, floor: float, fits: Callable[[float], bool]) -> float:
    """``value`` times 0.8 until ``fits(value)`` or it falls below ``floor`` (at most 20 times)."""
    for _ in range(20):
        if value < floor or fits(value):
            break
        value *= 0.8
    return value


def generated_scenario(seed: int, autopilot: str = "robust") -> Scenario:
    """Generated scenario ``seed`` (see the module docstring), sailed by ``autopilot``."""
    if not 0 <= int(seed) < 2**62:
        raise ValueError(f"seed must be in [0, 2**62), got {seed!r}")
    rng = np.random.default_rng(np.random.SeedSequence([GENERATOR_VERSION, int(seed)]))
    ship = SHIPS[int(rng.integers(len(SHIPS)))]
    v = load_vessel(ship)
    h_t = H_OVER_T[int(rng.integers(len(H_OVER_T)))]
    depth = h_t * v.draft
    speed = min(float(rng.uniform(3.0, 5.0)), default_speed(v, depth))
    model = identify_manoeuvring(v, depth, round(speed, 2))
    legs = int(rng.integers(2, 7))
    turns = [float(rng.choice([-1.0, 1.0]) * math.radians(rng.uniform(10.0, 90.0))) for _ in range(legs - 1)]
    tangent = [model.R_turn * math.tan(abs(t) / 2.0) for t in turns]
    chi = float(rng.uniform(-math.pi, math.pi))
    pts = [(0.0, 0.0)]
    for i in range(legs):
        before = tangent[i - 1] if i > 0 else 0.0
        after = tangent[i] if i < legs - 1 else 0.0
        length = before + after + float(rng.uniform(3.0, 10.0)) * v.L_pp
        x, y = pts[-1]
        pts.append((x + length * math.cos(chi), y + length * math.sin(chi)))
        if i < legs - 1:
            chi += turns[i]
    headings = [_leg_heading(pts[i], pts[i + 1]) for i in range(legs)]
    c_speed = min(float(rng.uniform(0.0, 1.5)), MAX_CROSS_CURRENT * speed)
    c_dir = float(rng.uniform(0.0, 360.0))
    w_speed = float(rng.uniform(0.0, 15.0))
    w_dir = float(rng.uniform(0.0, 360.0))
    hs = min(float(rng.uniform(0.0, 2.5)), 0.4 * depth)
    tp = float(rng.uniform(5.0, 10.0))
    wave_dir = float(rng.uniform(0.0, 360.0))
    run_seed = int(rng.integers(0, 2**62))
    half = MAX_STEADY_RUDDER * v.rudder.max_angle
    # the wind scaled down until the steady course needs at most half the rudder, then the sea until the wind and
    # the waves' mean drift together need at most that
    w_speed = _scaled_down(w_speed, 0.5, lambda w: _steady_rudder(
        v, depth, speed, {"speed": w, "toward_deg": w_dir}, headings) <= half)
    wind = {"speed": w_speed, "toward_deg": w_dir}
    hs = _scaled_down(hs, 0.05, lambda h: _steady_rudder(
        v, depth, speed, wind, headings, {"height": h, "period": tp, "toward_deg": wave_dir}) <= half)
    env: dict[str, Any] = {"name": f"generated_{seed}", "water_depth": depth,
                           "current": {"speed": c_speed, "toward_deg": c_dir}, "wind": wind}
    if hs > 0.05:
        env["waves"] = {"height": hs, "period": tp, "toward_deg": wave_dir}
    heading = headings[0]
    c_port = c_speed * math.sin(math.radians(c_dir) - heading)
    crab = math.asin(max(-1.0, min(1.0, c_port / speed)))
    theta0 = (heading - crab) % (2.0 * math.pi)
    u_c = c_speed * math.cos(math.radians(c_dir) - theta0)
    v_c = c_speed * math.sin(math.radians(c_dir) - theta0)
    n0 = min(max(shallow_water_vessel(v, depth).self_propulsion_rev_s(speed), 0.0), v.propeller.max_rev_s)
    path = sum(math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in itertools.pairwise(pts))
    data = {
        "name": f"generated_{seed:05d}",
        "description": (f"generated scenario {seed}: {ship}, {'deep water' if math.isinf(h_t) else f'h/T {h_t:g}'}, "
                        f"{legs} legs, {speed:.2f} m/s, current {c_speed:.2f} m/s, wind {w_speed:.1f} m/s, "
                        f"H_s {hs:.1f} m"),
        "vessel": ship,
        "environment": env,
        "initial": {"x": 0.0, "y": 0.0, "theta": theta0, "u": speed + u_c, "v": v_c, "propeller": n0},
        "waypoints": [{"x": p[0], "y": p[1], "speed": speed} for p in pts[1:]],
        "R_w": 2.0 * v.L_pp,
        "R_w_final": 50.0,
        "sensor_noise": True,
        "seed": run_seed,
        "time_limit_s": min(2.0 * path / max(speed - c_speed, 0.5) + 900.0, 86_400.0),
        "autopilot": {"profile": autopilot, "end_at_final_line": True},  # a passage ends past its last waypoint
        "success_rule": "path",
    }
    return scenario_from_dict(data, f"generated scenario {seed}")


def generated_suite(count: int, seed: int = 0, autopilot: str = "robust") -> list[Scenario]:
    """Generated scenarios ``seed`` .. ``seed + count - 1``."""
    if not 1 <= int(count) <= 100_000:
        raise ValueError(f"count must be in [1, 100000], got {count!r}")
    return [generated_scenario(seed + i, autopilot) for i in range(int(count))]


__all__ = ["GENERATOR_VERSION", "MAX_CROSS_CURRENT", "MAX_STEADY_RUDDER", "MAX_WIND_RUDDER", "TUNING_SEEDS",
           "generated_scenario", "generated_suite"]
