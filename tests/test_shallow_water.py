"""Shallow and confined water (issue 11): depth-corrected MMG coefficients, squat and UKC, grounding, bad input.

Oracles and tolerances are named per test.  The shallow-water method is the compilation of Taimuri et al. (2020)
(Kijima et al. 1990 linear derivatives, Ankudinov's non-linear factors, Amin & Hasegawa 2010 for w_P0, t_P,
gamma_R); squat is Romisch (1989), cross-checked by ICORELS/Huuska and Barrass (PIANC 2014).  See
docs/vessel-model.md section 7 and ``benchmarks/shallow_validation.py`` (the validation table).
"""

from __future__ import annotations

import itertools
import math
import warnings

import numpy as np
import pytest
from typer.testing import CliRunner

from shipsim.cli import app
from shipsim.conventions import KNOT
from shipsim.environment import environment_from_dict, load_environment
from shipsim.environment.params import centreline_segments
from shipsim.errors import ConfigError, InputError, SimulationDivergedError
from shipsim.maneuvers import turning_circle, zigzag
from shipsim.signals import COLUMNS
from shipsim.simulator import Simulator, plant_params
from shipsim.state import ShipState
from shipsim.status import CODES, RunStatus
from shipsim.vessel import load_vessel
from shipsim.vessel import shallow as sw
from shipsim.vessel.form import own_form
from shipsim.vessel.params import vessel_params

KVLCC2 = load_vessel("kvlcc2")
TANKER = load_vessel("tanker_l186")
CALM = load_environment("calm")


def _water(depth: float, **extra: object) -> object:
    return environment_from_dict({"water_depth": depth, **extra})


# ------------------------------------------------------------------ deep water is untouched
def test_deep_water_takes_the_vessel_record_as_it_is() -> None:
    """Oracle: the deep-water record equals vessel_params(vessel) field for field (no correction, no squat), which
    is why the eleven cases and the deep-water manoeuvres are unchanged bit for bit."""
    pp = plant_params(KVLCC2, CALM, 0)
    assert pp.vessel == vessel_params(KVLCC2)
    assert pp.vessel.squat == sw.NO_SQUAT and math.isinf(pp.vessel.squat.screen_sq)
    assert sw.shallow_water_vessel(KVLCC2, math.inf) is KVLCC2


def test_old_columns_keep_their_order_and_the_new_ones_are_appended() -> None:
    assert COLUMNS[-3:] == ("sinkage_bow_m", "sinkage_stern_m", "ukc_m")
    assert COLUMNS[:4] == ("time", "x", "y", "theta") and COLUMNS[-5:-3] == ("waypoint", "cte_path")
    assert RunStatus.GROUNDED.code == len(RunStatus) - 1  # appended: the older codes are unchanged
    assert RunStatus.from_code(CODES.grounded) is RunStatus.GROUNDED


# ------------------------------------------------------------------ the corrections
def test_correction_factors_tend_to_one_in_deep_water() -> None:
    """Oracle: every factor -> 1 as h/T -> inf (the formulas' limits), except Amin & Hasegawa's (1-t_P) factor,
    whose published constant term leaves 1 + 0.004 (29.495 - 14.089 C_b L/B + 1.6486 (C_b L/B)^2) (-0.2 % for
    KVLCC2): tolerance 1e-3 (3e-3 for that one)."""
    form = own_form(KVLCC2)
    for factors in (sw.kijima_factors(form, 1e-5), sw.ankudinov_factors(form, 1e5)):
        for name, f in factors.items():
            assert f == pytest.approx(1.0, abs=1e-3), name
    assert sw.resistance_factor(1e-5) == pytest.approx(1.0, abs=1e-8)
    f = sw.interaction_factors(form, 1e-5)
    assert f["w_P0"] == pytest.approx(1.0, abs=1e-3) and f["gamma_R"] == pytest.approx(1.0, abs=1e-3)
    b = KVLCC2.block_coefficient * KVLCC2.L_pp / KVLCC2.beam
    assert f["one_minus_t_P"] == pytest.approx(1.0 + 0.004 * (29.495 - 14.089 * b + 1.6486 * b * b), abs=1e-6)


def test_kijima_linear_factors_at_h_over_t_1_2_closed_form() -> None:
    """Oracle: Kijima et al. (1990) closed forms evaluated by hand for KVLCC2 at T/h = 1/1.2 (1e-12)."""
    t = 1.0 / 1.2
    c = KVLCC2.block_coefficient * KVLCC2.beam / KVLCC2.draft
    k = sw.kijima_factors(own_form(KVLCC2), t)
    assert k["Y_v"] == pytest.approx((1.0 - t) ** (-0.4 * c) - t, rel=1e-12)
    assert k["N_r"] == pytest.approx((1.0 - t) ** -(1.5 - 14.28 * KVLCC2.draft / KVLCC2.L_pp) - t, rel=1e-12)
    assert k["Y_v"] > k["N_r"] > 1.0  # shallow water raises the damping (Y_v x4.2, N_r x2.0 here)


def test_large_h_over_t_gives_the_deep_water_figures() -> None:
    """Oracle: the deep-water turning circle; at h/T = 1000 within 0.3 % (the (1-t_P) residual above and the
    shallow-water self-propulsion point move it by about 0.1 %)."""
    deep = turning_circle(KVLCC2, 35.0)
    far = turning_circle(KVLCC2, 35.0, depth=1000.0 * KVLCC2.draft)
    assert far.tactical_diameter_L == pytest.approx(deep.tactical_diameter_L, rel=3e-3)
    assert far.advance_L == pytest.approx(deep.advance_L, rel=3e-3)


