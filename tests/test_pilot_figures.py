"""The pilot's figures of issue 19 (recovery, limit cycles, overspeed) on hand-made tracks with closed-form answers,
and the generated scenarios: seeded, feasible by their stated rules, and sailed through ``shipsim cases``.

Oracles: hand-computed distances and durations of synthetic tracks; the rules of the generator recomputed from the
scenario it returns (its legs, speeds and environment) with the physics functions the rules name; the CLI's JSON
against a direct :func:`run_scenario` of the same scenario.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from shipsim.cli import app
from shipsim.environment import environment_from_dict
from shipsim.generated import MAX_CROSS_CURRENT, MAX_STEADY_RUDDER, generated_scenario
from shipsim.identification import default_speed, identify_manoeuvring
from shipsim.metrics import limits, path_frame, recovery
from shipsim.run import run_scenario
from shipsim.steady import straight_course
from shipsim.vessel import load_vessel

BEAM = 32.0


def test_path_frame_gives_chainage_and_signed_offset_on_an_l_shaped_route() -> None:
    wp = np.array([[0.0, 0.0, 4.0], [1000.0, 0.0, 4.0], [1000.0, 1000.0, 4.0]])
    ch, off = path_frame(wp, np.array([300.0, 300.0, 1100.0, 990.0]), np.array([20.0, -15.0, 600.0, 400.0]))
    assert ch == pytest.approx([300.0, 300.0, 1600.0, 1400.0])
    # left of the direction of travel is positive: north of the first leg, west of the second
    assert off == pytest.approx([20.0, -15.0, -100.0, 10.0])


def test_recovery_of_a_start_off_track() -> None:
    """A ship starting 100 m left of a straight path, crossing it at x = 500 m, swinging 30 m past it to x = 700 m
    and then staying within 5 m: overshoot 30 m, settled (|offset| < B/2 = 16 m for good) from the first sample
    after the swing's last point beyond 16 m."""
    x = np.arange(0.0, 2001.0, 10.0)
    off = np.where(x < 500.0, 100.0 * (1.0 - x / 500.0), 0.0)
    swing = (x >= 500.0) & (x <= 700.0)
    off[swing] = -30.0 * np.sin(math.pi * (x[swing] - 500.0) / 200.0)
    off[x > 700.0] = 5.0 * np.sin(x[x > 700.0] / 50.0)
    out = recovery(x, off, BEAM)
    assert out["overshoot_m"] == pytest.approx(30.0)
    last_out = x[np.nonzero(np.abs(off) >= 16.0)[0][-1]]
    assert out["settle_distance_m"] == pytest.approx(last_out + 10.0)
    after = x >= last_out + 10.0
    assert out["cte_path_settled_mean_m"] == pytest.approx(float(np.mean(np.abs(off[after]))))


def test_recovery_of_a_track_that_never_leaves_or_never_returns() -> None:
    x = np.linspace(0.0, 1000.0, 101)
    calm = recovery(x, np.full_like(x, 3.0), BEAM)
    assert calm == {"settle_distance_m": 0.0, "overshoot_m": 0.0, "cte_path_settled_mean_m": pytest.approx(3.0)}
    lost = recovery(x, np.linspace(0.0, 200.0, 101), BEAM)
    assert lost["settle_distance_m"] is None and lost["cte_path_settled_mean_m"] is None


def test_limits_count_a_rudder_hard_over_longer_than_the_nomoto_time_and_an_overspeed() -> None:
    t = np.arange(0.0, 1000.0, 0.1)
    lim = math.radians(35.0)
    rudder = np.zeros_like(t)
    rudder[(t >= 200.0) & (t < 350.0)] = lim  # 150 s hard over
    rudder[t >= 900.0] = -lim  # hard over when the run ends: not a cycle
    speed = np.full_like(t, 4.0)
    speed[t < 30.0] = 6.0  # the first minute does not count
    out = limits(t, rudder, speed, np.full_like(t, 4.0), lim, nomoto_T=100.0, ended=True)
    assert out["rudder_at_limit_max_s"] == pytest.approx(150.0, abs=0.2)
    assert out["limit_cycle"] is True and out["overspeed"] is False
    assert out["speed_ratio_max"] == pytest.approx(1.0)
    assert limits(t, rudder, speed, np.full_like(t, 4.0), lim, nomoto_T=160.0, ended=True)["limit_cycle"] is False
    speed[(t > 500.0) & (t < 510.0)] = 4.7  # 17.5 % over
    fast = limits(t, rudder, speed, np.full_like(t, 4.0), lim, nomoto_T=160.0, ended=True)
    assert fast["overspeed"] is True and fast["speed_ratio_max"] == pytest.approx(4.7 / 4.0)


