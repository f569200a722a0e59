"""``shipsim study FILE``: a fast-time channel study, from a study file to ``report.html``.

FILE is a study TOML file or a built-in study (``demo_channel``, ``shallow_sbend``).  The study is validated before
any run starts (an unknown key, a bad centreline, width or depth, weights, a range with low > high are one
``error:`` line); the runs go to a local process pool (``--workers``) or a Dask cluster (``--dask local`` or ``--dask
tcp://host:8786``); each finished run is stored in the study folder at once, so ``--resume`` continues a study
that was stopped or killed.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.table import Table

from shipsim.cli.output import fail, warn_once
from shipsim.errors import ShipsimError


def register(app: typer.Typer) -> None:
    """Add ``study`` to ``app``."""

    @app.command("study")
    def study_cmd(
        file: Annotated[str, typer.Argument(
            help="study TOML file or built-in study name (demo_channel, shallow_sbend)")],
        runs: Annotated[int | None, typer.Option("--runs", min=1, max=100_000,
                                                 help="number of runs (default: the study's)")] = None,
        workers: Annotated[int | None, typer.Option("--workers", min=1, max=1024,
                                                    help="worker processes (default: the number of cores)")] = None,
        dask: Annotated[str | None, typer.Option(
            "--dask", help="run on Dask: 'local' (a LocalCluster of --workers processes) or a scheduler address "
                           "(tcp://host:8786)")] = None,
        out: Annotated[Path | None, typer.Option(
            "--out", help="the study folder (default runs/studies/NAME); with --only, where the run is written")
        ] = None,
        resume: Annotated[bool, typer.Option("--resume", help="continue the study in --out: compute only the "
                                                              "runs not stored there yet")] = False,
        only: Annotated[int | None, typer.Option("--only", min=0, help="compute run I alone (0-based) and print "
                                                                      "its summary")] = None,
        as_json: Annotated[bool, typer.Option("--json", help="print only the JSON summary object")] = False,
        autopilot: Annotated[str | None, typer.Option(
            "--autopilot", help="autopilot profile: monograph or robust (default: the study file's)")] = None,
        no_timeseries: Annotated[bool, typer.Option(
            "--no-timeseries", help="store no run's time series (as --timeseries none)")] = False,
        timeseries: Annotated[str | None, typer.Option(
            "--timeseries", help="how each run's time series is stored: compact (default: the navigation "
                                 "columns as float32, about 1.3 MB a 30-minute run), full (every column, float64, "
                                 "about 4.6 MB) or none (the statistics, tracks and report do not need it)")
        ] = None,
    ) -> None:
        """Run a channel study: many runs, track envelopes, the width they need beside PIANC's, report.html."""
        from shipsim.studies.config import load_study
        from shipsim.studies.execute import run_one, run_study

        try:
            study = load_study(file).with_autopilot(autopilot)
            if only is not None:
                outcome = run_one(study, only, runs=runs)
                summary_one = {**outcome.summary(), "warnings": list(outcome.warnings)}
                if out is not None:
                    outcome.write(out, _timeseries_mode(timeseries, no_timeseries))
                    summary_one["out"] = str(out)
                _print_one(summary_one, as_json)
                return
            summary = run_study(study, runs=runs, workers=workers, dask=dask, out=out, resume=resume,
                                progress=not as_json, timeseries=_timeseries_mode(timeseries, no_timeseries))
        except ShipsimError as exc:
            raise fail(exc) from None
        except KeyboardInterrupt:
            raise fail("interrupted; the finished runs are stored in the study folder: the same command with "
                       "--resume continues", code=130) from None
        doc = summary.to_json()
        if as_json:
            sys.stdout.write(json.dumps(doc) + "\n")
            return
        print_summary(doc)