@pytest.fixture(scope="module")
def kvlcc2_shallow() -> dict[float, tuple[float, float]]:
    """KVLCC2 at 7 kn (SIMMAN's shallow-water speed): 35 deg turning TD (L) and 10/10 first overshoot (deg) by
    h/T."""
    out = {}
    for h_t in (math.inf, 4.2, 2.0, 1.5, 1.3, 1.2):
        d = None if math.isinf(h_t) else h_t * KVLCC2.draft
        t = turning_circle(KVLCC2, 35.0, speed=7.0 * KNOT, depth=d)
        z = zigzag(KVLCC2, 10.0, speed=7.0 * KNOT, depth=d)
        assert t.status == z.status == "finished"
        out[h_t] = (t.tactical_diameter_L, z.first_overshoot_deg)
    return out


def test_tactical_diameter_grows_as_the_water_gets_shallow(kvlcc2_shallow: dict[float, tuple[float, float]]) -> None:
    """Trend (issue 11, Esso Osaka trials): TD grows monotonically as h/T falls from 2 to 1.2.  (Between deep water
    and h/T 2 Kijima's N'_r factor 1/(1-t)^(1.5 - 14.28 T/L) - t dips below 1 for a ship of T/L 0.065, so the
    method gives a TD some 10 % smaller there; documented in docs/vessel-model.md 7.5.)"""
    td = [kvlcc2_shallow[h][0] for h in (2.0, 1.5, 1.3, 1.2)]
    assert all(b > a for a, b in itertools.pairwise(td)), td


def test_esso_osaka_trend_from_h_over_t_1_5_to_1_2(kvlcc2_shallow: dict[float, tuple[float, float]]) -> None:
    """Oracle: Esso Osaka full-scale trials (Crane 1979, SNAME Trans. 87): the turning diameter grew by about 31 %
    from h/T 1.5 to 1.2 (issue 11's figure), by 47 % (a 1997 Nippon Foundation report's +18 % and +74 % over h/T
    4.2).  This method gives +37 % for KVLCC2 to starboard at 7 kn (a ship of nearly the Esso Osaka's form: C_b 0.81
    against 0.83, L/B 5.5 against 6.1), between the two.  Tolerance: the band the two readings of the trials span,
    widened by 0.05 either way."""
    ratio = kvlcc2_shallow[1.2][0] / kvlcc2_shallow[1.5][0]
    assert 1.31 - 0.05 <= ratio <= 1.47 + 0.05


def test_first_overshoot_falls_monotonically_as_the_water_gets_shallow(
        kvlcc2_shallow: dict[float, tuple[float, float]]) -> None:
    """Trend: shallow water makes the ship more course-stable (Y'_v, N'_r grow), so the 10/10 first overshoot
    falls monotonically from h/T 4.2 to 1.2."""
    os1 = [kvlcc2_shallow[h][1] for h in (4.2, 2.0, 1.5, 1.3, 1.2)]
    assert all(b < a for a, b in itertools.pairwise(os1)), os1


# ------------------------------------------------------------------ squat and UKC
@pytest.mark.parametrize("speed", [2.0, 4.0, 6.0])
def test_straight_run_squat_is_the_romisch_closed_form(speed: float) -> None:
    """Oracle: Romisch (1989) closed form S = C_V (10 C_b B/L)^2 0.155 sqrt(h/T) T (bow) at the run's speed
    through the water, to 1e-12: the time series of a straight open-loop run at self-propulsion."""
    env = _water(1.3 * TANKER.draft)
    sim = Simulator(TANKER, env, record=False)
    vc = sw.shallow_water_vessel(TANKER, env.water_depth)
    n = vc.self_propulsion_rev_s(speed)
    sim.reset(ShipState(u=speed, propeller=n))
    lf, _ = sim.run(np.zeros(600), np.full(600, n))
    bow, stern, ukc = np.empty(lf.size), np.empty(lf.size), np.empty(lf.size)
    from shipsim.simulator import squat_series

    squat_series(lf, 0.0, sim.dt, sim.params.vessel, sim.params.environment, bow, stern, ukc)
    h, T = env.water_depth, TANKER.draft
    v_cr = 0.58 * ((h / T) * (TANKER.L_pp / TANKER.beam)) ** 0.125 * math.sqrt(9.80665 * h)
    for i in (0, 300, 600):
        r = float(np.hypot(lf["u"][i], lf["v"][i])) / v_cr
        cv = 8.0 * r * r * ((r - 0.5) ** 4 + 0.0625)
        k = 0.155 * math.sqrt(h / T) * T
        c_f = (10.0 * TANKER.block_coefficient * TANKER.beam / TANKER.L_pp) ** 2
        assert bow[i] == pytest.approx(cv * c_f * k, rel=1e-12)
        assert stern[i] == pytest.approx(cv * k, rel=1e-12)
        assert ukc[i] == pytest.approx(h - T - max(bow[i], stern[i]), rel=1e-12)
    assert bow[0] > stern[0] > 0.0  # a full-form ship (C_b > 0.7) squats by the bow (Barrass, PIANC)


@pytest.mark.parametrize(("ship", "h_t", "knots"), [("kvlcc2", 1.2, 7.0), ("kvlcc2", 1.5, 15.5),
                                                      ("tanker_l186", 1.5, 10.0), ("tanker_l186", 1.2, 8.0)])
def test_romisch_against_icorels_within_the_published_spread(ship: str, h_t: float, knots: float) -> None:
    """Oracle: ICORELS (1980) bow squat 2.4 (vol/L^2) F_nh^2/sqrt(1 - F_nh^2) in unrestricted water.  Tolerance:
    a factor 1.5 either way; the PIANC formulas for the same ship and channel differ by that much (Briggs 2009,
    PIANC 2014 section 3: 'no one formula works best', spreads of 30-50 % between them)."""
    v = load_vessel(ship)
    h, speed = h_t * v.draft, knots * KNOT
    bow, _ = sw.romisch_squat(sw.squat_params(v, h), speed)
    icorels = sw.icorels_bow_squat(v, h, speed)
    assert 1.0 / 1.5 < bow / icorels < 1.5, (bow, icorels)


