"""Channel studies, the core: study files, run plans, the swept path along the channel, the statistics and the
PIANC concept width.  Oracles: closed forms (a straight track beside the centreline, the Wilson interval at k = 0),
an independent library (shapely's projection onto the centreline), the reference's worked PIANC example."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
import shapely

from shipsim.errors import ConfigError
from shipsim.studies.channel import bin_edges, centreline, station, swept_bins
from shipsim.studies.config import load_study, study_from_dict
from shipsim.studies.outcome import RunOutcome, compute_run, run_bins
from shipsim.studies.pianc import pianc_width
from shipsim.studies.plan import condition_of_run, conditions_of_runs, run_scenario
from shipsim.studies.stats import summarize, wilson_interval
from shipsim.vessel import load_vessel


def _study(**over):
    base = {
        "name": "t", "runs": 4, "seed": 3, "bin_m": 100.0,
        "channel": {"centreline": [[0.0, 0.0], [800.0, 0.0], [1400.0, 300.0]], "width": 200.0, "depth": 15.0,
                    "speed": 4.0},
        "start": {"lateral_sd_m": 10.0, "heading_sd_deg": 1.0, "u": 4.0},
        "conditions": [{"weight": 1.0, "environment": "calm"},
                       {"weight": 3.0, "current": {"speed": [0.1, 0.3], "toward_deg": 90.0}}],
    }
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(base.get(k), dict):
            base[k] = {**base[k], **v}
        else:
            base[k] = v
    return study_from_dict(base, "test")


@pytest.mark.parametrize(("over", "field"), [
    ({"colour": "red"}, "colour"),
    ({"channel": {"centreline": [[0.0, 0.0]]}}, "channel.centreline"),
    ({"channel": {"centreline": [[0.0, 0.0], [0.0, 0.0]]}}, "channel.centreline"),
    ({"channel": {"width": 0.0}}, "channel.width"),
    ({"channel": {"depth": -1.0}}, "channel.depth"),
    ({"conditions": [{"weight": 0.0, "environment": "calm"}]}, "weights sum to 0"),
    ({"conditions": [{"wind": {"speed": [12.0, 5.0], "toward_deg": 90.0}}]}, "low > high"),
    ({"channel": {"widths": [200.0, 200.0]}}, "exactly one of width"),
    ({"channel": {"width": None, "widths": [200.0]}}, "1 values for 2 legs"),
])
def test_bad_study_input_names_the_field(over, field):
    with pytest.raises(ConfigError, match=field.replace("[", r"\[")):
        _study(**over)


def test_the_built_in_demo_study_loads():
    s = load_study("demo_channel")
    assert s.channel.legs == 3 and s.channel.leg_widths() == [220.0] * 3 and len(s.conditions) == 2


def test_the_built_in_shallow_study_is_what_it_says():
    """shallow_sbend: h/T <= 1.5 between sloped banks, two opposite bends, a width near its PIANC concept width."""
    s = load_study("shallow_sbend")
    assert s.channel.depth / load_vessel(s.vessel).draft <= 1.5 and s.channel.banks == "sloped"
    pts = s.channel.centreline
    legs = [math.atan2(b[1] - a[1], b[0] - a[0]) for a, b in itertools.pairwise(pts)]
    turns = [b - a for a, b in itertools.pairwise(legs)]
    assert len(turns) == 2 and turns[0] * turns[1] < 0.0 and all(math.radians(25) < abs(t) < math.radians(35)
                                                                   for t in turns)
    concept = pianc_width(s).width_m
    assert 0.9 * concept <= s.channel.leg_widths()[0] <= 1.1 * concept


def test_runs_are_split_by_weight_and_a_run_s_condition_does_not_depend_on_the_total():
    s = _study()
    split = conditions_of_runs(s, 400)
    assert split.count(0) == 100 and split.count(1) == 300  # weights 1 : 3
    assert all(condition_of_run(s, i) == c for i, c in enumerate(split[:40]))
    assert conditions_of_runs(s, 40) == split[:40]


def test_a_run_s_scenario_is_its_own_whatever_the_study_size():
    s = _study()
    a, ca = run_scenario(s, 5)
    b, cb = run_scenario(s.with_runs(300), 5)
    assert a == b and ca == cb
    c, _ = run_scenario(s, 6)
    assert c.seed != a.seed and c.initial != a.initial
    # the start is on the normal of leg 1 through its first point, the heading near leg 1's
    assert a.initial.x == pytest.approx(0.0, abs=1e-9) and abs(a.initial.y) < 60.0
    sampled = [run_scenario(s, i)[0] for i in range(40) if condition_of_run(s, i) == 1]
    speeds = [sc.environment.current.speed for sc in sampled]
    assert all(0.1 <= v <= 0.3 for v in speeds) and len(set(speeds)) == len(speeds)


def test_station_agrees_with_shapely():
    """Chainage and offset of points near a bent centreline against shapely's projection and distance."""
    s = _study()
    cl = centreline(s.channel)
    line = shapely.LineString(s.channel.centreline)
    rng = np.random.default_rng(0)
    for px, py in rng.uniform([100.0, -150.0], [1300.0, 350.0], size=(200, 2)):
        ch, off = station(px, py, cl)
        p = shapely.Point(px, py)
        if not math.isfinite(ch):
            continue
        assert abs(off) == pytest.approx(line.distance(p), abs=1e-9)
        ref = line.project(p)
        if abs(ch - ref) > 1e-6:  # equidistant from two legs near a bend: another, as near, leg was taken
            assert abs(off) == pytest.approx(line.distance(p), abs=1e-9)
            continue
        # the sign: positive to port (left of the direction of travel)
        q = line.interpolate(min(ref + 1.0, line.length))
        o = line.interpolate(max(ref - 1.0, 0.0))
        left = (q.x - o.x) * (py - o.y) - (q.y - o.y) * (px - o.x)
        assert math.copysign(1.0, off) == math.copysign(1.0, left)


