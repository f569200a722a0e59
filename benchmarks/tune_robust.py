"""Tune the robust profile's defaults: a (1+1) random search over non-dimensional settings (issue 9).

Each candidate is a set of overrides of the ``PathParams`` / ``HeadingParams`` / ``SpeedParams`` / ``ObserverParams``
defaults. It is sailed on the eleven monograph cases and the robustness suite, ``--seeds`` runs each (seeds S ..),
over two processes. The objective, lower is better:

    J = sum over scenarios: 10 max(0, cte / target - 0.9) + cte / target / n      (start-off scenarios: cte / target)
        + 10 max(0, rudder rate / (0.98 x the monograph profile's) - 1)          (the six success cases)
        + 10 per run that does not finish

where target is half the monograph's reported cte in its six success cases, 26 m in case 10, and half the beam
elsewhere. A candidate changes one to three settings of the best so far, by a factor exp(N(0, 0.35)) or by
N(0, 0.15 x range), and replaces it when J is lower. Every evaluation is printed as one JSON line (and appended to
``--log``).

    .venv/bin/python benchmarks/tune_robust.py [--seeds 5] [--iterations 60] [--start '{"HeadingParams.zeta": 1.0}']
    .venv/bin/python benchmarks/tune_robust.py --evaluate '{}' --seeds 10 [--first-seed 10]   (one candidate)

The search took about 20 s per candidate at 5 seeds on the 2-core machine of 2026-12-18. Figures from a search
are tuned on its seeds: check the result on others (``--first-seed``).
"""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing as mp
import random
import warnings
from typing import Any

import numpy as np

HALF_MONOGRAPH = {"case01": 3.3, "case02": 6.25, "case03": 5.2, "case05": 5.0, "case07": 7.75, "case09": 6.75,
                  "case10": 26.0}
"""Issue 9's targets: half the monograph's reported cte in its six success cases, and case 10's 26 m (m)."""
MONOGRAPH_RUDDER_RATE = {"case01": 1.25, "case02": 1.28, "case03": 2.14, "case05": 2.12, "case07": 2.05,
                         "case09": 2.15}
"""The monograph profile's mean rudder rate in those cases (deg/s, `shipsim cases --runs 10`, 2026-12-18)."""

SPACE: dict[str, tuple[float, float, bool]] = {  # setting: (low, high, searched on a log scale)
    "PathParams.lookahead_L": (0.8, 5.0, True),
    "PathParams.lookahead_min_L": (0.3, 2.0, True),
    "PathParams.wheel_over_T": (0.0, 1.2, False),
    "PathParams.radius_factor": (0.8, 2.0, False),
    "PathParams.kick_angle": (0.2, 1.2, False),
    "PathParams.cte_lead_T": (0.0, 1.0, False),
    "HeadingParams.omega_n_prime": (1.0, 6.0, True),
    "HeadingParams.zeta": (0.5, 1.5, False),
    "HeadingParams.omega_ref_factor": (0.5, 4.0, True),
    "HeadingParams.accel_factor": (1.0, 50.0, True),
    "HeadingParams.rate_fraction": (0.5, 1.0, False),
    "HeadingParams.max_lag": (math.radians(5.0), math.radians(40.0), True),
    "HeadingParams.rate_filter_s": (0.5, 20.0, True),
    "HeadingParams.ki_factor": (0.0, 0.5, False),
    "PathParams.cte_rate_lead_T": (0.0, 1.0, False),
    "PathParams.kick_speed_ratio": (1.0, 1.15, False),
    "SpeedParams.min_rate_fraction": (0.3, 1.0, False),
}


_ORIGINAL: dict[str, Any] = {}
"""The shipped defaults of every setting ever overridden in this process (a pool worker serves many candidates)."""


def apply(overrides: dict[str, float]) -> None:
    """Set the params models' defaults in this process (``"Model.field": value``); every setting a previous call
    changed and this one does not name goes back to its shipped default."""
    from shipsim.gnc.robust.heading import HeadingParams
    from shipsim.gnc.robust.observer import ObserverParams
    from shipsim.gnc.robust.path import PathParams
    from shipsim.gnc.robust.speed import SpeedParams

    models = {m.__name__: m for m in (PathParams, HeadingParams, SpeedParams, ObserverParams)}
    for key in set(_ORIGINAL) | set(overrides):
        model_name, field = key.split(".")
        info = models[model_name].model_fields[field]
        _ORIGINAL.setdefault(key, info.default)
        info.default = overrides.get(key, _ORIGINAL[key])
    for m in models.values():
        m.model_rebuild(force=True)


def sail(job: tuple[dict[str, float], str, int]) -> tuple[str, float, float, bool]:
    """One run of one scenario with the overrides: (scenario, cte mean m, rudder rate deg/s, finished); a generated
    scenario (``generated:S``) gives (name, cte_path mean / half the beam, limit cycle + overspeed, success_path)."""
    overrides, name, offset = job
    warnings.simplefilter("ignore")  # route and confined-water warnings
    apply(overrides)
    from shipsim.run import run_scenario
    from shipsim.scenario import load_scenario, with_autopilot

    if name.startswith("generated:"):
        from shipsim.generated import TUNING_SEEDS, generated_scenario

        seed = int(name.split(":")[1])
        assert seed in TUNING_SEEDS, "tune on the tuning seeds only"
        sc = with_autopilot(generated_scenario(seed), "robust")
        m = run_scenario(sc).metrics
        return (name, float(m["cte_path_mean"]) / (0.5 * float(m["beam"])),
                float(bool(m["limit_cycle"])) + float(bool(m["overspeed"])), bool(m["success_path"]))
    sc = with_autopilot(load_scenario(name), "robust")
    res = run_scenario(sc, seed=sc.seed + offset)
    m = res.metrics
    return sc.name, float(m["cte_mean"]), float(m["rudder_rate_mean_deg_s"]), str(res.status) == "finished"