def test_romisch_canal_against_barrass_within_the_published_spread() -> None:
    """Oracle: Barrass (1979) maximum squat in a canal, C_b (A_s/(A_c - A_s))^(2/3) V_kn^2.08 / 30; a vertical-wall
    channel 250 m wide, tanker at h/T 1.3, 8 and 10 kn.  Tolerance: a factor 1.5 (as above).  The canal squats
    more than unrestricted water (the blockage lowers Romisch's critical speed)."""
    h = 1.3 * TANKER.draft
    env = _water(h, banks={"centreline": [[0, 0], [10000, 0]], "width": 250.0})
    sq = sw.squat_params(TANKER, h, env.channel_area, env.channel_surface_width)
    for knots in (8.0, 10.0):
        bow, _ = sw.romisch_squat(sq, knots * KNOT)
        barrass = sw.barrass_max_squat(TANKER, env.channel_area, knots * KNOT)
        assert 1.0 / 1.5 < bow / barrass < 1.5, (knots, bow, barrass)
        assert bow > sw.romisch_squat(sw.squat_params(TANKER, h), knots * KNOT)[0]


def test_a_run_that_would_ground_stops_with_status_grounded() -> None:
    """Oracle: UKC = h - T - squat <= 0.  The tanker at 14 kn in h/T 1.1 (0.85 m of water under the keel) squats
    ~1.9 m: the first step grounds; at 6 kn it sails.  What was computed is kept."""
    env = _water(1.1 * TANKER.draft)
    sim = Simulator(TANKER, env, record=True)
    sim.reset(ShipState(u=3.0, propeller=0.6))
    sim.step(0.0, 0.6)  # slow: fine
    sim.set_lf_state(ShipState(u=14.0 * KNOT, propeller=1.2))
    with pytest.raises(SimulationDivergedError, match="grounded"):
        sim.step(0.0, 1.2)
    assert sim.status is RunStatus.GROUNDED and len(sim.history) == 2
    sim.reset(ShipState(u=14.0 * KNOT, propeller=1.2))
    lf, _ = sim.run(np.zeros(50), np.full(50, 1.2))
    assert sim.status is RunStatus.GROUNDED and np.isfinite(lf["x"][0]) and np.isnan(lf["x"][1])


def test_closed_loop_run_grounds_and_reports_ukc_min() -> None:
    """A closed-loop scenario (case 1's tanker and waypoints, up to 5 m/s) in 9 m of water (UKC 0.5 m): it grounds as it
    speeds up, with status grounded, the time series so far, finite ukc_m and ukc_min_m in the metrics; the same
    case in 14 m finishes with ukc_min_m = min(ukc_m) > 0."""
    from shipsim.run import run_scenario
    from shipsim.scenario import case_scenario, scenario_from_dict

    base = case_scenario(1).model_dump(mode="json")
    for depth, status in ((9.0, RunStatus.GROUNDED), (14.0, RunStatus.FINISHED)):
        env = {**load_environment("calm").model_dump(mode="json"), "water_depth": depth}
        sc = scenario_from_dict({**base, "environment": env}, "test")
        res = run_scenario(sc)
        ukc = res.timeseries["ukc_m"].to_numpy()
        assert res.status is status and np.all(np.isfinite(ukc))
        assert res.metrics["ukc_min_m"] == pytest.approx(float(ukc.min()))
        assert res.metrics["ukc_min_m"] > 0.0  # the grounding step itself is not kept


def test_deep_water_runs_have_nan_squat_and_no_ukc_min() -> None:
    from shipsim.run import run_scenario
    from shipsim.scenario import case_scenario

    res = run_scenario(case_scenario(1))
    assert res.timeseries[["sinkage_bow_m", "sinkage_stern_m", "ukc_m"]].isna().all().all()
    assert res.metrics["ukc_min_m"] is None


# ------------------------------------------------------------------ bad input
def test_depth_below_the_draught_is_an_error_naming_the_field() -> None:
    with pytest.raises(InputError, match=r"water_depth = 20 m must be above the vessel's draught 20.8 m"):
        Simulator(KVLCC2, _water(20.0))
    with pytest.raises(InputError, match=r"water_depth"):
        turning_circle(KVLCC2, 35.0, depth=15.0)
    with pytest.raises(InputError, match=r"depth must be a finite water depth > 0 m"):
        turning_circle(KVLCC2, 35.0, depth=-3.0)


def test_a_channel_narrower_than_the_beam_is_an_error() -> None:
    env = _water(30.0, banks={"centreline": [[0, 0], [1000, 0]], "width": 50.0})
    with pytest.raises(InputError, match=r"banks.width = 50 m must be above the vessel's beam 58 m"):
        Simulator(KVLCC2, env)


def test_a_bank_line_crossing_itself_is_an_error() -> None:
    with pytest.raises(ConfigError, match=r"centreline: the line crosses itself"):
        _water(30.0, banks={"centreline": [[0, 0], [1000, 0], [1000, 500], [500, -500]], "width": 200.0})
    with pytest.raises(ConfigError, match=r"port bank line .* crosses itself"):  # a hairpin too tight for 400 m
        _water(30.0, banks={"centreline": [[0, 0], [1000, 0], [0, 100]], "width": 400.0})
    with pytest.raises(ConfigError, match=r"slope"):
        _water(30.0, banks={"centreline": [[0, 0], [1000, 0]], "width": 400.0, "bank": "sloped"})


def test_leaving_the_methods_ranges_is_a_reported_warning() -> None:
    """The tanker's B/T 3.79 is outside Huuska/Guliev's 2.19-3.5; a speed at Romisch's critical speed and h/T
    below 1.2 are reported; each warning names the quantity and the limit."""
    w = sw.validity_warnings(TANKER, 1.1 * TANKER.draft, 9.0)
    text = "\n".join(w)
    assert "B/T = 3.788 is outside its range 2.19-3.5" in text
    assert "h/T = 1.100 is below 1.2" in text
    assert "critical speed" in text and "F_nh" in text
    assert sw.validity_warnings(TANKER, math.inf, 9.0) == []
    res = turning_circle(TANKER, 35.0, depth=1.5 * TANKER.draft)
    assert any("B/T" in m for m in res.warnings) and res.ukc_min_m > 0.0


