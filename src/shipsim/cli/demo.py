"""``shipsim demo``: the main job on the built-in default (what ``make demo`` runs).

The monograph's eleven path-following cases side by side with its reported figures (``shipsim cases``), then
the tanker_l186 standard manoeuvres in calm deep water at its service speed, with the IMO MSC.137(76) limits
and the verdict of each criterion, then a short channel study (the built-in ``demo_channel``, 50 runs) sailed by
the robust pilot, with the PIANC concept width beside the simulated 95 % / 99 % widths and where its report is,
and the same runs sailed by the monograph's autopilot beside it.
"""

from __future__ import annotations

import typer
from rich.console import Console
from rich.table import Table

DEMO_STUDY_RUNS = 50
"""Runs of the demo's channel study."""
DEMO_STUDY_DIR = "runs/demo/demo_channel"
"""Where the demo writes its study (made anew each time); the monograph profile's beside it, ``..._monograph``."""


def register(app: typer.Typer) -> None:
    """Add the ``demo`` command to ``app``."""

    @app.command()
    def demo(vessel: str = typer.Option("tanker_l186", "--vessel", help="built-in vessel or TOML path")) -> None:
        """The eleven monograph cases beside the monograph's figures, the vessel's IMO manoeuvre table, and a short
        channel study."""
        from shipsim.cli.output import fail
        from shipsim.cli.run import print_cases_table, run_cases
        from shipsim.errors import ShipsimError
        from shipsim.maneuvers import imo_criteria
        from shipsim.vessel import load_vessel

        try:
            v = load_vessel(vessel)  # a bad --vessel fails before the cases run
            print_cases_table(run_cases(runs=3), 3)
            criteria = imo_criteria(v)
        except ShipsimError as exc:
            raise fail(exc) from None
        t = Table(title=f"{v.name}: IMO MSC.137(76) manoeuvres, calm deep water, {v.service_speed_kn:.1f} kn, "
                        f"L/V {v.L_pp / v.service_speed:.1f} s", caption="worse of port and starboard")
        t.add_column("criterion")
        t.add_column("value", justify="right")
        t.add_column("limit", justify="right")
        t.add_column("result")
        for c in criteria:
            t.add_row(c.name, f"{c.value:.2f} {c.unit}", f"<= {c.limit:.2f} {c.unit}",
                      "[green]pass[/green]" if c.passed else "[red]FAIL[/red]")
        Console().print(t)
        n_pass = sum(c.passed for c in criteria)
        typer.echo(f"{n_pass}/{len(criteria)} IMO criteria met")
        _demo_study()


def _demo_study() -> None:
    """The built-in channel study, :data:`DEMO_STUDY_RUNS` runs, sailed by the robust pilot into
    :data:`DEMO_STUDY_DIR` and by the monograph's autopilot beside it (both made anew), and the two side by side."""
    import shutil
    from pathlib import Path

    from shipsim.cli.run import _out_console
    from shipsim.cli.study import _fmt, print_summary
    from shipsim.studies import load_study
    from shipsim.studies.execute import run_study

    study = load_study("demo_channel")
    docs = {}
    for profile, folder in (("robust", Path(DEMO_STUDY_DIR)), ("monograph", Path(DEMO_STUDY_DIR + "_monograph"))):
        shutil.rmtree(folder, ignore_errors=True)
        typer.echo(f"demo_channel, {DEMO_STUDY_RUNS} runs, autopilot {profile}:")
        summary = run_study(study.with_autopilot(profile), runs=DEMO_STUDY_RUNS, out=folder, progress=True)
        docs[profile] = summary.to_json()
        if profile == "robust":
            print_summary(docs[profile])
    t = Table(title=f"demo_channel, {DEMO_STUDY_RUNS} runs each: the robust pilot beside the monograph's autopilot")
    t.add_column("figure")
    for profile in docs:
        t.add_column(profile, justify="right")

    def pct(v: float | None) -> str:
        return _fmt(None if v is None else 100.0 * v, 1, " %")

    rows = [("bank contact probability", "bank_contact_probability", pct),
            ("simulated width, 95 % envelope (widest bin)", "max_width_p95_m", lambda v: _fmt(v, 0, " m")),
            ("simulated width, 99 % envelope (widest bin)", "max_width_p99_m", lambda v: _fmt(v, 0, " m")),
            ("PIANC 2014 concept width", "pianc_width_m", lambda v: _fmt(v, 0, " m")),
            ("runs with a limit cycle", "limit_cycle_runs", _fmt),
            ("runs over 115 % of the set speed", "overspeed_runs", _fmt)]
    for name, key, f in rows:
        t.add_row(name, *(f(d.get(key)) for d in docs.values()))
    _out_console().print(t)
