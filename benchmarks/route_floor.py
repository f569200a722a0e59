"""What would a scenario score if its ship sailed a route exactly?  The metric's floor of a waypoint table (issue 9).

The run metrics (``cte_mean``, ``cte_path_mean``) score the ship's track against the waypoint legs, with the
metrics' own waypoint progression (the monograph's acceptance circle R_w and missed-waypoint line, appendix E.4;
:func:`shipsim.metrics.metric_progress`).  Where R_w is larger than the legs, that progression measures part of the
track against a leg the ship has not reached yet.  This script sails three tracks exactly, with no lag, no
environment and no noise, each point weighted by the time it takes at its leg's set speed, and scores each with the
run's own metric code (:func:`shipsim.metrics.track_metrics`):

1. **polyline**: the waypoint legs themselves, corners and all (a ship that turns on the spot: not sailable);
2. **tightest**: the legs joined by turns of the ship's tightest steady radius R_min (the largest rudder; legs too
   short for it joined by common tangents, :func:`shipsim.gnc.robust.path.smooth_route` with
   R_design = R_feasible = R_min);
3. **robust route**: the route the robust profile plans and follows (its shipped settings).

A ship cannot follow a turn tighter than R_min for long, so the "tightest" figure is what a perfect pilot on that
route would score. It is not a bound: a track that leaves the route on purpose could score lower. Each track runs
to the final waypoint itself (a run ends inside R_w_final of it; the difference is a few samples).

The ship's turning is identified where the scenario sails (:func:`shipsim.run.pilot_model`: its depth and set
speed), and the robust route is planned in the scenario's current, as the robust profile plans it.

    .venv/bin/python benchmarks/route_floor.py [SCENARIO ...]     (default: case10)
    .venv/bin/python benchmarks/route_floor.py --generated 200 --first 10000   # generated scenarios, over B/2
"""

from __future__ import annotations

import argparse
import json
import math
import warnings
from typing import TypedDict

import numpy as np

from shipsim.gnc.robust import path as gp
from shipsim.metrics import centreline_points, track_metrics
from shipsim.run import pilot_model
from shipsim.scenario import Scenario, load_scenario
from shipsim.vessel import load_vessel