# ------------------------------------------------------------------ CLI and study
def test_cli_maneuver_depth_json_and_table() -> None:
    runner = CliRunner()
    out = runner.invoke(app, ["maneuver", "turning", "--vessel", "kvlcc2", "--depth", "31.2", "--json"])
    assert out.exit_code == 0, out.output
    import json

    doc = json.loads(out.output)
    assert doc["water_depth_m"] == 31.2 and doc["ukc_min_m"] > 0.0
    out = runner.invoke(app, ["maneuver", "zigzag", "--vessel", "kvlcc2", "--depth", "31.2", "--plot", "/dev/null"])
    assert out.exit_code == 0 and "h/T = 1.50" in out.output, out.output
    out = runner.invoke(app, ["maneuver", "stopping", "--vessel", "kvlcc2", "--depth", "15", "--json"])
    assert out.exit_code != 0 and "water_depth" in out.output
    out = runner.invoke(app, ["maneuver", "stopping", "--vessel", "kvlcc2", "--json"])
    assert json.loads(out.output)["water_depth_m"] is None  # deep water (infinity is null in strict JSON)


def test_study_runs_sail_in_the_channel_depth_with_banks() -> None:
    from shipsim.studies.config import study_from_dict
    from shipsim.studies.plan import run_scenario

    study = study_from_dict({
        "name": "t", "runs": 2, "conditions": [{"name": "calm"}],
        "channel": {"centreline": [[0.0, 0.0], [3000.0, 0.0]], "width": 250.0, "depth": 12.0, "speed": 4.0,
                    "banks": "sloped", "bank_slope": 3.0}})
    sc, _ = run_scenario(study, 0)
    env = sc.environment
    assert env.water_depth == 12.0 and env.banks is not None and env.banks.bank == "sloped"
    assert env.channel_area == pytest.approx((250.0 + 3.0 * 12.0) * 12.0)
    with pytest.raises(ConfigError, match="bank_slope"):
        study_from_dict({**study.model_dump(mode="json"), "channel": {**study.channel.model_dump(mode="json"),
                                                                        "bank_slope": None}})


def test_per_bin_ukc_min_of_a_run() -> None:
    """Oracle: a synthetic track along the centreline with a known UKC profile; each bin's ukc_min_m is the
    smallest UKC of the steps in it; NaN (deep water) gives NaN."""
    import pandas as pd

    from shipsim.studies.config import study_from_dict
    from shipsim.studies.outcome import hull_outline, run_bins

    study = study_from_dict({
        "name": "t", "runs": 1, "bin_m": 100.0, "conditions": [{"name": "calm"}],
        "channel": {"centreline": [[0.0, 0.0], [1000.0, 0.0]], "width": 250.0, "depth": 12.0, "speed": 4.0}})
    t = np.arange(0.0, 250.0, 0.1)
    x = 4.0 * t
    ts = pd.DataFrame({"time": t, "x": x, "y": np.zeros_like(t), "theta": np.zeros_like(t),
                       "ukc_m": 3.0 - x / 1000.0})
    bins = run_bins(study, ts, hull_outline("tanker_l186"))
    expect = 3.0 - np.minimum(np.arange(10) * 100.0 + 100.0, x.max()) / 1000.0
    np.testing.assert_allclose(bins["ukc_min_m"].to_numpy(), expect, atol=2e-3)
    ts["ukc_m"] = np.nan
    assert run_bins(study, ts, hull_outline("tanker_l186"))["ukc_min_m"].isna().all()


def test_simulator_warns_when_the_ship_leaves_the_methods_ranges() -> None:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        Simulator(TANKER, _water(1.5 * TANKER.draft))
    assert any("B/T = 3.788" in str(w.message) for w in caught)


# ------------------------------------------------------------------ squat constants against the cited sources
def _romisch_p11(L: float, B: float, T: float, cb: float, h: float, V: float, g: float) -> tuple[float, float]:
    """Romisch as [P11] (PIANC On Course 142, App. A4, eqs. 7-11) prints it, transcribed literally from
    vamseeachanta/digitalmodel src/digitalmodel/hydrodynamics/parametric_hull_analysis/squat_screening.py
    (romisch_1989): Vcr = sqrt(g h) 0.58 (h L / (B T))^0.125, Cv = 8 r^2 ((r - .5)^4 + .0625),
    Cf_bow = (10 B Cb / L)^2, stern = Cv 0.155 sqrt(h/T) T, bow = stern Cf_bow."""
    critical = math.sqrt(g * h) * 0.58 * (h * L / (B * T)) ** 0.125
    r = V / critical
    cv = 8 * r**2 * ((r - 0.5) ** 4 + 0.0625)
    stern = cv * 0.155 * math.sqrt(h / T) * T
    return stern * (10 * B * cb / L) ** 2, stern


def _huuska_dvk(L: float, B: float, T: float, cb: float, h: float, V: float, s1: float, g: float) -> float:
    """Huuska/Guliev as finnishtransportagency/dvk squat/src/utils/calculations.tsx (calculateSquatHG) computes it:
    Ks = s1 > 0.03 ? 7.45 s1 + 0.76 : 1;  2.4 Ks Cb B T Fnh^2 / (L sqrt(1 - Fnh^2))."""
    ks = s1 * 7.45 + 0.76 if s1 > 0.03 else 1.0
    fnh = V / math.sqrt(g * h)
    return 2.4 * ks * cb * B * T * fnh**2 / (L * math.sqrt(1 - fnh**2))


@pytest.mark.parametrize(("ship", "h_t", "knots"), [("kvlcc2", 1.2, 7.0), ("kvlcc2", 1.5, 12.0),
                                                      ("tanker_l186", 1.3, 9.0), ("tanker_l186", 2.0, 12.0)])
