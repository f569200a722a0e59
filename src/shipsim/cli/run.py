"""``shipsim run SCENARIO`` and ``shipsim cases``: fast-time closed-loop path following."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console
from rich.table import Table

from shipsim.cli.output import fail, warn_once
from shipsim.errors import ShipsimError
from shipsim.jsonsafe import json_safe

err_console = Console(stderr=True, soft_wrap=True)


def _out_console() -> Console:
    """Console for tables: the terminal's width, or 140 columns when stdout is not a terminal."""
    return Console() if sys.stdout.isatty() else Console(width=140)


def _fmt(v: Any, nd: int = 1) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.{nd}f}"
    return str(v)


def register(app: typer.Typer) -> None:
    """Add ``run`` and ``cases`` to ``app``."""

    @app.command("run")
    def run_cmd(
        scenario: Annotated[str, typer.Argument(help="scenario TOML file or built-in case (case03, 3)")],
        runs: Annotated[int, typer.Option("--runs", min=1, max=1000, help="number of runs (seeds S, S+1, ...)")] = 1,
        seed: Annotated[
            int | None, typer.Option("--seed", min=0, help="seed of the first run (default: the scenario's)")
        ] = None,
        out: Annotated[Path | None, typer.Option("--out", help="write metrics.json, time series, figures here")] = None,
        bag: Annotated[Path | None, typer.Option("--bag", help="also write a rosbag2 bag of each run here")] = None,
        storage: Annotated[str, typer.Option("--storage", help="bag storage: mcap or sqlite3")] = "mcap",
        distro: Annotated[str, typer.Option("--distro", help="bag metadata: jazzy (v9) or humble (v8)")] = "jazzy",
        topic: Annotated[list[str] | None, typer.Option("--topic", "-t", help="bag topic(s); default all")] = None,
        as_json: Annotated[bool, typer.Option("--json", help="print only the JSON result object")] = False,
        autopilot: Annotated[str | None, typer.Option(
            "--autopilot", help="autopilot profile: monograph or robust (default: the scenario's)")] = None,
    ) -> None:
        """Run SCENARIO in-process (fast-time) and print the monograph's metrics table."""
        from shipsim.run import route_warnings, run_many
        from shipsim.scenario import load_scenario, with_autopilot

        try:
            sc = with_autopilot(load_scenario(scenario), autopilot)
            bag_dirs = _check_bag_options(bag, runs, storage, distro, topic)
            warnings = route_warnings(sc)
            for w in warnings:
                warn_once(w)
            results = run_many(sc, runs=runs, seed=seed, progress=not as_json)
            summary = _summary(results)
            summary["autopilot"] = sc.autopilot.profile
            summary["warnings"] = list(dict.fromkeys(warnings + [w for r in results for w in r.warnings]))
            for w in summary["warnings"]:
                warn_once(w)
            if out is not None:
                _write_out(results, summary, out)
            if bag_dirs:
                from shipsim.record import write_bag

                for res, target in zip(results, bag_dirs, strict=True):
                    write_bag(res, target, topics=topic, storage=storage, distro=distro)
        except ShipsimError as exc:
            raise fail(exc) from None
        if as_json:
            sys.stdout.write(json.dumps(summary) + "\n")
            return
        _print_runs_table(sc.name, results, summary)
        if out is not None:
            typer.echo(f"wrote {out}")

    @app.command("cases")
    def cases_cmd(
        runs: Annotated[int | None, typer.Option("--runs", min=1, max=100, help=(
            "runs per case (default 3; --suite generated: 1, each scenario is one draw)"))] = None,
        as_json: Annotated[bool, typer.Option("--json", help="print only the JSON object")] = False,
        out: Annotated[Path | None, typer.Option("--out", help="write each case's results under this folder")] = None,
        autopilot: Annotated[str | None, typer.Option(
            "--autopilot", help="autopilot profile: monograph or robust (default: each file's)")] = None,
        suite: Annotated[str | None, typer.Option(
            "--suite", help="run a suite instead of the monograph's cases: robustness (cases/robustness/) or "
                            "generated (drawn from a seeded generator)")] = None,
        count: Annotated[int, typer.Option("--count", min=1, max=100_000,
                                           help="--suite generated: how many scenarios")] = 20,
        seed: Annotated[int, typer.Option("--seed", min=0, help="--suite generated: the first scenario's seed "
                                                                "(tune on 0-999, report from 10000)")] = 10000,
    ) -> None:
        """Run the monograph's eleven cases (or a suite); our figures beside the monograph's."""
        if runs is None:
            runs = 1 if suite == "generated" else 3
        try:
            rows = run_cases(runs=runs, progress=not as_json, out=out, autopilot=autopilot, suite=suite,
                             count=count, seed=seed)
        except ShipsimError as exc:
            raise fail(exc) from None
        if as_json:
            sys.stdout.write(json.dumps(json_safe({"cases": rows, "summary": suite_summary(rows)})) + "\n")
            return
        print_cases_table(rows, runs, suite=suite)