def test_swept_path_of_a_straight_track_beside_the_centreline_is_the_offset_plus_half_the_beam():
    """A ship on a course along leg 1, 30 m to port, its CG from 200 to 600 m (the hull from about 107 to 693 m):
    its swept path spans 30 +- B/2 in every bin it covers whole."""
    s = _study()
    vessel = load_vessel(s.vessel)
    outline = np.ascontiguousarray(vessel.hull_outline(40), dtype=np.float64)
    import pandas as pd

    x = np.linspace(200.0, 600.0, 401)
    ts = pd.DataFrame({"time": 0.1 * np.arange(x.size), "x": x, "y": np.full_like(x, 30.0), "theta": np.zeros_like(x)})
    bins = run_bins(s, ts, outline)
    inside = bins[(bins["chainage_m"] >= 300.0) & (bins["chainage_m"] < 600.0)]
    half_b = vessel.beam / 2
    assert np.allclose(inside["port_m"], 30.0 + half_b, atol=1e-9)
    assert np.allclose(inside["stbd_m"], -(30.0 - half_b), atol=1e-9)
    assert np.allclose(inside["width_m"], vessel.beam, atol=1e-9)
    assert np.allclose(inside["clearance_port_m"], 100.0 - 30.0 - half_b)
    assert not bins["contact"].any()
    assert bins["port_m"].isna().sum() >= 5  # bins the hull never reached
    # pushed 90 m to port, the hull crosses the 100 m edge: contact
    bins = run_bins(s, ts.assign(y=90.0), outline)
    assert bins["contact"].sum() == 6 and (bins["clearance_port_m"].dropna() < 0).all()


def test_swept_bins_kernel_leaves_unreached_bins_at_minus_infinity():
    s = _study()
    cl = centreline(s.channel)
    nb = bin_edges(s.channel, 100.0).size - 1
    port = np.full(nb, -np.inf)
    stbd = np.full(nb, -np.inf)
    swept_bins(np.array([50.0]), np.array([0.0]), np.array([0.0]), np.array([[0.0, 5.0], [0.0, -5.0]]), cl, 100.0,
               port, stbd)
    assert port[0] == 5.0 and stbd[0] == 5.0 and np.isinf(port[1:]).all()


def test_wilson_interval_closed_forms():
    z2 = 1.959963984540054**2
    assert wilson_interval(0, 10) == pytest.approx((0.0, z2 / (10 + z2)))
    lo, hi = wilson_interval(5, 10)
    assert lo == pytest.approx(1 - hi) and 0.23 < lo < 0.24  # symmetric about 1/2
    assert wilson_interval(0, 0) == (0.0, 1.0)