def _timeseries_mode(timeseries: str | None, no_timeseries: bool) -> str:
    """The storage mode of ``--timeseries`` and ``--no-timeseries`` (the older spelling of ``--timeseries none``);
    run_study checks the name."""
    if no_timeseries and timeseries not in (None, "none"):
        raise fail(f"--no-timeseries and --timeseries {timeseries} contradict each other")
    return "none" if no_timeseries else (timeseries or "compact")


def _fmt(v: Any, nd: int = 0, unit: str = "") -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    if isinstance(v, float):
        return f"{v:.{nd}f}{unit}"
    return f"{v}{unit}"


def print_summary(doc: dict[str, Any]) -> None:
    """The short table of a study (``shipsim study``'s output without --json) and where its report is."""
    from shipsim.cli.run import _out_console

    table = Table(title=f"study {doc['name']}: {doc['completed']} of {doc['runs']} runs completed, "
                        f"{doc['failed']} failed")
    table.add_column("figure")
    table.add_column("value", justify="right")
    ci = doc.get("bank_contact_ci95") or [None, None]
    prob = doc.get("bank_contact_probability")
    table.add_row("channel width", _fmt(doc.get("channel_width_m"), 0, " m"))
    table.add_row("PIANC 2014 concept width", _fmt(doc.get("pianc_width_m"), 0, " m"))
    table.add_row("  of it, verified terms only", _fmt(doc.get("pianc_verified_width_m"), 0, " m"))
    table.add_row("simulated width, 95 % envelope (widest bin)", _fmt(doc.get("max_width_p95_m"), 0, " m"))
    table.add_row("simulated width, 99 % envelope (widest bin)", _fmt(doc.get("max_width_p99_m"), 0, " m"))
    table.add_row("bank contact probability",
                  "-" if prob is None else f"{100 * prob:.1f} % (95 % CI {100 * ci[0]:.1f} to {100 * ci[1]:.1f} %)")
    statuses = doc.get("statuses") or {}
    table.add_row("run statuses", ", ".join(f"{k} {v}" for k, v in statuses.items()) or "-")
    table.add_row("runs with a limit cycle (rudder hard over longer than the ship's Nomoto T)",
                  _fmt(doc.get("limit_cycle_runs")))
    table.add_row("runs over 115 % of the set speed after the first minute", _fmt(doc.get("overspeed_runs")))
    _out_console().print(table)
    pianc = Table(title="PIANC 2014 concept width (one-way, outer channel): the class of each term, derived from the "
                        "study or a \\[pianc] design input")
    for col in ("term", "class", "basis", "B", "m", "source"):
        pianc.add_column(col, justify="right" if col in ("B", "m") else "left")
    for r in (doc.get("pianc") or {}).get("rows", []):
        pianc.add_row(r["factor"], r["class"], r["basis"], f"{r['beams']:.2f}", f"{r['metres']:.1f}",
                      "PIANC 2014 (verified)" if r["verified"] else "UNVERIFIED (secondary source)")
    _out_console().print(pianc)
    for w in doc.get("warnings") or []:
        warn_once(f"{w['message']} ({w['runs']} of {doc['completed']} runs)")
    for index, why in (doc.get("failures") or {}).items():
        typer.echo(f"run {index} failed: {why}")
    if doc.get("out"):
        typer.echo(f"report: {Path(doc['out']) / 'report.html'}")


def _print_one(doc: dict[str, Any], as_json: bool) -> None:
    """One run's summary (``--only``): a JSON object, or a two-column table."""
    if as_json:
        sys.stdout.write(json.dumps(doc) + "\n")
        return
    from shipsim.cli.run import _out_console

    table = Table(title=f"run {doc['index']} (condition {doc['condition']}, seed {doc['seed']}): {doc['status']}")
    table.add_column("figure")
    table.add_column("value", justify="right")
    for key, value in doc.items():
        if key not in ("index", "condition", "seed", "status", "warnings"):
            table.add_row(key, _fmt(value, 2) if isinstance(value, float) else _fmt(value))
    _out_console().print(table)
    for w in doc.get("warnings", []):
        warn_once(w)