def _check_bag_options(bag: Path | None, runs: int, storage: str, distro: str,
                       topics: list[str] | None) -> list[Path]:
    """The bag folder of each run, after checking the bag options (before any run starts)."""
    if bag is None:
        return []
    from shipsim.errors import InputError
    from shipsim.record import RUN_TOPICS
    from shipsim.record.bag import Distro, Storage

    if storage not in {s.value for s in Storage}:
        raise InputError(f"--storage must be one of {[s.value for s in Storage]}, got {storage!r}")
    if distro not in {d.value for d in Distro}:
        raise InputError(f"--distro must be one of {[d.value for d in Distro]}, got {distro!r}")
    unknown = [t for t in topics or [] if (t if t.startswith("/") else "/" + t) not in RUN_TOPICS]
    if unknown:
        raise InputError(f"--topic: unknown topic(s) {unknown}; allowed: {', '.join(RUN_TOPICS)}")
    dirs = [bag] if runs == 1 else [bag / f"run_{i + 1:02d}" for i in range(runs)]
    for d in dirs:
        if d.exists():
            raise InputError(f"--bag: {d} exists already; a bag is written into a new folder")
    return dirs


def _summary(results: list[Any]) -> dict[str, Any]:
    from shipsim.results import campaign_success

    runs = [r.to_json_dict() for r in results]
    return {"runs": runs, "success": campaign_success(results)}