def test_pianc_verified_terms_match_the_reference_worked_example():
    """Reference (fast-time-and-channel-design.md, section 2): moderate manoeuvrability, moderate speed, moderate
    cross wind, low cross current, outer channel: the verified terms are 1.5B + 0.4B + 0.25B = 2.15B."""
    s = _study(channel={"centreline": [[0.0, 0.0], [3000.0, 0.0]], "speed": 5.0},  # 9.7 kn: moderate
               conditions=[{"wind": {"speed": 10.0, "toward_deg": 90.0},  # 19.4 kn across: moderate
                            "current": {"speed": 0.2, "toward_deg": 90.0}}])  # 0.39 kn across: low
    w = pianc_width(s)
    B = load_vessel(s.vessel).beam
    classes = {r.factor: r.cls for r in w.rows}
    assert classes["vessel speed"] == "moderate" and classes["cross wind"] == "moderate"
    assert classes["cross current"] == "low" and classes["longitudinal current"] == "low"
    assert w.verified_width_m == pytest.approx(2.15 * B)
    assert {r.factor for r in w.rows if not r.verified} >= {"waves", "depth", "bank clearance W_BR (port)"}
    assert w.width_m > w.verified_width_m


@pytest.mark.slow
def test_a_study_s_runs_summarise_and_store():
    s = _study(runs=3)
    outs = [compute_run(s, i) for i in range(3)]
    assert all(o.status.value in ("finished", "time_limit", "out_of_bounds", "diverged") for o in outs)
    j = summarize(s, outs, {7: "lost"}).to_json()
    assert j["completed"] == 3 and j["failed"] == 1 and j["failures"] == {"7": "lost"}
    assert set(j) >= {"name", "runs", "completed", "failed", "bank_contact_probability", "bank_contact_ci95",
                      "pianc_width_m", "max_width_p95_m", "max_width_p99_m", "bins"}
    assert set(j["bins"][0]) >= {"chainage_m", "port_p95_m", "stbd_p95_m", "width_p95_m", "width_p99_m",
                                 "channel_width_m", "contact_runs"}
    assert len(j["bins"]) == bin_edges(s.channel, s.bin_m).size - 1
    assert [c["completed"] for c in j["conditions"]] == [sum(o.condition == k for o in outs) for k in (0, 1)]


def test_the_bin_and_run_tables_are_numpys_and_pandas_figures_run_by_run():
    """The stacked statistics against the plain definitions, one bin and one run at a time: numpy's 1-D
    nanpercentile and nanmax over the runs that reached a bin, pandas' NaN-skipping max and min of each run's
    columns; with bins no run reached and bins only some reached (both of numpy's code paths)."""
    import dataclasses

    s = _study(runs=3)
    outs = [compute_run(s, i) for i in range(3)]
    rng = np.random.default_rng(5)
    for k in range(5):  # more runs: copies with other excursions, some bins unreached
        b = outs[k % 3].bins.copy()
        for c in ("port_m", "stbd_m"):
            b[c] = b[c] + rng.normal(0.0, 3.0, len(b))
        gone = rng.random(len(b)) < 0.3
        b.loc[gone, ["port_m", "stbd_m"]] = np.nan
        b["width_m"] = b["port_m"] + b["stbd_m"]
        outs.append(dataclasses.replace(outs[k % 3], index=3 + k, bins=b))
    for o in outs:
        o.bins.loc[0, ["port_m", "stbd_m", "width_m"]] = np.nan  # bin 0: no run reached it
    summary = summarize(s, outs)
    t = summary.bins_table
    for j in range(len(t)):
        for side in ("port", "stbd"):
            col = np.array([o.bins[f"{side}_m"].iat[j] for o in outs])
            reached = col[~np.isnan(col)]
            for q in (50, 95, 99):
                want = np.percentile(reached, q) if reached.size else np.nan
                assert np.array_equal(t[f"{side}_p{q}_m"].iat[j], want, equal_nan=True), (j, side, q)
            assert np.array_equal(t[f"{side}_max_m"].iat[j], reached.max() if reached.size else np.nan,
                                  equal_nan=True)
        assert t["runs"].iat[j] == sum(np.isfinite(o.bins["width_m"].iat[j]) for o in outs)
        assert t["contact_runs"].iat[j] == sum(bool(o.bins["contact"].iat[j]) for o in outs)
    assert t["runs"].iat[0] == 0 and np.isnan(t["port_p95_m"].iat[0])
    assert (t["runs"] == len(outs)).any() and (t["runs"].iloc[1:] < len(outs)).any()  # both of numpy's paths
    rows = summary.runs_table.set_index("index")
    for o in outs:
        b = o.bins
        assert rows.at[o.index, "port_max_m"] == b["port_m"].max()
        assert rows.at[o.index, "width_max_m"] == b["width_m"].max()
        assert rows.at[o.index, "clearance_min_m"] == min(b["clearance_port_m"].min(), b["clearance_stbd_m"].min())
    for c in summary.conditions:  # each condition's table from its own runs
        mine = [o for o in outs if o.condition == c["index"]]
        part = summary.bins_by_condition[summary.bins_by_condition["condition"] == c["index"]]
        col = np.array([o.bins["stbd_m"].iat[3] for o in mine])
        assert np.array_equal(part["stbd_p95_m"].iat[3], np.nanpercentile(col, 95), equal_nan=True)