def test_romisch_and_huuska_constants_are_those_of_the_cited_sources(ship: str, h_t: float, knots: float) -> None:
    """Oracle: the closed forms as the cited sources write them (literal transcriptions above), to 1e-12: the
    unrestricted Romisch squat of the kernel record and the ICORELS/Huuska-Guliev bow squat, open water (K_s = 1)
    and in a 250 m canal (K_s = 7.45 s + 0.76)."""
    v = load_vessel(ship)
    L, B, T, cb, h, V = v.L_pp, v.beam, v.draft, v.block_coefficient, h_t * v.draft, knots * KNOT
    from shipsim.conventions import G

    bow, stern = sw.romisch_squat(sw.squat_params(v, h), V)
    ref_bow, ref_stern = _romisch_p11(L, B, T, cb, h, V, G)
    assert bow == pytest.approx(ref_bow, rel=1e-12) and stern == pytest.approx(ref_stern, rel=1e-12)
    assert sw.icorels_bow_squat(v, h, V) == pytest.approx(_huuska_dvk(L, B, T, cb, h, V, 0.0, G), rel=1e-12)
    s = sw.midship_area(v) / (250.0 * h)
    assert s > 0.03
    assert sw.icorels_bow_squat(v, h, V, s) == pytest.approx(_huuska_dvk(L, B, T, cb, h, V, s, G), rel=1e-12)


def test_squat_figures_at_one_point_by_hand() -> None:
    """Oracle: [P11]'s Romisch for the tanker at h/T 1.3, 8 kn (the literal transcription above), with the
    full-form ordering bow > stern and the ship afloat at that speed."""
    v = TANKER
    from shipsim.conventions import G

    h, V = 1.3 * v.draft, 8.0 * KNOT
    ref_bow, ref_stern = _romisch_p11(v.L_pp, v.beam, v.draft, v.block_coefficient, h, V, G)
    bow, stern = sw.romisch_squat(sw.squat_params(v, h), V)
    assert (bow, stern) == (pytest.approx(ref_bow, rel=1e-12), pytest.approx(ref_stern, rel=1e-12))
    assert 0.0 < stern < bow < h - v.draft  # full form: bow squat governs, and it sails at 8 kn


def test_romisch_h_over_t_range_is_warned() -> None:
    """[B17] Table 1: Romisch's formula for 1.19 <= h/T <= 2.25; outside, a warning naming h/T and the range."""
    assert not any("Romisch" in w for w in sw.validity_warnings(TANKER, 1.5 * TANKER.draft))
    msgs = sw.validity_warnings(TANKER, 1.1 * TANKER.draft) + sw.validity_warnings(TANKER, 3.0 * TANKER.draft)
    assert sum("squat (Romisch): h/T" in w and "1.19-2.25" in w for w in msgs) == 2


# ------------------------------------------------------------------ bank effects (Vantorre et al. 2003)
def _in_range_hull() -> object:
    """The tanker with its beam and draught changed so that its ratios are inside Vantorre et al.'s regression
    (L/B 6.5, B/T 2.8, L/T 18.2, C_b as the tanker's)."""
    L = TANKER.L_pp
    B = L / 6.5
    T = B / 2.8
    return TANKER.model_copy(update={"beam": B, "draft": T, "hydrodynamic_form": None,
                                     "mass": TANKER.block_coefficient * L * B * T * TANKER.rho})


HULL_IN_RANGE = _in_range_hull()


def _vantorre_literal(vessel: object, y_b: float, h: float, u: float, thrust: float,
                      form: tuple[float, float, float] | None = None) -> tuple[float, float]:
    """Vantorre et al. (2003) written out from the transcription (scottcampbelldata/margoengine,
    packages/physics/src/ship/bank.ts @ bb82cd30751930b3ce439f3069c3a10ff3b812b2, function bankLoads with its sum):
    Y = 1/2 rho L T (u^2 S_H + V_T^2 (S_P + Fn S_HP)), N likewise with L^2 T; V_T^2 = T_P / (rho pi D^2 / 8),
    Fn = u / sqrt(9.81 L), S = sum_i sum_k (a + b ratio) y^(i) x^k, y^(1) = y_B, y^(2) = y_B |y_B|, x = T/(h - T).
    The ratios are the ship's, or those of the hull ``form`` (C_b, L/B, B/T) where given."""
    from shipsim.vessel import banks as bk

    L, B, T, cb, rho = vessel.L_pp, vessel.beam, vessel.draft, vessel.block_coefficient, vessel.rho
    D = vessel.propeller.diameter
    if form is None:
        r = {"invCB": 1 / cb, "CBLT": cb * L / T, "LT": L / T, "BT": B / T, "TL": T / L, "BL": B / L,
             "TB": T / B, "LB": L / B, "CBTL": cb * T / L, "CBTB": cb * T / B}
    else:
        c, lb, bt = form
        r = {"invCB": 1 / c, "CBLT": c * lb * bt, "LT": lb * bt, "BT": bt, "TL": 1 / (lb * bt), "BL": 1 / lb,
             "TB": 1 / bt, "LB": lb, "CBTL": c / (lb * bt), "CBTB": c / bt}
    x = T / (h - T)

    def total(rows: tuple, offset: int) -> float:
        t = 0.0
        for i in range(2):
            y = y_b if i == 0 else y_b * abs(y_b)
            for k in range(3):
                a, b, name = rows[offset + 3 * i + k]
                t += (a + b * r[name]) * y * (1 if k == 0 else x if k == 1 else x * x)
        return t

    jet2 = thrust / (rho * math.pi * D * D / 8) if thrust > 0 else 0.0
    fr = u / math.sqrt(9.81 * L)
    y = 0.5 * rho * L * T * (u * u * total(bk.HULL_TABLE, 0)
                             + jet2 * (total(bk.BOLLARD_TABLE, 0) + fr * total(bk.AHEAD_TABLE, 0)))
    n = 0.5 * rho * L * L * T * (u * u * total(bk.HULL_TABLE, 6)
                                 + jet2 * (total(bk.BOLLARD_TABLE, 6) + fr * total(bk.AHEAD_TABLE, 6)))
    return y, n