def test_generated_scenarios_are_seeded() -> None:
    a, b = generated_scenario(10003), generated_scenario(10003)
    assert a.model_dump() == b.model_dump()
    assert generated_scenario(10004).model_dump() != a.model_dump()
    with pytest.raises(ValueError, match="seed"):
        generated_scenario(-1)


@pytest.mark.parametrize("seed", range(10000, 10008))
def test_generated_scenarios_keep_their_stated_rules(seed: int) -> None:
    """The module docstring's rules, recomputed from the scenario: speed, legs and turns, current, waves, wind."""
    sc = generated_scenario(seed)
    v = load_vessel(sc.vessel)
    env = sc.environment_config()
    h = env.water_depth
    wp = np.asarray(sc.waypoint_array())
    speed = float(wp[1, 2])
    assert 3.0 - 1e-9 <= speed <= 5.0 + 1e-9 or speed == pytest.approx(default_speed(v, h))
    assert speed <= default_speed(v, h) + 1e-9
    legs = np.diff(wp[:, :2], axis=0)
    assert 2 <= len(legs) <= 6
    chis = np.arctan2(legs[:, 1], legs[:, 0])
    turns = [abs(math.remainder(chis[i + 1] - chis[i], 2.0 * math.pi)) for i in range(len(chis) - 1)]
    assert all(math.radians(10.0) - 1e-9 <= t <= math.radians(90.0) + 1e-9 for t in turns)
    R = identify_manoeuvring(v, h, round(speed, 2)).R_turn
    tangent = [R * math.tan(t / 2.0) for t in turns]
    for i, leg in enumerate(np.hypot(legs[:, 0], legs[:, 1])):
        need = (tangent[i - 1] if i > 0 else 0.0) + (tangent[i] if i < len(tangent) else 0.0)
        assert leg >= need + 3.0 * v.L_pp - 1e-6
    assert env.current.speed <= min(1.5, MAX_CROSS_CURRENT * speed) + 1e-12
    assert env.waves.height <= min(2.5, 0.4 * h) + 1e-12
    windy = environment_from_dict({"water_depth": h, "wind": env.wind.model_dump(mode="json")}, "check")
    if env.wind.speed >= 0.5:
        worst = max(abs(straight_course(v, windy, speed, heading=float(c)).rudder_deg) for c in chis)
        assert worst <= math.degrees(MAX_STEADY_RUDDER * v.rudder.max_angle) + 1e-6
    if env.waves.height > 0.0:  # the wind and the waves' mean drift together (seed 10005's sea is scaled by it)
        sea = environment_from_dict({"water_depth": h, "wind": env.wind.model_dump(mode="json"),
                                     "waves": env.waves.model_dump(mode="json")}, "check")
        steady = [straight_course(v, sea, speed, heading=float(c)) for c in chis]
        assert all(s.converged for s in steady)
        assert max(abs(s.rudder_deg) for s in steady) <= math.degrees(MAX_STEADY_RUDDER * v.rudder.max_angle) + 1e-6
    # started on the steady crab: the velocity through the water is the set speed
    c = env.current
    u_w = sc.initial.u - c.speed * math.cos(c.direction - sc.initial.theta)
    v_w = sc.initial.v - c.speed * math.sin(c.direction - sc.initial.theta)
    assert math.hypot(u_w, v_w) == pytest.approx(speed, rel=1e-9)


def test_cases_generated_prints_each_scenario_as_a_direct_run_gives_it() -> None:
    res = CliRunner().invoke(app, ["cases", "--suite", "generated", "--count", "2", "--seed", "10000", "--json"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert [c["case"] for c in doc["cases"]] == ["generated_10000", "generated_10001"]
    direct = run_scenario(generated_scenario(10000)).metrics
    row = doc["cases"][0]
    assert row["runs"] == 1  # each generated scenario is one draw
    for key in ("cte_path_mean", "overshoot_m", "settle_distance_m", "success_path"):
        assert row[key] == pytest.approx(direct[key]) if isinstance(direct[key], float) else row[key] == direct[key]
    assert row["limit_cycle_runs"] == int(direct["limit_cycle"]) and row["overspeed_runs"] == int(direct["overspeed"])
    s = doc["summary"]
    assert s["cases"] == 2 and s["success_path"] == sum(bool(c["success_path"]) for c in doc["cases"])