@pytest.mark.slow
def test_an_outcome_round_trips_through_its_files(tmp_path):
    s = _study(runs=1)
    o = compute_run(s, 0)
    o.write(tmp_path)
    assert RunOutcome.stored(tmp_path) == [0] and not list(tmp_path.glob(".*tmp"))
    back = RunOutcome.read(tmp_path, 0, timeseries=True)
    assert back.summary() == o.summary()
    assert back.bins.equals(o.bins) and back.timeseries.equals(o.timeseries)


def test_a_study_whose_every_run_failed_still_reports(tmp_path):
    from shipsim.studies.report import write_report

    s = _study()
    summary = summarize(s, [], {0: "worker lost", 1: "worker lost"})
    j = summary.to_json()
    assert j["completed"] == 0 and j["failed"] == 2 and j["bank_contact_probability"] is None
    files = write_report(summary, tmp_path)
    assert (tmp_path / "report.html") in files
    page = (tmp_path / "report.html").read_text()
    assert "<h1>Channel study t</h1>" in page and "worker lost" in page


def test_a_run_starts_underway_at_the_self_propulsion_rate_in_the_channel_s_depth():
    """Oracle: the vessel's closed-form self-propulsion rate (Vessel.self_propulsion_rev_s) with the shallow-water
    wake and thrust deduction of the channel's depth; ``[start] propeller`` overrides it (0: from rest).  The run's
    first row has that rate, and a ship started underway holds its speed over its first minute in calm water
    (within 2 %)."""
    from shipsim.run import run_scenario as sail
    from shipsim.vessel import load_vessel
    from shipsim.vessel.shallow import shallow_water_vessel

    s = _study(conditions=[{"weight": 1.0, "environment": "calm"}], sensor_noise=False)
    sc, _ = run_scenario(s, 0)
    v = load_vessel(s.vessel)
    assert sc.initial.propeller == pytest.approx(shallow_water_vessel(v, 15.0).self_propulsion_rev_s(4.0), rel=1e-12)
    at_rest, _ = run_scenario(_study(conditions=[{"weight": 1.0, "environment": "calm"}], sensor_noise=False,
                                     start={"propeller": 0.0}), 0)
    assert at_rest.initial.propeller == 0.0
    for scn in (sc, at_rest):
        ts = sail(scn.model_copy(update={"time_limit_s": 60.0})).timeseries
        assert ts["propeller"].iloc[0] == pytest.approx(scn.initial.propeller, abs=1e-12)
        if scn is sc:
            assert 0.98 <= ts["u"].iloc[-1] / 4.0 <= 1.02


