"""Speed of a channel study: the built-in demo_channel (500 runs by default) on the local process pool.

The same study runs twice, with 1 worker and with 2, each into a fresh folder, the whole of ``run_study``
timed (its pool's start, every run computed and stored, the statistics, the report; the forkserver the pools
start from is started once before, untimed).  Beside it, in the same process,
the single-run closed loop over the study's own scenarios (``LiveRun(...).run()``, setup and result included,
as benchmarks/closed_loop.py measures it) and the scalar baseline (benchmarks/baseline.py).

Prints per-study figures, then as its last line a JSON object with ``runs``, ``wall_s`` and ``runs_per_s`` (of
the 2-worker study), ``parallel_efficiency`` = time_1 / (2 x time_2), ``overhead_ratio`` = the 1-worker study's
simulated steps per second over the single-run closed loop's (what storage, statistics and the report cost
beside the simulation; ``overhead_ratio_2_workers`` is the same per worker of the 2-worker study), and
``baseline_steps_per_s``.  Goals (issue 10): parallel_efficiency >= 0.85, overhead_ratio >= 0.8.
``ratio_to_compute_run`` (and ``_2_workers``, per worker): the study's steps per second over the bare
``compute_run`` loop's (the same runs computed in this process, stored nowhere): what the pool, the storage, the
statistics and the report cost (goal, issue 21: >= 0.85 per worker of the 2-worker study).  ``--timeseries``
stores each run's series as ``shipsim study --timeseries`` does (default ``compact``).

``identification_s``: the robust pilot's ship models of the study (one per condition's vessel, depth and set
speed, :func:`shipsim.run.pilot_model`), identified from a cold cache in this process, as each worker does once;
``identification_fraction``: that over the 1-worker study's wall time (goal, issue 19: < 0.05).  ``--autopilot``
sails the study with another profile than its file's.

Each figure is the best of ``--rounds`` (default 3) interleaved rounds: the two reference loops, the 1-worker
study, the 2-worker study (and the Dask study), then again.

``--dask``: the same study once more on a Dask ``LocalCluster`` of 2 single-threaded workers (``run_study(...,
dask="local")``, the cluster's start included as the pool's is), and ``dask_over_local`` = the 2-worker local
pool's wall time over the cluster's (goal, issue 21: >= 0.9).

    .venv/bin/python benchmarks/study.py [--runs N] [--study NAME_OR_TOML] [--reference-runs M] [--autopilot robust]
"""

from __future__ import annotations

import argparse
import json
import math
import tempfile
import time
import warnings
from pathlib import Path

from baseline import scalar_baseline
from shipsim import identification
from shipsim.run import LiveRun, pilot_model
from shipsim.studies import load_study
from shipsim.studies.execute import run_study
from shipsim.studies.outcome import compute_run
from shipsim.studies.plan import run_scenario
from shipsim.vessel.shallow import ConfinedWaterWarning


def single_run_rate(study, runs: int) -> float:
    """Steps per second of the closed loop alone over the study's first ``runs`` scenarios (setup and result
    included, no swept path, no storage): total steps over total wall time."""
    LiveRun(run_scenario(study, 0)[0]).run()  # compile / load the cache
    steps = 0
    wall = 0.0
    for i in range(runs):
        scenario, _ = run_scenario(study, i)
        t0 = time.perf_counter()
        res = LiveRun(scenario).run()
        wall += time.perf_counter() - t0
        steps += int(res.metrics["steps"])
    return steps / wall


def compute_run_rate(study, runs: int) -> float:
    """Steps per second of the bare ``compute_run`` loop over the study's first ``runs`` runs: each run's closed
    loop, metrics, swept path per bin and decimated track, in this process, stored nowhere (what a study's worker
    computes, without the pool, the storage, the statistics or the report)."""
    compute_run(study, 0)  # compile / load the cache
    steps = 0
    t0 = time.perf_counter()
    for i in range(runs):
        steps += int(compute_run(study, i).metrics["steps"])
    return steps / (time.perf_counter() - t0)


def identification_time(study, runs: int) -> tuple[float, int]:
    """(s, models): the robust pilot's ship models of the study's first ``runs`` scenarios, from a cold cache."""
    scenarios = [run_scenario(study, i)[0] for i in range(runs)]
    keys = {(sc.vessel, sc.environment_config().water_depth, max(w.speed for w in sc.waypoints)): sc
            for sc in scenarios}
    identification._identify.cache_clear()
    t0 = time.perf_counter()
    for sc in keys.values():
        pilot_model(sc)
    return time.perf_counter() - t0, len(keys)


