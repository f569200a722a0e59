"""Speed of the fast-time closed loop: case 3 (every block on: waves, wind, current, sensor noise, filters).

Prints per-repeat figures, then as its last line a JSON object with ``steps_per_s`` and ``realtime_factor``, and
``ratio_to_baseline``: the loop's steps/s over the scalar baseline's (benchmarks/baseline.py) measured in the same run,
the figure to compare between runs and machines.
Goal (issue 3): >= 200,000 steps/s on one core (the monograph's node graph ran at about 10 steps/s).

``--autopilot robust`` runs the robust profile and measures the monograph profile's loop beside it in the same run:
the JSON then also holds ``monograph_loop_steps_per_s`` and ``loop_ratio_to_monograph`` (goal, issue 9: >= 0.5).

    .venv/bin/python benchmarks/closed_loop.py [--repeats N] [--autopilot monograph|robust]
"""

from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np

from baseline import scalar_baseline
from shipsim.run import LiveRun, build_blocks
from shipsim.scenario import Scenario, load_scenario, with_autopilot


def loop_rate(sc: Scenario, repeats: int = 3) -> float:
    """Best steps/s of the compiled loop alone (no setup, no DataFrame) over ``repeats`` fresh runs to the limit."""
    best = 0.0
    for i in range(repeats):
        live = LiveRun(sc, seed=sc.seed + i)
        t0 = time.perf_counter()
        live.advance(live.n_max)
        best = max(best, live.steps / (time.perf_counter() - t0))
    return best


def open_loop_rate(sc: Scenario, rudder: np.ndarray, propeller: np.ndarray) -> float:
    """Steps/s of ``Simulator.run`` (the public open loop) of the scenario's ship from its initial state in its
    environment (the same wave components, seed for seed), over the given command series."""
    sim = build_blocks(sc).simulator
    t0 = time.perf_counter()
    sim.run(rudder, propeller)
    return rudder.size / (time.perf_counter() - t0)


def loop_over_open_loop(sc: Scenario, rounds: int = 3) -> tuple[float, float]:
    """(closed-loop steps/s, open-loop steps/s), each the best of ``rounds`` interleaved rounds: the compiled
    closed loop of ``sc`` and ``Simulator.run`` over the commands that loop gave (so both sail the same track)."""
    ts = LiveRun(sc).run().timeseries
    rudder = np.ascontiguousarray(ts["rudder_cmd"].to_numpy()[:-1], dtype=np.float64)
    propeller = np.ascontiguousarray(ts["propeller_cmd"].to_numpy()[:-1], dtype=np.float64)
    open_loop_rate(sc, rudder[:10], propeller[:10])  # compile or load the cache
    closed, opened = 0.0, 0.0
    for _ in range(rounds):
        closed = max(closed, loop_rate(sc, 1))
        opened = max(opened, open_loop_rate(sc, rudder, propeller))
    return closed, opened


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeats", type=int, default=20)
    ap.add_argument("--case", default="case03")
    ap.add_argument("--autopilot", choices=("monograph", "robust"), default=None,
                    help="autopilot profile (default: the case's)")
    args = ap.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})  # one core, as the goals are stated
    sc = with_autopilot(load_scenario(args.case), args.autopilot)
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
    loop_sps = live.steps / loop_wall
    per_run_rate = 1.0 / best
    baseline = scalar_baseline()
    print(f"compiled loop alone: {live.steps} steps in {loop_wall * 1e3:.1f} ms = {loop_sps:,.0f} steps/s")
    print(f"whole run incl. setup and result: best {per_run_rate:,.0f} steps/s")
    extra: dict[str, object] = {}
    if sc.autopilot.profile != "monograph":  # the monograph loop beside it, same run, same case
        mono = with_autopilot(sc, "monograph")
        LiveRun(mono).run()
        this, ref = loop_rate(sc), loop_rate(mono)
        print(f"loop alone, best of 3: {sc.autopilot.profile} {this:,.0f} steps/s, monograph {ref:,.0f} steps/s, "
              f"ratio {this / ref:.2f}")
        extra = {"loop_best_steps_per_s": round(this), "monograph_loop_steps_per_s": round(ref),
                 "loop_ratio_to_monograph": this / ref}
    closed, opened = loop_over_open_loop(sc)
    print(f"loop alone over the open loop (Simulator.run, same ship, environment and commands), best of 3 "
          f"interleaved: {closed:,.0f} / {opened:,.0f} steps/s = {closed / opened:.3f}")
    extra["open_loop_steps_per_s"] = round(opened)
    extra["ratio_to_open_loop"] = closed / opened
    print(json.dumps({
        "benchmark": "closed_loop", "case": args.case, "autopilot": sc.autopilot.profile,
        "steps_per_s": round(per_run_rate),
        "loop_steps_per_s": round(loop_sps), "realtime_factor": round(per_run_rate * sc.dt),
        "runs": args.repeats, "steps_per_run": steps, "mean_wall_per_run_s": total_wall / args.repeats,
        "baseline_steps_per_s": round(baseline), "ratio_to_baseline": per_run_rate / baseline,
        "loop_ratio_to_baseline": loop_sps / baseline, **extra,
    }))


if __name__ == "__main__":
    main()