def test_a_run_starts_in_the_steady_state_of_its_current():
    """A run starts as a ship that has been sailing in the current: through the water at ``start.u`` with no sway,
    heading into the current by the crab angle that keeps its course over ground along leg 1.  Oracles: the closed
    form (a 1 m/s current to port of an eastward leg at 4 m/s: heading -asin(1/4), over ground (4 cos + 0, 1 - 4 sin)
    along leg 1); and Galilean invariance of the hull model in a uniform current: with the rudder and propeller left
    as they are, the ship sails on along leg 1 (its course over ground within 0.2 deg after 60 s), where a ship
    started with no crab angle and no drift (as before) turns 5 deg and more off it in the same minute."""
    from shipsim.environment import environment_from_dict
    from shipsim.simulator import Simulator
    from shipsim.state import ShipState

    current = {"speed": 1.0, "toward_deg": 90.0}  # north: to port of the eastward leg 1
    s = _study(start={"lateral_sd_m": 0.0, "heading_sd_deg": 0.0, "u": 4.0},
               conditions=[{"weight": 1.0, "current": current}], sensor_noise=False)
    sc, _ = run_scenario(s, 0)
    ini = sc.initial
    crab = math.asin(1.0 / 4.0)
    assert ini.theta == pytest.approx(2.0 * math.pi - crab, abs=1e-12)
    # through the water: (u - u_c, v - v_c) = (4, 0), the current in the body frame (cos, sin of 90 deg - theta)
    assert ini.u - math.cos(math.pi / 2 - ini.theta) == pytest.approx(4.0, abs=1e-12)
    assert ini.v - math.sin(math.pi / 2 - ini.theta) == pytest.approx(0.0, abs=1e-12)
    east = ini.u * math.cos(ini.theta) - ini.v * math.sin(ini.theta)
    north = ini.u * math.sin(ini.theta) + ini.v * math.cos(ini.theta)
    assert north == pytest.approx(0.0, abs=1e-12) and east > 0.0  # course over ground along leg 1
    env = environment_from_dict({"name": "c", "description": "beam current", "current": current,
                                 "water_depth": 15.0})
    v = load_vessel(s.vessel)

    def course_after(state: ShipState) -> float:
        sim = Simulator(v, env, record=False)
        sim.reset(state)
        for _ in range(600):
            st = sim.step(0.0, ini.propeller)
        e = st.u * math.cos(st.theta) - st.v * math.sin(st.theta)
        n = st.u * math.sin(st.theta) + st.v * math.cos(st.theta)
        return math.degrees(math.atan2(n, e))

    steady = ShipState(x=0.0, y=0.0, theta=ini.theta, u=ini.u, v=ini.v, propeller=ini.propeller)
    assert abs(course_after(steady)) < 0.2
    naive = ShipState(x=0.0, y=0.0, theta=0.0, u=4.0, v=0.0, propeller=ini.propeller)
    assert abs(course_after(naive)) > 5.0


def test_a_study_sails_the_autopilot_profile_it_names():
    """``autopilot = "robust"`` gives every run the robust profile (and the channel's end-line finish); an unknown
    profile is refused naming the field."""
    sc, _ = run_scenario(_study(autopilot="robust"), 0)
    assert sc.autopilot.profile == "robust" and sc.autopilot.end_at_final_line
    assert run_scenario(_study(), 0)[0].autopilot.profile == "monograph"
    with pytest.raises(ConfigError, match="autopilot"):
        _study(autopilot="fancy")


BYPASS = [[0.0, 0.0], [2000.0, 0.0], [3800.0, 1000.0], [5400.0, 1000.0], [7200.0, 0.0], [9000.0, 0.0]]
U_TURN = [[0.0, 0.0], [2000.0, 0.0], [2000.0, 150.0], [0.0, 150.0]]


def test_a_bypass_back_onto_an_earlier_leg_s_line_can_have_banks() -> None:
    """The S-bend / bypass of issue 20: GEOS gives its starboard bank line as two parts touching end to end (the
    first and last legs' offsets are collinear); merged, it is one simple line, and the channel is valid."""
    from shipsim.environment.config import Banks, bank_geometry_problem

    edge = shapely.offset_curve(shapely.LineString(BYPASS), -100.0, join_style="mitre")
    assert edge.geom_type == "MultiLineString"  # the shape that was falsely refused
    assert shapely.line_merge(edge).geom_type == "LineString" and shapely.line_merge(edge).is_simple
    assert bank_geometry_problem(BYPASS, 200.0) is None
    assert Banks(centreline=BYPASS, width=200.0, bank="sloped", slope=3.0).width == 200.0
    s = _study(channel={"centreline": BYPASS, "width": 200.0, "depth": 15.0, "speed": 3.5, "banks": "vertical"})
    assert s.channel.legs == 5