@pytest.mark.parametrize(("ship", "h_t", "y_b", "u", "thrust"), [
    ("in_range", 1.5, 0.25, 4.0, 0.0), ("in_range", 1.2, -0.4, 3.0, 3.0e5), ("kvlcc2", 1.3, 0.1, 5.0, 1.5e6),
    ("tanker_l186", 2.0, -0.2, 6.0, 8.0e5)])
def test_bank_loads_are_the_closed_form_of_the_cited_regression(ship: str, h_t: float, y_b: float, u: float,
                                                                thrust: float) -> None:
    """Oracle: the regression written out literally from its transcription (above), to 1e-12 relative: the kernel's
    precomputed sums, its sign convention and its propeller and Froude terms; with ``extrapolate`` at the ship's
    own ratios, by default at those of the nearest hull inside the range (for the shipped ships the hull forms of
    the closed-form test below)."""
    from shipsim.vessel import banks as bk

    v = HULL_IN_RANGE if ship == "in_range" else load_vessel(ship)
    h = h_t * v.draft
    forms = {"in_range": None, "kvlcc2": (v.block_coefficient, 6.0, 17.8 / 6.0),
             "tanker_l186": (v.block_coefficient, 6.0, 3.0)}
    for extrapolate, form in ((True, None), (False, forms[ship])):
        got = bk.bank_loads(y_b, u, thrust, bk.bank_params(v, h, extrapolate=extrapolate))
        ref = _vantorre_literal(v, y_b, h, u, thrust, form)
        assert got[0] == pytest.approx(ref[0], rel=1e-12) and got[1] == pytest.approx(ref[1], rel=1e-12)


def test_the_nearest_hull_inside_the_bank_regression_s_range() -> None:
    """Oracle: closed forms of the projection in (log L/B, log B/T) onto the range (6.0 < L/B < 7.3,
    2.6 < B/T < 3.0, 17.8 < L/T < 21.5; C_b clamped to 0.56-0.84).  Tanker (L/B 5.79, B/T 3.79): both ratios
    clamp to the box's corner (6.0, 3.0), whose L/T 18.0 is inside.  KVLCC2 (L/B 5.52, B/T 2.79, L/T 15.4): the
    projection onto the line L/T = 17.8 falls at L/B 5.93, below 6.0, so the nearest point is that line's end on
    the box, (6.0, 17.8 / 6.0).  A hull inside the range is its own nearest hull, and its bank record is the same
    either way."""
    from shipsim.vessel import banks as bk

    t, k = bk.nearest_hull(TANKER), bk.nearest_hull(KVLCC2)
    assert (t.l_b, t.b_t, t.c_b) == pytest.approx((6.0, 3.0, TANKER.block_coefficient), rel=1e-9)
    d = 0.5 * (math.log(17.8) - math.log(KVLCC2.L_pp / KVLCC2.draft))
    assert math.exp(math.log(KVLCC2.L_pp / KVLCC2.beam) + d) == pytest.approx(5.934, abs=1e-3)
    assert (k.l_b, k.b_t) == pytest.approx((6.0, 17.8 / 6.0), rel=1e-9)
    full = TANKER.model_copy(update={"mass": 0.9 * TANKER.L_pp * TANKER.beam * TANKER.draft * TANKER.rho})
    assert full.block_coefficient == pytest.approx(0.9)
    assert bk.nearest_hull(full).c_b == 0.84
    f = bk.nearest_hull(HULL_IN_RANGE)
    assert (f.l_b, f.b_t) == (HULL_IN_RANGE.L_pp / HULL_IN_RANGE.beam, HULL_IN_RANGE.beam / HULL_IN_RANGE.draft)
    # bit for bit: an in-range hull (either way) and an extrapolated ship get the ratios of L, B, T as before
    for v, extrapolate in ((HULL_IN_RANGE, False), (HULL_IN_RANGE, True), (TANKER, True), (KVLCC2, True)):
        L, B, T, cb = v.L_pp, v.beam, v.draft, v.block_coefficient
        assert bk.hull_ratios(v, extrapolate) == {
            "invCB": 1.0 / cb, "CBLT": cb * L / T, "LT": L / T, "BT": B / T, "TL": T / L, "BL": B / L,
            "TB": T / B, "LB": L / B, "CBTL": cb * T / L, "CBTB": cb * T / B}


@pytest.mark.parametrize("ship", ["tanker_l186", "kvlcc2"])
@pytest.mark.parametrize("h_t", [1.3, 1.5, 2.0])
def test_the_shipped_ships_are_drawn_toward_a_bank_with_bow_out_moment(ship: str, h_t: float) -> None:
    """Oracle: the sign the paper measured on all its hulls above h/T about 1.25 (the transcription: the hull's
    force attracts the ship to the bank, its moment turns the bow away), for the shipped ships 1 B and 2 B from one
    wall (at h/T 1.3 only 1 B: at 2 B both nearest hulls' attraction is +0.0001 in Y', too close to zero to be a
    check of a sign), 4 m/s, without thrust and with the ship's own thrust at 4 m/s in that depth (the self-propulsion
    thrust of its shallow-water resistance, 2.0-2.2e5 N for the tanker, 1.8-2.0e6 N for KVLCC2).  With that thrust
    the regression's propeller part turns KVLCC2's moment bow-IN at h/T 2.0 (1 B off from 6.6e5 N): held below as
    a reversal, so that a change of it is seen.  Extrapolated to the tanker's own ratios the regression pushes
    it away from the bank instead (which is why the nearest hull inside the range is used).  At h/T 1.5 a simulated
    straight run, against the same run in open water of that depth, ends nearer the bank (midship and stern) and
    yawed away from it."""
    from shipsim.vessel import banks as bk

    v = load_vessel(ship)
    h = h_t * v.draft
    bp = bk.bank_params(v, h)
    shallow = sw.shallow_water_vessel(v, h)
    own_thrust = shallow.resistance(4.0) / (1.0 - shallow.propeller.t_P)
    for d in (1.0, 2.0) if h_t >= 1.5 else (1.0,):
        for thrust in (0.0, own_thrust):
            y, n = bk.bank_loads(0.5 / d, 4.0, thrust, bp)
            bow_in = ship == "kvlcc2" and h_t == 2.0 and thrust > 0.0  # the propeller part's reversal, above
            assert y > 0.0 and (n > 0.0 if bow_in else n < 0.0), (d, thrust, y, n)
    if ship == "tanker_l186":
        y, _ = bk.bank_loads(0.5, 4.0, 0.0, bk.bank_params(v, h, extrapolate=True))
        assert y < 0.0
    if h_t == 1.5:  # 2 B from the starboard wall of a 20 B channel, bank to the south (interface frame: y north,
        # r positive to port)
        lf, open_water = _run_beside_the_south_bank(v, h)
        assert lf["y"][-1] < open_water["y"][-1] and lf["r"][-1] > open_water["r"][-1]
        assert _stern_y(lf, v.L_pp) < _stern_y(open_water, v.L_pp)