def timed_study(study, runs: int, workers: int, folder: Path, timeseries: str = "compact",
                dask: str | None = None) -> tuple[float, int, int]:
    """(wall s, simulated steps, completed runs) of the whole study on ``workers`` processes (or a Dask
    cluster)."""
    t0 = time.perf_counter()
    summary = run_study(study, runs=runs, workers=workers, out=folder, progress=False, timeseries=timeseries,
                        dask=dask)
    wall = time.perf_counter() - t0
    steps = sum(int(o.metrics["steps"]) for o in summary.outcomes)
    return wall, steps, len(summary.outcomes)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", type=int, default=500)
    ap.add_argument("--study", default="demo_channel")
    ap.add_argument("--reference-runs", type=int, default=20, help="scenarios of the single-run reference")
    ap.add_argument("--no-timeseries", action="store_true", help="store no run's time series (as "
                    "shipsim study --no-timeseries)")
    ap.add_argument("--timeseries", choices=["compact", "full", "none"], default="compact",
                    help="how each run's time series is stored (as shipsim study --timeseries)")
    ap.add_argument("--autopilot", choices=["monograph", "robust"], default=None,
                    help="sail the study with this profile (default: the study file's)")
    ap.add_argument("--dask", action="store_true", help="also on a Dask LocalCluster of 2 workers")
    ap.add_argument("--rounds", type=int, default=3,
                    help="interleaved rounds (reference loops, 1-worker, 2-worker and Dask studies); best of each")
    args = ap.parse_args()
    study = load_study(args.study)
    study = study.with_autopilot(args.autopilot)
    baseline = scalar_baseline()
    mode = "none" if args.no_timeseries else args.timeseries
    single = bare = 0.0
    t1 = t2 = td = math.inf
    extra: dict[str, object] = {}
    with tempfile.TemporaryDirectory(prefix="shipsim-bench-study-") as tmp:
        # untimed: start the pool's forkserver (it imports the study code once per process), so that neither
        # timed study pays for it
        run_study(study, runs=2, workers=2, out=Path(tmp) / "warm", progress=False, report=False)
        for k in range(args.rounds):
            with warnings.catch_warnings():  # a study's range warnings are counted in its summary, not per run
                warnings.simplefilter("ignore", ConfinedWaterWarning)
                single = max(single, single_run_rate(study, min(args.reference_runs, args.runs)))
                bare = max(bare, compute_run_rate(study, min(args.reference_runs, args.runs)))
            w1, steps1, done1 = timed_study(study, args.runs, 1, Path(tmp) / f"w1_{k}", mode)
            w2, steps2, done2 = timed_study(study, args.runs, 2, Path(tmp) / f"w2_{k}", mode)
            t1, t2 = min(t1, w1), min(t2, w2)
            line = (f"round {k + 1}: single-run loop {single:,.0f} steps/s, bare compute_run {bare:,.0f} steps/s "
                    f"(best so far); 1 worker {done1} runs {w1:.2f} s; 2 workers {w2:.2f} s")
            if args.dask:
                wd, stepsd, doned = timed_study(study, args.runs, 2, Path(tmp) / f"dask_{k}", mode, dask="local")
                assert stepsd == steps2, "the same study gave other runs on Dask"
                td = min(td, wd)
                line += f"; Dask {wd:.2f} s"
            print(line, flush=True)
    print(f"single-run closed loop: {single:,.0f} steps/s (setup and result included)")
    print(f"bare compute_run loop: {bare:,.0f} steps/s (closed loop, metrics, swept path, track; nothing stored)")
    print(f"1 worker:  {done1} runs, {steps1:,} steps in {t1:.2f} s = {steps1 / t1:,.0f} steps/s")
    print(f"2 workers: {done2} runs, {steps2:,} steps in {t2:.2f} s = {steps2 / t2 / 2:,.0f} steps/s per worker")
    if args.dask:
        print(f"Dask LocalCluster, 2 workers: {doned} runs in {td:.2f} s; local pool / Dask {t2 / td:.3f}")
        extra = {"dask_wall_s": round(td, 3), "dask_over_local": round(t2 / td, 3)}
    assert steps1 == steps2, "the same study gave other runs on 2 workers"
    ident_s, models = identification_time(study, args.runs)
    print(f"identification: {models} ship models in {ident_s:.3f} s from a cold cache = {ident_s / t1:.4f} of the "
          "1-worker study")
    print(json.dumps({
        "benchmark": "study", "study": study.name, "runs": args.runs, "timeseries": mode,
        "wall_s": round(t2, 3),
        "runs_per_s": round(done2 / t2, 2), "parallel_efficiency": round(t1 / (2.0 * t2), 3),
        "overhead_ratio": round(steps1 / t1 / single, 3),
        "overhead_ratio_2_workers": round(steps2 / t2 / 2 / single, 3),
        "ratio_to_compute_run": round(steps1 / t1 / bare, 3),
        "ratio_to_compute_run_2_workers": round(steps2 / t2 / 2 / bare, 3), "compute_run_steps_per_s": round(bare),
        "wall_1_worker_s": round(t1, 3), "steps": steps2, "single_run_steps_per_s": round(single),
        "baseline_steps_per_s": round(baseline), "ratio_to_baseline": round(steps1 / t1 / baseline, 4),
        "autopilot": study.autopilot, "identification_s": round(ident_s, 4), "identification_models": models,
        "identification_fraction": round(ident_s / t1, 5), **extra,
    }))


if __name__ == "__main__":
    main()
