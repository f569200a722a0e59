"""Speed of the fast-time closed loop: case 3 (every block on: waves, wind, current, sensor noise, filters).

Prints per-repeat figures, then as its last line a JSON object with ``steps_per_s`` and ``realtime_factor``, and
``ratio_to_baseline``: the loop's steps/s over the scalar baseline's (benchmarks/baseline.py) measured in the same run,
the figure to compare between runs and machines.
Goal (issue 3): >= 200,000 steps/s on one core (the monograph's node graph ran at about 10 steps/s).

    .venv/bin/python benchmarks/closed_loop.py [--repeats N]
"""

from __future__ import annotations

import argparse
import json
import time

from baseline import scalar_baseline
from shipsim.run import LiveRun
from shipsim.scenario import load_scenario


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeats", type=int, default=20)
    ap.add_argument("--case", default="case03")
    args = ap.parse_args()
    sc = load_scenario(args.case)
    LiveRun(sc).run()  # compile / load the cache
    best = float("inf")
    steps = 0
    sim_time = 0.0
    total_wall = 0.0
    for i in range(args.repeats):
        t0 = time.perf_counter()
        res = LiveRun(sc, seed=sc.seed + i).run()
        wall = time.perf_counter() - t0
        total_wall += wall
        steps = res.metrics["steps"]
        sim_time = res.metrics["sim_time_s"]
        best = min(best, wall / steps)
        print(f"run {i + 1}: {steps} steps, {sim_time:.0f} s simulated, {wall * 1e3:.1f} ms wall "
              f"(incl. setup and result), status {res.status.value}")
    # loop only (no setup, no DataFrame): one long advance of a fresh run
    live = LiveRun(sc)
    t0 = time.perf_counter()
    live.advance(live.n_max)
    loop_wall = time.perf_counter() - t0
    loop_rate = live.steps / loop_wall
    per_run_rate = 1.0 / best
    baseline = scalar_baseline()
    print(f"compiled loop alone: {live.steps} steps in {loop_wall * 1e3:.1f} ms = {loop_rate:,.0f} steps/s")
    print(f"whole run incl. setup and result: best {per_run_rate:,.0f} steps/s")
    print(json.dumps({
        "benchmark": "closed_loop", "case": args.case, "steps_per_s": round(per_run_rate),
        "loop_steps_per_s": round(loop_rate), "realtime_factor": round(per_run_rate * sc.dt),
        "runs": args.repeats, "steps_per_run": steps, "mean_wall_per_run_s": total_wall / args.repeats,
        "baseline_steps_per_s": round(baseline), "ratio_to_baseline": per_run_rate / baseline,
        "loop_ratio_to_baseline": loop_rate / baseline,
    }))


if __name__ == "__main__":
    main()