@pytest.mark.parametrize(("pts", "width", "why"), [
    (U_TURN, 200.0, "crosses itself"),  # legs 150 m apart in a 200 m channel
    ([[0.0, 0.0], [3000.0, 0.0], [3000.0, -500.0], [1500.0, -500.0], [1500.0, -50.0]], 200.0, "is cut between"),
    ([[0.0, 0.0], [2000.0, 0.0], [2000.0, 1000.0], [1000.0, -500.0]], 200.0, "centreline: the line crosses itself"),
])
def test_a_channel_that_cannot_have_banks_is_refused_when_the_study_is_loaded(pts, width, why) -> None:
    with pytest.raises(ConfigError, match=r"channel\.centreline with channel\.width") as exc:
        _study(channel={"centreline": pts, "width": width, "depth": 15.0, "speed": 3.5, "banks": "vertical"})
    assert why in str(exc.value)
    # the same channel without banks is open water of that depth: nothing to refuse
    _study(channel={"centreline": pts, "width": width, "depth": 15.0, "speed": 3.5})


def test_a_study_whose_banks_cannot_be_exits_2_before_any_run(tmp_path) -> None:
    from typer.testing import CliRunner

    from shipsim.cli import app

    f = tmp_path / "uturn.toml"
    f.write_text('name = "uturn"\nruns = 4\n[channel]\ncentreline = [[0.0, 0.0], [2000.0, 0.0], [2000.0, 150.0], '
                 '[0.0, 150.0]]\nwidth = 200.0\ndepth = 15.0\nspeed = 3.5\nbanks = "vertical"\n'
                 '[[conditions]]\nname = "calm"\nweight = 1.0\n')
    out = tmp_path / "out"
    res = CliRunner().invoke(app, ["study", str(f), "--out", str(out)])
    assert res.exit_code == 2 and "channel.width" in res.output and "channel.centreline" in res.output
    assert not out.exists()


def test_a_bad_environment_table_names_its_own_field_not_the_name_branch() -> None:
    from shipsim.scenario import scenario_from_dict

    bad = {"waypoints": [{"x": 1000.0, "y": 0.0, "speed": 3.0}],
           "environment": {"water_depth": 15.0, "banks": {"centreline": U_TURN, "width": 200.0}}}
    with pytest.raises(ConfigError) as exc:
        scenario_from_dict(bad, "bad")
    assert "environment.banks" in str(exc.value) and "environment.str" not in str(exc.value)


@pytest.mark.slow
def test_a_compact_time_series_keeps_the_navigation_columns_as_float32(tmp_path):
    """``--timeseries compact`` (issue 21): the navigation columns, every step, float32 but the time; ``full``
    every column as computed; the metrics and bins do not depend on the form (they come from memory)."""
    from shipsim.studies.outcome import COMPACT_COLUMNS

    s = _study(runs=1)
    o = compute_run(s, 0)
    o.write(tmp_path / "c", "compact")
    o.write(tmp_path / "f", "full")
    o.write(tmp_path / "n", "none")
    c = RunOutcome.read(tmp_path / "c", 0, timeseries=True)
    f = RunOutcome.read(tmp_path / "f", 0, timeseries=True)
    assert list(c.timeseries.columns) == [k for k in COMPACT_COLUMNS if k in o.timeseries.columns]
    assert c.timeseries["time"].dtype == np.float64 and c.timeseries["x"].dtype == np.float32
    assert c.timeseries["waypoint"].dtype == o.timeseries["waypoint"].dtype
    for col in ("x", "y", "theta", "rudder_cmd", "cte_path"):
        np.testing.assert_array_equal(c.timeseries[col].to_numpy(), o.timeseries[col].to_numpy(np.float32))
    assert np.abs(c.timeseries["x"].to_numpy(np.float64) - o.timeseries["x"].to_numpy()).max() < 1e-3  # < 1 mm
    assert f.timeseries.equals(o.timeseries)
    assert (tmp_path / "c" / "run_00000.parquet").stat().st_size < 0.5 * (tmp_path / "f" / "run_00000.parquet"
                                                                            ).stat().st_size
    assert not (tmp_path / "n" / "run_00000.parquet").exists()
    assert c.summary() == f.summary() == o.summary() and c.bins.equals(f.bins)