def _stern_y(lf: np.ndarray, length: float) -> float:
    """The north coordinate (m) of the aft perpendicular at the end of an LF record (midship minus L/2 along the
    heading)."""
    return float(lf["y"][-1] - 0.5 * length * math.sin(lf["theta"][-1]))


def _run_beside_the_south_bank(v: object, h: float) -> tuple[np.ndarray, np.ndarray]:
    """10 s of a straight run at 4 m/s, rudder amidships, 2 B from the south wall of a 20 B channel along +x, and
    the same run in open water of depth ``h`` (m): the two LF records."""
    B = v.beam
    n_sp = sw.shallow_water_vessel(v, h).self_propulsion_rev_s(4.0)
    out = []
    for env in (_water(h, banks={"centreline": [[-5000.0, 0.0], [50000.0, 0.0]], "width": 20.0 * B}), _water(h)):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            sim = Simulator(v, env, record=False)
        sim.reset(ShipState(y=-8.0 * B, u=4.0, propeller=n_sp))
        out.append(sim.run(np.zeros(100), np.full(100, n_sp))[0])
    return out[0], out[1]


def _channel(offset: float, width: float, depth: float, heading_east: bool = True) -> tuple[object, float]:
    """A straight vertical-wall channel along +x (centreline y = 0) and the y_B of a ship at y = ``offset``."""
    from shipsim.vessel import banks as bk

    env = _water(depth, banks={"centreline": [[-5000.0, 0.0], [50000.0, 0.0]], "width": width})
    seg = centreline_segments(env.banks.centreline)
    c = 1.0 if heading_east else -1.0
    return env, bk.bank_distance_parameter(0.0, offset, c, 0.0, seg, 0.5 * width, 0.5 * HULL_IN_RANGE.beam)


@pytest.mark.parametrize("h_t", [1.3, 1.5, 2.0])
def test_a_ship_parallel_to_one_bank_is_drawn_toward_it_with_bow_out_moment(h_t: float) -> None:
    """Oracle: the regression's sign (the transcription: 'the hull's force attracts the ship to the bank above h/T
    about 1.25 ... and its moment turns the bow away'), for a hull inside its range 2 B from the starboard wall of a
    channel 20 B wide (the port wall 18 B away): Y to starboard (toward the bank), N bow to port (away), with the
    propeller at a typical thrust too; heading the other way the same bank is to port and both signs flip.  In a
    simulated straight run the ship then gains sway velocity toward the bank and yaws away from it."""
    from shipsim.vessel import banks as bk

    v, B = HULL_IN_RANGE, HULL_IN_RANGE.beam
    h = h_t * v.draft
    _, y_b = _channel(-(10.0 * B - 2.0 * B), 20.0 * B, h)
    assert y_b == pytest.approx(0.5 * B * (1 / (2 * B) - 1 / (18 * B)))
    bp = bk.bank_params(v, h)
    for thrust in (0.0, 2.0e5):
        y, n = bk.bank_loads(y_b, 4.0, thrust, bp)
        assert y > 0.0 and n < 0.0, (thrust, y, n)
    _, y_b_west = _channel(-(10.0 * B - 2.0 * B), 20.0 * B, h, heading_east=False)
    assert y_b_west == pytest.approx(-y_b)
    y, n = bk.bank_loads(y_b_west, 4.0, 0.0, bp)
    assert y < 0.0 and n > 0.0
    # the simulated run: interface frame (v positive to port, r positive to port), starboard bank to the south;
    # against the same run in open water its stern ends nearer the bank and the ship yawed away from it, and at
    # h/T 1.5 and 2 the midship too (at 1.3 the bow-out yaw has carried midship 2 cm away by the end of the 10 s)
    lf, open_water = _run_beside_the_south_bank(v, h)
    assert lf["v"][-1] < 0.0 and lf["r"][-1] > open_water["r"][-1] and lf["r"][-1] > 0.0
    assert _stern_y(lf, v.L_pp) < _stern_y(open_water, v.L_pp)
    if h_t >= 1.5:
        assert lf["y"][-1] < open_water["y"][-1]


def test_on_the_centreline_of_a_symmetric_channel_the_net_force_is_zero() -> None:
    """Oracle: symmetry, y_B = (B/2)(1/y_s - 1/y_p) = 0, so Y = N = 0 exactly; a straight run on the centreline is
    the same bit for bit as in open water of the same depth (the squat record aside, which the motion does not
    use)."""
    from shipsim.vessel import banks as bk

    v = HULL_IN_RANGE
    h = 1.3 * v.draft
    env, y_b = _channel(0.0, 6.0 * v.beam, h)
    assert y_b == 0.0 and bk.bank_loads(y_b, 4.0, 2.0e5, bk.bank_params(v, h)) == (0.0, 0.0)
    n_sp = sw.shallow_water_vessel(v, h).self_propulsion_rev_s(4.0)
    runs = []
    for e in (env, _water(h)):
        sim = Simulator(v, e, record=False)
        sim.reset(ShipState(u=4.0, propeller=n_sp))
        runs.append(sim.run(np.zeros(200), np.full(200, n_sp))[0])
    assert np.array_equal(runs[0], runs[1])