def route_track(segments: np.ndarray, waypoints: np.ndarray, step_m: float = 1.0
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Points about ``step_m`` apart along a segment table: (x m, y m, the time each point stands for s, at the set
    speed of its segment's leg)."""
    xs, ys, dts = [], [], []
    for seg in segments:
        n = max(2, math.ceil(seg[gp.SEG_LEN] / step_m))
        f = (np.arange(n) + 0.5) / n
        if seg[gp.SEG_KIND] == 0.0:
            xs.append(seg[gp.SEG_X0] + f * (seg[gp.SEG_X1] - seg[gp.SEG_X0]))
            ys.append(seg[gp.SEG_Y0] + f * (seg[gp.SEG_Y1] - seg[gp.SEG_Y0]))
        else:
            a0 = math.atan2(seg[gp.SEG_Y0] - seg[gp.SEG_CY], seg[gp.SEG_X0] - seg[gp.SEG_CX])
            a = a0 + seg[gp.SEG_DIR] * f * seg[gp.SEG_SWEEP]
            xs.append(seg[gp.SEG_CX] + seg[gp.SEG_R] * np.cos(a))
            ys.append(seg[gp.SEG_CY] + seg[gp.SEG_R] * np.sin(a))
        dts.append(np.full(n, seg[gp.SEG_LEN] / n / waypoints[int(seg[gp.SEG_WP]), 2]))
    return np.concatenate(xs), np.concatenate(ys), np.concatenate(dts)


def polyline_segments(waypoints: np.ndarray) -> np.ndarray:
    """The waypoint legs as a segment table of straight lines."""
    rows = []
    for i in range(1, waypoints.shape[0]):
        (x0, y0), (x1, y1) = waypoints[i - 1, :2], waypoints[i, :2]
        rows.append([0.0, x0, y0, x1, y1, math.atan2(y1 - y0, x1 - x0), 0.0, 0.0, 0.0, 0.0, 0.0, float(i),
                     math.hypot(x1 - x0, y1 - y0)])
    return np.array(rows, dtype=np.float64)


def score(segments: np.ndarray, waypoints: np.ndarray, R_w: float, L_pp: float) -> dict[str, float]:
    """The time means of |cte| and cte_path (m) of the route sailed exactly, as the run metrics compute them."""
    xs, ys, dts = route_track(segments, waypoints)
    cte, we, cte_path = (np.zeros_like(xs) for _ in range(3))
    track_metrics(waypoints, centreline_points(L_pp), R_w, xs, ys, np.zeros_like(xs), cte, we, cte_path)
    T = float(dts.sum())
    return {"cte_mean": float(np.sum(np.abs(cte) * dts) / T), "cte_path_mean": float(np.sum(cte_path * dts) / T)}


class Floors(TypedDict):
    """One scenario's scores."""

    scenario: str
    R_w_m: float
    R_min_m: float
    tracks: dict[str, dict[str, float]]
    """track name -> {"cte_mean": m, "cte_path_mean": m}"""


def floors(name: str | Scenario) -> Floors:
    """The three tracks' scores for one scenario (name, file or :class:`Scenario`)."""
    sc = name if isinstance(name, Scenario) else load_scenario(name)
    vessel = load_vessel(sc.vessel)
    model = pilot_model(sc, vessel)
    wp = np.asarray(sc.waypoint_array(), dtype=np.float64)
    cur = sc.environment_config().current
    shipped = gp.PathParams().kernel_params(
        wp, model, (cur.speed * math.cos(cur.direction), cur.speed * math.sin(cur.direction))).segments
    rows = {"polyline": score(polyline_segments(wp), wp, sc.R_w, vessel.L_pp),
            "tightest": score(gp.smooth_route(wp, model.R_min, model.R_min), wp, sc.R_w, vessel.L_pp),
            "robust route": score(shipped, wp, sc.R_w, vessel.L_pp)}
    return {"scenario": sc.name, "R_w_m": sc.R_w, "R_min_m": model.R_min, "tracks": rows}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenarios", nargs="*", default=[], help="scenario names or files (default: case10)")
    ap.add_argument("--generated", type=int, default=0, help="score this many generated scenarios instead")
    ap.add_argument("--first", type=int, default=10000, help="the first generated scenario's seed")
    args = ap.parse_args()
    warnings.simplefilter("ignore")  # route warnings: the turns this script is about
    if args.generated:
        from shipsim.generated import generated_suite

        half = {n: 0.5 * load_vessel(n).beam for n in ("tanker_l186", "kvlcc2")}
        ratios = {"tightest": [], "robust route": []}
        for sc in generated_suite(args.generated, args.first):
            f = floors(sc)
            for k in ratios:
                ratios[k].append(f["tracks"][k]["cte_path_mean"] / half[sc.vessel])
        for k, v in ratios.items():
            a = np.asarray(v)
            print(f"{k:13s} cte_path mean over B/2: median {np.median(a):.2f}, 90 % {np.quantile(a, 0.9):.2f}, "
                  f"max {a.max():.2f}; above 0.5: {int((a > 0.5).sum())}, above 1: {int((a > 1.0).sum())} of {a.size}")
        return
    out = [floors(n) for n in args.scenarios or ["case10"]]
    for r in out:
        print(f"{r['scenario']}: R_w {r['R_w_m']:.0f} m, the ship's tightest steady turn R_min {r['R_min_m']:.0f} m")
        for track, m in r["tracks"].items():
            print(f"  {track:13s} cte mean {m['cte_mean']:6.1f} m   cte_path mean {m['cte_path_mean']:6.1f} m")
    print(json.dumps(out))


if __name__ == "__main__":
    main()