def scenarios() -> list[str]:
    """The eleven cases and the robustness suite's files."""
    from shipsim.scenario import suite_files

    return [f"case{i:02d}" for i in range(1, 12)] + [str(p) for p in suite_files("robustness")]


def target(name: str) -> float:
    """The mean cte a scenario is judged against, m."""
    if name in HALF_MONOGRAPH:
        return HALF_MONOGRAPH[name]
    return 29.0 if "kvlcc2" in name else 16.1  # half the beam


def objective(rows: list[tuple[str, float, float, bool]]) -> tuple[float, dict[str, float]]:
    """J (see the module docstring) and each scenario's mean cte over its runs."""
    by: dict[str, list[tuple[float, float, bool]]] = {}
    for name, cte, rate, done in rows:
        by.setdefault(name, []).append((cte, rate, done))
    cost, means = 0.0, {}
    gen = [runs[0] for name, runs in by.items() if name.startswith("generated:")]
    if gen:  # generated scenarios: failures, the mean path error per half beam, limit cycles and overspeeds
        n_gen = len(gen)
        cost += sum(5.0 * (not ok) + min(cte, 5.0) + 2.0 * lim for cte, lim, ok in gen) / n_gen * 5.0
        means["generated success"] = float(sum(ok for _, _, ok in gen))
        means["generated path/halfbeam"] = round(float(np.mean([min(c, 5.0) for c, _, _ in gen])), 3)
        means["generated limits"] = float(sum(lim for _, lim, _ in gen))
    for name, runs in by.items():
        if name.startswith("generated:"):
            continue
        cte = float(np.mean([r[0] for r in runs]))
        rate = float(np.mean([r[1] for r in runs]))
        t = target(name)
        if name.startswith("start_off"):  # no autopilot can succeed in three of them (start_off_estimate.py)
            cost += cte / t
        else:
            cost += 10.0 * max(0.0, cte / t - 0.9) + cte / t / len(by)
        if name in MONOGRAPH_RUDDER_RATE:
            cost += 10.0 * max(0.0, rate / (0.98 * MONOGRAPH_RUDDER_RATE[name]) - 1.0)
        cost += 10.0 * sum(not r[2] for r in runs)
        means[name] = round(cte, 2)
    return cost, means


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=5, help="runs per scenario")
    ap.add_argument("--first-seed", type=int, default=0, help="offset of the first seed from each file's seed")
    ap.add_argument("--iterations", type=int, default=60)
    ap.add_argument("--start", default="{}", help="JSON overrides to start from (default: today's defaults)")
    ap.add_argument("--evaluate", help="JSON overrides: evaluate this one candidate and stop")
    ap.add_argument("--log", help="also append every evaluation to this file")
    ap.add_argument("--rng-seed", type=int, default=1)
    ap.add_argument("--generated", type=int, default=0,
                    help="also sail this many generated scenarios (tuning seeds from --generated-first), one run each")
    ap.add_argument("--generated-first", type=int, default=0)
    ap.add_argument("--no-suites", action="store_true", help="leave out the eleven cases and the robustness suite")
    args = ap.parse_args()
    names = [] if args.no_suites else scenarios()
    gen_names = [f"generated:{s}" for s in range(args.generated_first, args.generated_first + args.generated)]
    rng = random.Random(args.rng_seed)
    with mp.get_context("spawn").Pool(2) as pool:

        def evaluate(x: dict[str, float]) -> tuple[float, dict[str, float]]:
            jobs = [(x, n, 0) for n in gen_names] + [(x, n, args.first_seed + k) for n in names
                                                      for k in range(args.seeds)]
            return objective(pool.map(sail, jobs, chunksize=1))

        def report(entry: dict[str, Any]) -> None:
            line = json.dumps(entry)
            print(line, flush=True)
            if args.log:
                with open(args.log, "a") as f:
                    f.write(line + "\n")

        if args.evaluate is not None:
            cost, means = evaluate(json.loads(args.evaluate))
            report({"J": cost, "x": json.loads(args.evaluate), "cte_mean": means})
            return
        best: dict[str, float] = json.loads(args.start)
        best_cost, means = evaluate(best)
        report({"iteration": 0, "J": best_cost, "x": best, "cte_mean": means})
        from shipsim.gnc.robust.heading import HeadingParams
        from shipsim.gnc.robust.path import PathParams
        from shipsim.gnc.robust.speed import SpeedParams

        defaults = {f"{m.__name__}.{f}": m.model_fields[f].default for m in (PathParams, HeadingParams, SpeedParams)
                    for f in m.model_fields}
        for it in range(1, args.iterations + 1):
            x = dict(best)
            for key in rng.sample(sorted(SPACE), rng.choice([1, 1, 2, 3])):
                lo, hi, log_scale = SPACE[key]
                v = float(x.get(key, defaults[key]))
                v = v * math.exp(rng.gauss(0.0, 0.35)) if log_scale and v > 0 else v + rng.gauss(0.0, 0.15 * (hi - lo))
                x[key] = min(hi, max(lo, v))
            cost, means = evaluate(x)
            report({"iteration": it, "J": cost, "accepted": cost < best_cost, "x": x, "cte_mean": means})
            if cost < best_cost:
                best, best_cost = x, cost
        report({"best": best, "J": best_cost})


if __name__ == "__main__":
    main()