def _write_out(results: list[Any], summary: dict[str, Any], out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    if len(results) == 1:
        results[0].write(out)
        meta = json.loads((out / "metrics.json").read_text())
        meta.update(summary)
        (out / "metrics.json").write_text(json.dumps(meta, indent=2) + "\n")
        return
    for i, res in enumerate(results):
        res.write(out / f"run_{i + 1:02d}")
    (out / "metrics.json").write_text(json.dumps(summary, indent=2) + "\n")


def _print_runs_table(name: str, results: list[Any], summary: dict[str, Any]) -> None:
    table = Table(title=f"{name}: path following ({len(results)} run(s))")
    docs = [r.to_json_dict() for r in results]
    shallow = any(d.get("ukc_min_m") is not None for d in docs)  # finite depth: the under-keel clearance too
    for col in ("run", "seed", "cte mean [m]", "cte max [m]", "we mean [m]", "we max [m]", "final wp", "time [s]",
                *(("UKC min [m]",) if shallow else ()), "status"):
        table.add_column(col, justify="right")
    for i, d in enumerate(docs, start=1):
        table.add_row(str(i), str(d["seed"]), _fmt(d["cte_mean"]), _fmt(d["cte_max"]), _fmt(d["we_mean"]),
                      _fmt(d["we_max"]), _fmt(d["reached_final"]), _fmt(d["finish_time_s"]),
                      *((_fmt(d.get("ukc_min_m")),) if shallow else ()), d["status"])
    _out_console().print(table)
    typer.echo(f"success (final waypoint reached and mean cte < beam/2): {_fmt(summary['success'])}")


def run_cases(runs: int = 3, progress: bool = True, out: Path | None = None, autopilot: str | None = None,
              suite: str | None = None, count: int = 20, seed: int = 10000) -> list[dict[str, Any]]:
    """Run every built-in case (or every scenario of ``suite``) ``runs`` times with the autopilot profile
    ``autopilot`` (default: each file's); one row per case with ours beside the monograph's.  ``suite =
    "generated"``: ``count`` scenarios of :mod:`shipsim.generated` from ``seed`` on (robust unless ``autopilot``)."""
    from shipsim.results import campaign_success
    from shipsim.run import run_many
    from shipsim.scenario import builtin_cases, load_scenario, suite_files, with_autopilot

    if suite == "generated":
        from shipsim.generated import generated_suite

        with_autopilot(generated_suite(1, seed)[0], autopilot)  # a bad name fails before any run
        sources: list[Any] = generated_suite(count, seed, autopilot or "robust")
    else:
        sources = suite_files(suite) if suite else builtin_cases()
    if autopilot is not None and suite != "generated":
        with_autopilot(load_scenario(sources[0]), autopilot)  # a bad name fails before any run
    rows = []
    for source in sources:
        sc = with_autopilot(source if suite == "generated" else load_scenario(source), autopilot)
        name = sc.name if suite else str(source)
        results = run_many(sc, runs=runs, progress=False)
        if out is not None:
            _write_out(results, _summary(results), out / name)
        if progress:
            err_console.print(f"[dim]{name}: {results[0].status.value}[/dim]")
        m = [r.metrics for r in results]

        def mean(key: str, m: list[dict[str, Any]] = m) -> float:
            vals = [float(x[key]) for x in m if x.get(key) is not None and math.isfinite(float(x[key]))]
            return sum(vals) / len(vals) if vals else float("nan")

        rep = sc.reported
        beam = float(m[0].get("beam") or 0.0) if m else 0.0
        path_ok = all(bool(x.get("success_path")) for x in m)
        recovered = all(bool(x.get("reached_final")) and x.get("overshoot_m") is not None
                        and x.get("cte_path_settled_mean_m") is not None
                        and float(x["overshoot_m"]) < 0.5 * beam and float(x["cte_path_settled_mean_m"]) < 0.25 * beam
                        for x in m)
        judged = {"monograph": campaign_success(results), "path": path_ok, "recovery": recovered}[sc.success_rule]
        rows.append({
            "case": int(name.removeprefix("case")) if not suite else name,
            "name": name,
            "autopilot": sc.autopilot.profile,
            "vessel": sc.vessel,
            "runs": runs,
            "cte_mean": mean("cte_mean"),
            "cte_max": mean("cte_max"),
            "cte_path_mean": mean("cte_path_mean"),
            "cte_path_max": mean("cte_path_max"),
            "rudder_rate_mean_deg_s": mean("rudder_rate_mean_deg_s"),
            "we_mean": mean("we_mean"),
            "we_max": mean("we_max"),
            "reached_final": all(bool(x.get("reached_final")) for x in m),
            "finish_time_s": mean("finish_time_s"),
            "status": [r.status.value for r in results],
            "success": campaign_success(results),
            "success_path": path_ok,
            "success_recovery": recovered,
            "success_rule": sc.success_rule,
            "succeeded": judged,
            "overshoot_m": mean("overshoot_m"),
            "settle_distance_m": mean("settle_distance_m"),
            "cte_path_settled_mean_m": mean("cte_path_settled_mean_m"),
            "limit_cycle_runs": sum(bool(x.get("limit_cycle")) for x in m),
            "overspeed_runs": sum(bool(x.get("overspeed")) for x in m),
            "description": sc.description,
            "reported_cte_mean": rep.cte_mean if rep else None,
            "reported_reached_final": rep.reached_final if rep else None,
            "reported_success": (rep.reached_final and rep.cte_mean < 16.1) if rep else None,
        })
    return rows


def suite_summary(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """The figures over a table of :func:`run_cases`: how many cases succeed by their own rule, on the path, reach
    the final waypoint in every run, and the limit-cycle and overspeed runs."""
    n = len(rows)
    return {"cases": n, "succeeded": sum(bool(r["succeeded"]) for r in rows),
            "success_path": sum(bool(r["success_path"]) for r in rows),
            "success_path_fraction": (sum(bool(r["success_path"]) for r in rows) / n) if n else None,
            "reached_final_every_run": sum(bool(r["reached_final"]) for r in rows),
            "limit_cycle_runs": sum(int(r["limit_cycle_runs"]) for r in rows),
            "overspeed_runs": sum(int(r["overspeed_runs"]) for r in rows)}


def print_cases_table(rows: list[dict[str, Any]], runs: int, suite: str | None = None) -> None:
    """The side-by-side table of the eleven cases (or of a suite's scenarios)."""
    profiles = ",".join(sorted({r["autopilot"] for r in rows}))
    if suite:
        table = Table(title=f"Suite {suite}: autopilot {profiles}, mean of {runs} run(s)")
        for col in ("scenario", "vessel", "cte mean [m]", "cte max [m]", "cte_path mean [m]", "overshoot [m]",
                    "settled cte_path [m]", "rudder rate [deg/s]", "final wp", "success (monograph)", "on path",
                    "judged by", "succeeded", "status"):
            table.add_column(col, justify="right")
        for r in rows:
            table.add_row(r["name"], r["vessel"], _fmt(r["cte_mean"]), _fmt(r["cte_max"]), _fmt(r["cte_path_mean"]),
                          _fmt(r["overshoot_m"]), _fmt(r["cte_path_settled_mean_m"]),
                          _fmt(r["rudder_rate_mean_deg_s"], 2), _fmt(r["reached_final"]), _fmt(r["success"]),
                          _fmt(r["success_path"]), r["success_rule"], _fmt(r["succeeded"]),
                          ",".join(sorted(set(r["status"]))))
        _out_console().print(table)
        s = suite_summary(rows)
        typer.echo(f"{s['succeeded']} of {s['cases']} succeeded by their own rule; on the path (cte_path mean < "
                   f"beam/2, final waypoint reached): {s['success_path']} of {s['cases']}; the final waypoint in "
                   f"every run: {s['reached_final_every_run']}; limit cycles {s['limit_cycle_runs']}, overspeed "
                   f"{s['overspeed_runs']} runs")
        return
    table = Table(title=f"Monograph cases: ours (autopilot {profiles}, mean of {runs} run(s)) beside the monograph's "
                        "(mean of 3)")
    for col in ("case", "cte mean [m]", "monograph", "cte max [m]", "we mean [m]", "cte_path mean [m]",
                "rudder rate [deg/s]", "final wp", "monograph", "success", "monograph", "status"):
        table.add_column(col, justify="right")
    for r in rows:
        table.add_row(
            str(r["case"]), _fmt(r["cte_mean"]), _fmt(r["reported_cte_mean"]), _fmt(r["cte_max"]),
            _fmt(r["we_mean"]), _fmt(r["cte_path_mean"]), _fmt(r["rudder_rate_mean_deg_s"], 2),
            _fmt(r["reached_final"]), _fmt(r["reported_reached_final"]), _fmt(r["success"]),
            _fmt(r["reported_success"]), ",".join(sorted(set(r["status"]))),
        )
    _out_console().print(table)