def test_bank_force_grows_as_the_distance_falls_and_the_moment_as_h_over_t_falls() -> None:
    """Oracle: the regression's trends for the in-range hull, 4 m/s, no thrust: at h/T 1.5 the attraction Y and
    the bow-out moment -N grow monotonically as the distance to the (one) bank falls from 5 B to 1 B; at 1.5 B the
    moment grows monotonically as h/T falls from 2.0 to 1.1.  The sway force does NOT grow as h/T falls: the
    regression's attraction weakens and turns into repulsion at the smallest clearances (here between h/T 1.2 and
    1.1), the published behaviour the transcription states ('attracts the ship to the bank above h/T about 1.25
    and repels it below')."""
    from shipsim.vessel import banks as bk

    v, B = HULL_IN_RANGE, HULL_IN_RANGE.beam
    bp = bk.bank_params(v, 1.5 * v.draft)
    loads = [bk.bank_loads(0.5 / d, 4.0, 0.0, bp) for d in (5.0, 3.0, 2.0, 1.5, 1.0)]
    assert all(b[0] > a[0] > 0.0 and b[1] < a[1] < 0.0 for a, b in itertools.pairwise(loads)), loads
    by_depth = [bk.bank_loads(0.5 / 1.5, 4.0, 0.0, bk.bank_params(v, ht * v.draft))
                for ht in (2.0, 1.5, 1.3, 1.2, 1.1)]
    assert all(b[1] < a[1] < 0.0 for a, b in itertools.pairwise(by_depth)), by_depth
    assert by_depth[0][0] > by_depth[1][0] > by_depth[2][0] > by_depth[3][0] > 0.0 > by_depth[4][0]
    assert B > 0.0


def test_bank_force_of_the_hull_goes_with_the_speed_squared() -> None:
    """Oracle: Y_H, N_H proportional to u^2 (1/2 rho L T u^2 S), exactly; the propeller's part with V_T^2, i.e. with
    the thrust, at fixed speed."""
    from shipsim.vessel import banks as bk

    bp = bk.bank_params(HULL_IN_RANGE, 1.4 * HULL_IN_RANGE.draft)
    y1, n1 = bk.bank_loads(0.3, 2.0, 0.0, bp)
    y2, n2 = bk.bank_loads(0.3, 6.0, 0.0, bp)
    assert y2 == pytest.approx(9.0 * y1, rel=1e-12) and n2 == pytest.approx(9.0 * n1, rel=1e-12)
    yp1 = bk.bank_loads(0.3, 3.0, 1.0e5, bp)[0] - bk.bank_loads(0.3, 3.0, 0.0, bp)[0]
    yp2 = bk.bank_loads(0.3, 3.0, 3.0e5, bp)[0] - bk.bank_loads(0.3, 3.0, 0.0, bp)[0]
    assert yp2 == pytest.approx(3.0 * yp1, rel=1e-9)


def test_no_bank_force_beyond_the_ends_of_the_channel_and_the_distances_floor_at_half_beam() -> None:
    from shipsim.vessel import banks as bk

    seg = centreline_segments([[0.0, 0.0], [1000.0, 0.0], [2000.0, 500.0]])
    hb = 10.0
    assert bk.bank_distance_parameter(-50.0, 30.0, 1.0, 0.0, seg, 100.0, hb) == 0.0
    assert bk.bank_distance_parameter(3000.0, 1500.0, 1.0, 0.0, seg, 100.0, hb) == 0.0
    assert bk.bank_distance_parameter(500.0, 30.0, 1.0, 0.0, seg, 100.0, hb) == pytest.approx(
        hb * (1 / 130.0 - 1 / 70.0))
    # through the port wall: that distance is floored at B/2, so |y_B| <= 1
    assert bk.bank_distance_parameter(500.0, 150.0, 1.0, 0.0, seg, 100.0, hb) == pytest.approx(hb * (1 / 250 - 1 / hb))


def test_bank_regression_range_is_warned_for_the_shipped_ships() -> None:
    """The transcription's range (0.56 < C_b < 0.84, 6.0 < L/B < 7.3, 2.6 < B/T < 3.0, 17.8 < L/T < 21.5,
    h/T > 1.07): both shipped ships are outside it (warned, naming the nearest hull inside it, whose force is
    used); the in-range hull is not;
    a sloped bank is warned as a wall at its toe."""
    from shipsim.vessel import banks as bk

    assert bk.range_warnings(HULL_IN_RANGE, 1.5 * HULL_IN_RANGE.draft, "vertical") == []
    k = bk.range_warnings(KVLCC2, 1.5 * KVLCC2.draft, "vertical")
    assert any("L/B = 5.517" in w for w in k) and any("L/T = 15.385" in w for w in k)
    assert all("nearest hull inside the range (C_b 0.810, L/B 6.000, B/T 2.967, L/T 17.800)" in w for w in k)
    assert any("B/T = 3.788" in w for w in bk.range_warnings(TANKER, 1.5 * TANKER.draft, "sloped"))
    assert any("toe" in w for w in bk.range_warnings(HULL_IN_RANGE, 1.5 * HULL_IN_RANGE.draft, "sloped"))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        Simulator(KVLCC2, _water(1.5 * KVLCC2.draft,
                                 banks={"centreline": [[0.0, 0.0], [9000.0, 0.0]], "width": 400.0}))
    assert any("Vantorre" in str(w.message) and "L/B" in str(w.message) for w in caught)
