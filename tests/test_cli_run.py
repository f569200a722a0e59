"""``shipsim run`` and ``shipsim cases``: the JSON objects, the output folder, clear errors."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
from typer.testing import CliRunner

from shipsim.cli import app
from shipsim.results import TIMESERIES_COLUMNS

runner = CliRunner()


def test_run_json_prints_only_the_promised_object() -> None:
    res = runner.invoke(app, ["run", "case03", "--runs", "2", "--seed", "7", "--json"])
    assert res.exit_code == 0, res.output
    obj = json.loads(res.stdout)
    assert set(obj) == {"runs", "success", "autopilot", "warnings"}
    assert obj["autopilot"] == "monograph" and obj["warnings"] == []  # case 3's turns are all feasible
    assert [r["seed"] for r in obj["runs"]] == [7, 8]
    for r in obj["runs"]:
        assert set(r) >= {"cte_mean", "cte_max", "we_mean", "we_max", "reached_final", "finish_time_s", "status",
                          "seed"}
        assert r["status"] == "finished"
    assert obj["success"] is True


def test_run_out_writes_metrics_timeseries_and_figures(tmp_path: Path) -> None:
    out = tmp_path / "r"
    res = runner.invoke(app, ["run", "case01", "--out", str(out)])
    assert res.exit_code == 0, res.output
    assert "cte mean" in res.output
    meta = json.loads((out / "metrics.json").read_text())
    assert meta["status"] == "finished" and meta["runs"][0]["seed"] == 1
    ts = pd.read_parquet(out / "timeseries.parquet")
    assert list(ts.columns) == list(TIMESERIES_COLUMNS)
    assert (out / "timeseries.csv").is_file()
    for name in ("path", "surge", "yaw", "propeller", "rudder", "errors"):
        assert (out / f"{name}.png").stat().st_size > 10_000


def test_cases_json_has_every_case_with_the_reported_figures() -> None:
    res = runner.invoke(app, ["cases", "--runs", "1", "--json"])
    assert res.exit_code == 0, res.output
    rows = json.loads(res.stdout)["cases"]
    assert [r["case"] for r in rows] == list(range(1, 12))
    for r in rows:
        assert {"case", "cte_mean", "reached_final", "success", "reported_cte_mean"} <= set(r)
    assert rows[0]["reported_cte_mean"] == sum([6.4, 6.6, 6.7]) / 3


def test_unknown_scenario_is_a_clear_error() -> None:
    res = runner.invoke(app, ["run", "no_such_case"])
    assert res.exit_code == 2
    assert "case01" in res.output and "Traceback" not in res.output


def test_bad_scenario_file_names_the_field(tmp_path: Path) -> None:
    f = tmp_path / "bad.toml"
    f.write_text('R_w = -3\n[[waypoints]]\nx = 100.0\ny = 0.0\nspeed = 3.0\n')
    res = runner.invoke(app, ["run", str(f)])
    assert res.exit_code == 2
    assert "R_w" in res.output


def test_run_bag_options_and_early_checks(tmp_path: Path) -> None:
    from shipsim.record import bag_info

    bag = tmp_path / "bags"
    res = runner.invoke(app, ["run", "case01", "--runs", "2", "--bag", str(bag), "--storage", "sqlite3",
                              "--distro", "humble", "-t", "state", "--json"])
    assert res.exit_code == 0, res.output
    for name in ("run_01", "run_02"):
        info = bag_info(bag / name)
        assert [t.topic for t in info.topics] == ["/state"]
        assert list((bag / name).glob("*.db3"))
    # an existing folder or a bad option fails before any run, with a clear message
    res = runner.invoke(app, ["run", "case01", "--bag", str(bag / "run_01")])
    assert res.exit_code == 2 and "Traceback" not in res.output
    assert f"--bag: {bag / 'run_01'} exists already" in res.stderr  # unwrapped, whatever tmp_path's length
    res = runner.invoke(app, ["run", "case01", "--bag", str(tmp_path / "new"), "-t", "nope"])
    assert res.exit_code == 2 and "unknown topic" in res.output
    assert not (tmp_path / "new").exists()


def _one_line_holding(text: str, needle: str) -> str:
    """The one line of ``text`` that holds ``needle`` whole (an error message hard-wrapped at 80 columns has none)."""
    lines = [ln for ln in text.splitlines() if needle in ln]
    assert len(lines) == 1, f"{needle!r} is not whole on one line of:\n{text}"
    return lines[0]


def test_error_messages_are_not_wrapped(tmp_path: Path) -> None:
    """A user copies the path from an error message: it must be whole on one line, however long.
    Oracle: the messages the checks raise (run's --bag check, the unknown-vessel message)."""
    long = tmp_path / ("d" * 200) / "bag"
    long.mkdir(parents=True)
    res = runner.invoke(app, ["run", "case01", "--bag", str(long)])
    assert res.exit_code == 2
    line = _one_line_holding(res.stderr, str(long))
    assert line == f"error: --bag: {long} exists already; a bag is written into a new folder"
    missing = tmp_path / ("v" * 200) / "ship"
    res = runner.invoke(app, ["maneuver", "turning", "--vessel", str(missing), "--json"])
    assert res.exit_code == 2 and res.stdout == ""
    line = _one_line_holding(res.stderr, f"vessel {str(missing)!r} is neither a built-in vessel")
    assert line.startswith("error: ") and line.endswith("nor a .toml file")


def test_range_warnings_travel_in_the_run_json_and_are_printed_once(tmp_path: Path) -> None:
    """A vessel file of the tanker's own form (its [hydrodynamic_form] dropped) in 12.75 m of water: its hull lies
    outside Kijima's range, and the warning naming the regression and the parameter is in each run's ``warnings``
    and the top-level ``warnings`` of ``shipsim run --json``, and printed once as ``warning: ...`` for two runs."""
    from shipsim.resources import resolve

    text = resolve("vessels", "tanker_l186").read_text()
    start, end = text.index("[hydrodynamic_form]"), text.index("[added_mass]")
    vessel = tmp_path / "tanker_own_form.toml"
    vessel.write_text(text[:start] + text[end:])
    scenario = tmp_path / "shallow.toml"
    scenario.write_text(f'''name = "shallow"
vessel = "{vessel}"
time_limit_s = 60.0
seed = 1
[environment]
water_depth = 12.75
[initial]
u = 4.0
[[waypoints]]
x = 3000.0
y = 0.0
speed = 4.0
''')
    res = runner.invoke(app, ["run", str(scenario), "--runs", "2", "--json"])
    assert res.exit_code == 0, res.output
    obj = json.loads(res.stdout)
    prefix = "shallow water, hull factors of Kijima et al. (1990) and Ankudinov"
    kijima = [w for w in obj["warnings"] if w.startswith(prefix)]
    assert {w.split(" = ")[0].rsplit(": ", 1)[1] for w in kijima} == {"C_b B/T", "C_b T/B"}
    for run in obj["runs"]:
        assert all(w in run["warnings"] for w in kijima)
    for w in kijima:
        assert res.stderr.count(f"warning: {w}\n") == 1
    assert "ConfinedWaterWarning" not in res.stderr and ".py:" not in res.stderr


def test_run_json_and_table_give_the_under_keel_clearance_in_finite_depth(tmp_path: Path) -> None:
    """ukc_min_m: null in deep water, the run's smallest UKC in finite depth, below the static clearance (the squat
    takes some of it) and above zero; the table shows the column only in finite depth."""
    f = tmp_path / "shallow.toml"
    f.write_text('name = "shallow"\nvessel = "tanker_l186"\nenvironment = { water_depth = 12.0 }\nseed = 1\n'
                 'time_limit_s = 300.0\n[initial]\nu = 3.5\npropeller = 0.6\n'
                 '[[waypoints]]\nx = 1500.0\ny = 0.0\nspeed = 3.5\n')
    deep = json.loads(runner.invoke(app, ["run", "case03", "--json"]).stdout)["runs"][0]
    assert deep["ukc_min_m"] is None
    res = runner.invoke(app, ["run", str(f), "--json"])
    assert res.exit_code == 0, res.output
    ukc = json.loads(res.stdout)["runs"][0]["ukc_min_m"]
    assert 0.0 < ukc < 12.0 - 8.5  # static clearance: depth 12 m less the tanker's 8.5 m draught
    table = runner.invoke(app, ["run", str(f)]).stdout
    assert "UKC min" in table and "UKC min" not in runner.invoke(app, ["run", "case03"]).stdout
