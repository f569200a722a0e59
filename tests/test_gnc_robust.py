"""The robust autopilot profile (issue 9): identification, observer, heading and speed control, route smoothing,
the metrics that cannot be gamed, and the profile/suite selection.

Oracles, one per group (each test says which it uses):

- identification: the simulator's own open-loop 10 deg rudder step, replayed through the identified first-order
  Nomoto model (exact discretisation, independent of the least-squares fit inside ``identify_manoeuvring``);
- observer: the simulator's LOW-FREQUENCY state (``Simulator.lf_record``, without the wave motion the sensors see)
  on a straight run in the ``main`` environment (current, wind, waves) with GPS/IMU noise on;
- heading control: the sign convention of docs/conventions.md (positive rudder turns to port) and a closed-loop
  heading step with the simulator in calm water;
- route smoothing: plane geometry (tangency, continuity, radius) of the segment table and the case 10 geometry;
- speed control: the desired speed of the waypoint table and the vessel file's propeller limit;
- metrics: the monograph guidance's waypoint manager (``gnc.guidance.guidance_step``) fed the same positions,
  shapely's point-to-polyline distance, and numpy on the run's own time series;
- profiles: the allowed names (``scenario.AUTOPILOT_PROFILES``) and the suite's files on disk.

Runtime: about 30 s on two slow cores (one 3600 s Python-stepped run for the observer, the rest compiled or short).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from shipsim.cli import app
from shipsim.conventions import wrap_pi
from shipsim.environment import load_environment
from shipsim.errors import ConfigError
from shipsim.gnc.monograph.guidance import GUIDANCE_STATE_DTYPE, GuidanceParams, guidance_step
from shipsim.gnc.robust import RobustAutopilot
from shipsim.gnc.robust.heading import HeadingController, HeadingParams
from shipsim.gnc.robust.observer import ObserverParams, ShipObserver
from shipsim.gnc.robust.path import (
    SEG_CHI,
    SEG_CX,
    SEG_CY,
    SEG_DIR,
    SEG_KIND,
    SEG_LEN,
    SEG_R,
    SEG_SWEEP,
    SEG_X0,
    SEG_X1,
    SEG_Y0,
    SEG_Y1,
    PathGuidance,
    PathParams,
    route_feasibility,
    smooth_route,
)
from shipsim.gnc.sensors import SensorParams
from shipsim.identification import DT, STEP_RUDDER, identify_manoeuvring
from shipsim.metrics import METRIC_STATE_DTYPE, metric_progress, path_distance
from shipsim.run import LiveRun, route_warnings
from shipsim.scenario import (
    AUTOPILOT_PROFILES,
    case_scenario,
    load_scenario,
    scenario_from_dict,
    suite_files,
    with_autopilot,
)
from shipsim.simulator import Simulator
from shipsim.state import ShipState
from shipsim.vessel import load_vessel

VESSELS = ("tanker_l186", "kvlcc2")
runner = CliRunner()


def _straight(vessel: str, environment: str, *, noise: bool, u0: float, u_d: float, time_limit_s: float,
              profile: str = "robust"):  # type: ignore[no-untyped-def]
    """A one-leg scenario 20 km east (a straight run)."""
    return scenario_from_dict({
        "name": f"straight_{vessel}", "vessel": vessel, "environment": environment, "sensor_noise": noise,
        "time_limit_s": time_limit_s, "initial": {"u": u0}, "waypoints": [{"x": 20000.0, "y": 0.0, "speed": u_d}],
        "autopilot": {"profile": profile},
    })


# ------------------------------------------------------------------------------------------ identification
@pytest.mark.parametrize("vessel", VESSELS)
def test_identified_nomoto_model_reproduces_the_simulators_rudder_step(vessel: str) -> None:
    """Oracle: the simulator's own 10 deg rudder step (calm deep water, service speed, self-propulsion rate held,
    the rudder moving at its rate limit) against T r' + r = K delta driven by the achieved rudder, discretised
    exactly (r[k+1] = a r[k] + (1 - a) K delta[k], a = exp(-dt/T)), over the identification's fit window."""
    v = load_vessel(vessel)
    m = identify_manoeuvring(vessel)
    for value in (m.K_prime, m.T_prime, m.R_turn_prime, m.R_min_prime, m.speed_ratio_turn, m.rev_per_speed):
        assert math.isfinite(value) and value > 0.0
    assert m.R_min < m.R_turn  # the largest rudder turns tighter than the design rudder (20 deg)
    assert (m.vessel, m.L, m.n_max) == (v.name, v.L_pp, v.propeller.max_rev_s)
    u0 = v.service_speed
    n = v.self_propulsion_rev_s(u0)
    sim = Simulator(v, load_environment("calm"), dt=DT, seed=0, record=False)
    sim.reset(ShipState(u=u0, propeller=n))
    steps = round(8.0 * v.L_pp / u0 / DT)  # the identification's fit window, about 3.5 T
    lf, _ = sim.run(np.full(steps, STEP_RUDDER), np.full(steps, n))
    r, delta = lf["r"], lf["rudder"]
    K, T = m.K(u0), m.T(u0)
    a = math.exp(-DT / T)
    model = np.zeros_like(r)
    for k in range(steps):
        model[k + 1] = a * model[k] + (1.0 - a) * K * delta[k]
    peak = float(np.abs(r).max())
    assert peak > 0.5 * K * STEP_RUDDER  # the step did turn the ship (CCW: a positive rudder turns to port)
    assert r[-1] > 0.0
    # Measured: rms residual 3.6 % (tanker) and 4.4 % (KVLCC2) of the peak yaw rate, largest 6.3 % and 7.7 %.
    # A first-order model cannot follow the ship's second-order start (the Nomoto zero) and its speed loss in the
    # turn; 6 % rms / 10 % max leaves room for re-tuned identification settings but catches a wrong K or T
    # (a 20 % error in either gives > 8 % rms).
    assert np.sqrt(np.mean((model - r) ** 2)) < 0.06 * peak
    assert np.abs(model - r).max() < 0.10 * peak


# ------------------------------------------------------------------------------------------ observer
def test_observer_estimates_the_low_frequency_state_for_a_whole_hour_with_noise_and_waves() -> None:
    """Oracle: the simulator's LF state (``Simulator.lf_record``: no wave-frequency motion) on a straight 3600 s
    run at dt 0.1 s in the ``main`` environment (current, wind, waves), GPS/IMU noise on, the robust autopilot
    closing the loop on the observer's estimate (so the observer gets the rudder of the previous step)."""
    v = load_vessel("tanker_l186")
    model = identify_manoeuvring(v)
    u0 = 4.0
    sim = Simulator(v, load_environment("main"), dt=0.1, seed=3, record=False)
    rep = sim.reset(ShipState(u=u0, propeller=v.self_propulsion_rev_s(u0)))
    ap = RobustAutopilot.from_settings(v, model, np.array([[0.0, 0.0, u0], [20000.0, 0.0, u0]]), sensor_noise=True,
                                       seed=5, dt=0.1)
    n = 36000
    err_pos = np.empty(n)
    err_theta = np.empty(n)
    err_raw = np.empty(n)
    for k in range(n):
        out = ap.step(np.array([rep.x, rep.y, rep.theta, rep.u, rep.v, rep.r]))
        lf = sim.lf_record
        assert np.all(np.isfinite(out.filtered)), f"non-finite estimate at step {k}"
        assert ap.filter.state_array["delta"][0] == out.rudder  # the model input of the next step's prediction
        err_pos[k] = math.hypot(out.filtered[0] - lf["x"], out.filtered[1] - lf["y"])
        err_theta[k] = wrap_pi(out.filtered[2] - lf["theta"])
        err_raw[k] = wrap_pi(out.sensed[2] - lf["theta"])
        rep = sim.step(out.rudder, out.propeller)
    assert not ap.filter.diverged
    assert sim.time == pytest.approx(3600.0)
    sensor = SensorParams()
    tail = slice(3000, None)  # after the first 300 s (the filter starts at the first noisy sample)
    pos_rms = float(np.sqrt(np.mean(err_pos[tail] ** 2)))
    theta_rms = float(np.sqrt(np.mean(err_theta[tail] ** 2)))
    # Measured: position error rms 0.53 m = sigma_GPS / 10.3; heading error rms 0.25 deg = sigma_heading / 12
    # (largest 0.87 deg).  Asserted: the brief's factors, sigma/3 and sigma/2, which leave room for tuning.
    assert pos_rms < sensor.sigma_x / 3.0
    assert theta_rms < sensor.sigma_theta / 2.0
    # and the estimate is far better than the raw heading it is built from (raw: about sigma_heading, 3 deg)
    assert theta_rms < 0.25 * float(np.sqrt(np.mean(err_raw[tail] ** 2)))
    # bounded over the whole hour, not only on average: no drift in the last 10 minutes
    assert err_pos[-6000:].max() < sensor.sigma_x
    assert np.abs(err_theta[-6000:]).max() < sensor.sigma_theta


def test_observer_starts_its_yaw_rate_at_zero_and_finds_a_real_turn_within_its_time_constant() -> None:
    """Oracle: a kinematic ship in a steady turn (r0 = 0.008 rad/s at 4 m/s, the rudder its Nomoto model's steady
    r0 / K), sampled with the sensor's noise.  The first estimate's yaw rate is 0, not the noisy first sample
    (module docstring); within 30 s the filter finds the turn.  Measured (three noise seeds): 0.0044-0.0052 rad/s
    after 10 s, rms error 0.0004 rad/s over 30-60 s (sigma_r / 12); asserted sigma_r / 4 and a mean within 10 %
    of r0."""
    m = identify_manoeuvring("tanker_l186")
    sp = SensorParams()
    sigma = np.array([sp.sigma_x, sp.sigma_y, sp.sigma_theta, sp.sigma_xdot, sp.sigma_ydot, sp.sigma_r])
    u, r0, dt = 4.0, 0.008, 0.1
    for seed in range(3):
        obs = ShipObserver(m, ObserverParams.from_sensor(sp, dt=dt))
        rng = np.random.default_rng(seed)
        x = y = 0.0
        th = 1.0
        est = np.empty(600)
        for k in range(600):
            obs.state_array["delta"] = r0 / m.K(u)
            z = np.array([x, y, th % (2.0 * math.pi), u, 0.0, r0]) + sigma * rng.standard_normal(6)
            est[k] = obs.step(z)[5]
            if k == 0:
                assert z[5] != 0.0 and est[0] == 0.0
            x += dt * u * math.cos(th)
            y += dt * u * math.sin(th)
            th += dt * r0
        tail = est[300:]
        assert float(np.sqrt(np.mean((tail - r0) ** 2))) < sp.sigma_r / 4.0
        assert abs(float(np.mean(tail)) - r0) < 0.1 * r0


def test_observer_divergence_flag_trips_on_a_held_gps_jump() -> None:
    """Oracle: the module docstring's rule, a position innovation above ``divergence_gate_m`` (200 m) for
    ``divergence_steps`` (100) consecutive samples; a 1 km GPS jump held, fed to the kernel directly."""
    params = ObserverParams.from_sensor(SensorParams())
    obs = ShipObserver(identify_manoeuvring("tanker_l186"), params)
    z = np.array([0.0, 0.0, 0.0, 4.0, 0.0, 0.0])
    for _ in range(50):
        z[0] += 0.4
        obs.step(z)
    assert not obs.diverged
    for i in range(params.divergence_steps):
        z[0] += 0.4
        jumped = z.copy()
        jumped[0] += 1000.0
        out = obs.step(jumped)
        assert obs.diverged == (i == params.divergence_steps - 1), f"sample {i + 1} of the jump"
    assert np.all(np.isfinite(out))
    obs.reset()
    assert not obs.diverged


def test_a_run_whose_observer_diverges_stops_as_diverged_naming_the_observer() -> None:
    """Oracle: the run status rule (``LiveRun``: a block fault ends the run ``diverged``, what was computed kept).
    The GPS jump is injected through the sensor's standard-normal stream: from step 200 on, the east draw carries
    1000 m / sigma_x, so the sensed x is 1 km off the ship."""
    live = LiveRun(_straight("tanker_l186", "main", noise=True, u0=4.0, u_d=4.0, time_limit_s=600.0), seed=0)
    sensor = live.autopilot.sensor
    real = sensor.rng
    jump_at = 200

    class JumpingStream:
        """The sensor's draws with the 1 km east jump added from step ``jump_at``."""

        def __init__(self) -> None:
            self.k = 0

        def standard_normal(self, shape: tuple[int, int]) -> np.ndarray:
            z = real.standard_normal(shape)
            rows = np.arange(self.k, self.k + shape[0])
            z[rows >= jump_at, 0] += 1000.0 / sensor.params.sigma_x
            self.k += shape[0]
            return z

    sensor.rng = JumpingStream()  # type: ignore[assignment]
    assert not live.advance(150)
    while not live.advance(10):
        pass
    res = live.result()
    assert res.status.value == "diverged"
    assert "observer" in res.message
    steps = live.autopilot.filter.params.divergence_steps
    assert live.steps == jump_at + steps  # the 100th jumped sample trips it; rows 0..299 kept
    ts = res.timeseries
    assert len(ts) == jump_at + steps and np.all(np.isfinite(ts["x_f"]))
    assert (ts["x_s"].iloc[-1] - ts["x"].iloc[-1]) > 900.0


# ------------------------------------------------------------------------------------------ heading control
def test_heading_controller_sign_follows_the_conventions() -> None:
    """Oracle: docs/conventions.md, a positive rudder turns the ship counterclockwise (theta increasing), so a
    desired heading to port of the ship (theta_d > theta) asks for a positive rudder; across 0/2pi the short way."""
    m = identify_manoeuvring("tanker_l186")
    for theta, theta_d, sign in ((1.0, 1.2, 1.0), (1.0, 0.8, -1.0), (0.05, 2 * math.pi - 0.05, -1.0),
                                 (2 * math.pi - 0.05, 0.05, 1.0)):
        hc = HeadingController(m)
        deltas = [hc.step(theta, 0.0, theta_d, 5.0) for _ in range(20)]
        assert all(sign * d > 0.0 for d in deltas), (theta, theta_d, deltas[:3])
    hc = HeadingController(m)
    assert hc.step(1.0, 0.0, 1.0, 5.0) == 0.0  # on course, no rate: no rudder


@pytest.mark.parametrize("vessel", VESSELS)
def test_closed_loop_heading_step_settles_within_one_degree(vessel: str) -> None:
    """Oracle: the simulator in calm water (LF state = the measured state), propeller held at the self-propulsion
    rate of 5 m/s, a 10 deg heading step to port; the same default settings for both ships."""
    v = load_vessel(vessel)
    hc = HeadingController(identify_manoeuvring(v), HeadingParams(dt=0.1))
    u = 5.0
    n = v.self_propulsion_rev_s(u)
    sim = Simulator(v, load_environment("calm"), dt=0.1, seed=0, record=False)
    sim.reset(ShipState(u=u, propeller=n, theta=1.0))
    target = 1.0 + math.radians(10.0)
    steps = 5000
    err = np.empty(steps)
    for k in range(steps):
        s = sim.lf_state
        err[k] = math.degrees(wrap_pi(s.theta - target))
        sim.step(hc.step(s.theta, s.r, target, s.u), n)
    t = np.arange(steps) * 0.1
    # Measured (omega_n' 2.2, ki_factor 0.3): overshoot 0.93 deg (tanker) and 0.99 deg (KVLCC2); within 1 deg for
    # good from 64 s and 106 s.  Asserted: overshoot at most 1.5 deg (15 % of the step) and within 1 deg from 300 s
    # on (about 5 T' L / U for the tanker, 4 for KVLCC2), and within 0.2 deg at 500 s (the integral, gated to
    # errors below 3 deg, is still removing KVLCC2's last 0.11 deg then; no steady offset in calm water).
    assert err.max() < 1.5
    assert np.abs(err[t >= 300.0]).max() < 1.0
    assert abs(err[-1]) < 0.2


# ------------------------------------------------------------------------------------------ route smoothing
def _check_continuous(segs: np.ndarray) -> None:
    """Position and direction continuous between consecutive segments (to 1e-6 m and rad), each arc's end point on
    its circle at the swept angle."""
    for j, seg in enumerate(segs):
        if seg[SEG_KIND] == 1.0:
            c = np.array([seg[SEG_CX], seg[SEG_CY]])
            for p in ((seg[SEG_X0], seg[SEG_Y0]), (seg[SEG_X1], seg[SEG_Y1])):
                assert math.hypot(p[0] - c[0], p[1] - c[1]) == pytest.approx(seg[SEG_R], abs=1e-6)
            a_end = math.atan2(seg[SEG_Y0] - c[1], seg[SEG_X0] - c[0]) + seg[SEG_DIR] * seg[SEG_SWEEP]
            assert seg[SEG_X1] == pytest.approx(c[0] + seg[SEG_R] * math.cos(a_end), abs=1e-6)
            assert seg[SEG_Y1] == pytest.approx(c[1] + seg[SEG_R] * math.sin(a_end), abs=1e-6)
            assert seg[SEG_LEN] == pytest.approx(seg[SEG_R] * seg[SEG_SWEEP], rel=1e-12)
        else:
            length = math.hypot(seg[SEG_X1] - seg[SEG_X0], seg[SEG_Y1] - seg[SEG_Y0])
            if length > 1e-6:
                assert math.atan2(seg[SEG_Y1] - seg[SEG_Y0], seg[SEG_X1] - seg[SEG_X0]) == pytest.approx(
                    seg[SEG_CHI], abs=1e-9)
        if j + 1 < len(segs):
            nxt = segs[j + 1]
            assert math.hypot(nxt[SEG_X0] - seg[SEG_X1], nxt[SEG_Y0] - seg[SEG_Y1]) < 1e-6, f"gap after {j}"
            chi_end = seg[SEG_CHI] + (seg[SEG_DIR] * seg[SEG_SWEEP] if seg[SEG_KIND] == 1.0 else 0.0)
            assert abs(wrap_pi(nxt[SEG_CHI] - chi_end)) < 1e-6, f"kink after segment {j}"


def _line_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    t = (b - a) / np.linalg.norm(b - a)
    d = p - a
    return abs(float(d[0] * t[1] - d[1] * t[0]))


def test_smoothed_route_with_long_legs_is_tangent_arcs_of_the_design_radius() -> None:
    """Oracle: plane geometry.  Legs of 3 km (far longer than R tan(45 deg)): each corner becomes an arc of the
    design radius tangent to both legs, its centre R from both leg lines, its tangent points R tan(|dchi|/2) from
    the corner, the lines on the legs."""
    m = identify_manoeuvring("tanker_l186")
    wp = np.array([[0.0, 0.0, 4.0], [3000.0, 0.0, 4.0], [3000.0, 3000.0, 4.0], [6000.0, 3000.0, 4.0],
                   [6000.0 + 3000.0 * math.cos(-0.5), 3000.0 * (1 + math.sin(-0.5)), 4.0]])
    pp = PathParams()
    R_design, R_feasible = pp.radius_factor * m.R_turn, pp.feasible_factor * m.R_min  # what PathGuidance uses
    segs = PathGuidance(wp, m, pp).segments
    assert segs[:, SEG_KIND].tolist() == [0, 1, 0, 1, 0, 1, 0]
    _check_continuous(segs)
    turns = [math.pi / 2, -math.pi / 2, -0.5]
    for j, seg in enumerate(segs[1::2]):
        corner, before, after = wp[j + 1, :2], wp[j, :2], wp[j + 2, :2]
        assert seg[SEG_R] == pytest.approx(R_design, rel=1e-12)
        assert seg[SEG_DIR] == math.copysign(1.0, turns[j])
        assert seg[SEG_SWEEP] == pytest.approx(abs(turns[j]), abs=1e-9)
        c = np.array([seg[SEG_CX], seg[SEG_CY]])
        assert _line_distance(c, before, corner) == pytest.approx(R_design, abs=1e-6)
        assert _line_distance(c, corner, after) == pytest.approx(R_design, abs=1e-6)
        d = R_design * math.tan(abs(turns[j]) / 2)
        assert math.dist((seg[SEG_X0], seg[SEG_Y0]), corner) == pytest.approx(d, abs=1e-6)
        assert math.dist((seg[SEG_X1], seg[SEG_Y1]), corner) == pytest.approx(d, abs=1e-6)
    for j, seg in enumerate(segs[0::2]):
        for p in (np.array([seg[SEG_X0], seg[SEG_Y0]]), np.array([seg[SEG_X1], seg[SEG_Y1]])):
            assert _line_distance(p, wp[j, :2], wp[j + 1, :2]) < 1e-6
    assert math.dist(segs[0, [SEG_X0, SEG_Y0]], wp[0, :2]) < 1e-9
    assert math.dist(segs[-1, [SEG_X1, SEG_Y1]], wp[-1, :2]) < 1e-9
    # smooth_route itself, the same table
    np.testing.assert_allclose(smooth_route(wp, R_design, R_feasible), segs, rtol=0, atol=1e-12)


def test_case10_reports_four_infeasible_turns_with_the_tanker() -> None:
    """Oracle: case 10's geometry.  200 m legs between 53-69 deg turns: two turns the same way sharing a 200 m
    leg fit at most R = 200 / (tan(69.4/2) + tan(53.1/2)) = 167.6 m, below the tanker's tightest turn."""
    sc = case_scenario(10)
    m = identify_manoeuvring(sc.vessel)
    checks = route_feasibility(sc.waypoint_array(), m)
    assert [c.waypoint for c in checks] == [1, 2, 3, 4]
    assert not any(c.feasible for c in checks)
    fit = 200.0 / (math.tan(math.radians(69.44395) / 2) + math.tan(math.radians(53.13010) / 2))
    for c in checks:
        assert c.radius_m == pytest.approx(fit, rel=1e-5)
        assert c.R_min_m == m.R_min
    assert [round(c.turn_deg, 2) for c in checks] == [69.44, 53.13, -53.13, -69.44]
    warnings = route_warnings(sc)
    assert len(warnings) == 4
    for i, w in enumerate(warnings, start=1):
        assert w.startswith(f"waypoint {i} (")
        assert "cannot be sailed" in w
    assert route_warnings(case_scenario(3)) == []  # the monograph's gentle turns are feasible


def test_route_warnings_use_the_ship_s_turning_in_the_scenario_s_depth() -> None:
    """A 90 deg turn between 450 m legs: the tanker sails it in deep water (tightest turn R_min about 1.4 L = 258 m
    < 450 m), not in 10.2 m of water (h/T 1.2), where its shallow-water coefficients (Kijima, Ankudinov) widen
    its tightest turn beyond the legs (about 530 m).  Oracle: the geometry R tan(45 deg) = R against the leg, with
    R_min from the model identified on the shallow-water vessel."""
    from shipsim.environment import load_environment
    from shipsim.scenario import scenario_from_dict
    from shipsim.vessel import load_vessel
    base = case_scenario(1).model_dump(mode="json")
    base["waypoints"] = [{"x": 450.0, "y": 0.0, "speed": 4.0}, {"x": 450.0, "y": 450.0, "speed": 4.0}]
    base["initial"] = {**base["initial"], "theta": 0.0}
    deep = scenario_from_dict({**base, "environment": "calm"}, "test")
    assert route_warnings(deep) == []
    env = {**load_environment("calm").model_dump(mode="json"), "water_depth": 10.2}
    shallow = scenario_from_dict({**base, "environment": env}, "test")
    r_min = identify_manoeuvring(load_vessel("tanker_l186"), 10.2, 4.0).R_min
    assert r_min > 450.0 > identify_manoeuvring("tanker_l186").R_min
    (w,) = route_warnings(shallow)
    assert w.startswith("waypoint 1 (450, 0): a 90 deg turn") and "(in 10.2 m of water, h/T 1.20)" in w


def test_collinear_waypoints_give_only_lines() -> None:
    """Oracle: no course change, no arc; the lines cover the polyline exactly."""
    m = identify_manoeuvring("tanker_l186")
    wp = np.array([[0.0, 0.0, 4.0], [1000.0, 500.0, 4.0], [2000.0, 1000.0, 4.0], [5000.0, 2500.0, 4.0]])
    segs = PathGuidance(wp, m).segments
    assert np.all(segs[:, SEG_KIND] == 0.0)
    _check_continuous(segs)
    assert segs[:, SEG_LEN].sum() == pytest.approx(math.hypot(5000.0, 2500.0), rel=1e-12)
    assert all(t.feasible and t.turn_deg == pytest.approx(0.0, abs=1e-9) for t in route_feasibility(wp, m))


def test_a_sharp_same_direction_pair_is_merged_into_one_continuous_turn() -> None:
    """Oracle: geometry.  Two turns the same way whose shared leg is too short for the ship become one arc whose
    sweep is the sum of the two course changes: case 10 (two such pairs, 9 segments unmerged -> 5) and two 45 deg
    port turns 150 m apart (5 -> 3)."""
    m = identify_manoeuvring("tanker_l186")
    wp10 = np.array(case_scenario(10).waypoint_array())
    segs = PathGuidance(wp10, m).segments
    assert len(segs) == 5 < 2 * (len(wp10) - 2) + 1
    assert segs[:, SEG_KIND].tolist() == [0, 1, 0, 1, 0]
    assert segs[1, SEG_SWEEP] == pytest.approx(math.radians(69.44395 + 53.13010), abs=1e-6)
    assert (segs[1, SEG_DIR], segs[3, SEG_DIR]) == (1.0, -1.0)
    assert segs[1, SEG_R] == pytest.approx(PathParams().feasible_factor * m.R_min)  # a radius the ship can sail
    _check_continuous(segs)
    c = math.cos(math.pi / 4)
    wp = np.array([[0.0, 0.0, 4.0], [2000.0, 0.0, 4.0], [2000.0 + 150.0 * c, 150.0 * c, 4.0],
                   [2000.0 + 150.0 * c, 150.0 * c + 2000.0, 4.0]])
    segs = PathGuidance(wp, m).segments
    assert segs[:, SEG_KIND].tolist() == [0, 1, 0]
    assert segs[1, SEG_SWEEP] == pytest.approx(math.pi / 2, abs=1e-9)
    _check_continuous(segs)


# ------------------------------------------------------------------------------------------ speed control
@pytest.mark.parametrize("vessel", VESSELS)
def test_speed_controller_reaches_the_set_point_and_respects_the_propeller_limit(vessel: str) -> None:
    """Oracle: the waypoint table's desired speed (5 m/s from 3 m/s) and the vessel file's max_rev_s, on a
    straight run in calm water, sensor noise off, the robust profile's compiled loop."""
    v = load_vessel(vessel)
    res = LiveRun(_straight(vessel, "calm", noise=False, u0=3.0, u_d=5.0, time_limit_s=1200.0)).run()
    ts = res.timeseries
    t, u = ts["time"].to_numpy(), ts["u"].to_numpy()
    assert np.all(ts["u_d"] == 5.0)
    # Measured: within 0.1 m/s for good from 202 s (tanker) and 146 s (KVLCC2); 5e-5 and 1.4e-4 m/s after 600 s.
    # Asserted: the 0.1 m/s tolerance from 400 s on (reference time constant 30 s, closed-loop bandwidth 0.02
    # rad/s: about 8 / omega), and 0.01 m/s at the end.
    assert np.abs(u[t >= 400.0] - 5.0).max() < 0.1
    assert abs(u[-1] - 5.0) < 0.01
    assert ts["propeller_cmd"].max() <= v.propeller.max_rev_s  # measured: 0.99 max_rev_s while accelerating
    assert ts["propeller"].max() <= v.propeller.max_rev_s
    assert ts["propeller_cmd"].min() >= -v.propeller.max_rev_s


# ------------------------------------------------------------------------------------------ metrics
@pytest.fixture(scope="module")
def case10_robust():  # type: ignore[no-untyped-def]
    """One robust run of case 10 (its guidance switches legs on its own route, not the waypoint manager's)."""
    return LiveRun(with_autopilot(case_scenario(10), "robust")).run()


def test_metric_progress_is_the_monograph_waypoint_manager_on_the_true_position(case10_robust) -> None:  # type: ignore[no-untyped-def]
    """Oracle: ``gnc.guidance.guidance_step`` (the monograph's waypoint manager, E.4) fed the run's true positions;
    the run's cte column is then the monograph's metric on that index, whatever the autopilot's index."""
    from shipsim.metrics import metric_step

    sc = case10_robust.scenario
    ts = case10_robust.timeseries
    wp = np.ascontiguousarray(sc.waypoint_array(), dtype=np.float64)
    gp = GuidanceParams(R_w=sc.R_w, R_w_final=sc.R_w_final).kernel_params(wp)
    g_state = np.zeros(1, GUIDANCE_STATE_DTYPE)
    m_state = np.zeros(1, METRIC_STATE_DTYPE)
    xs, ys, thetas = ts["x"].to_numpy(), ts["y"].to_numpy(), ts["theta"].to_numpy()
    hull = LiveRun(sc).hull
    ours, theirs, cte = [], [], []
    for x, y, th in zip(xs, ys, thetas, strict=True):
        k = metric_progress(wp, sc.R_w, m_state[0], x, y)
        ours.append(k)
        theirs.append(guidance_step(gp, g_state[0], x, y, th, 0.0, 0.0).waypoint_index)
        cte.append(metric_step(wp, hull, x, y, th, float(theirs[-1])).cte)
    assert ours == theirs
    assert sorted(set(ours)) == list(range(1, len(wp)))  # every waypoint reached in turn
    assert bool(m_state[0]["no_more_waypoints"]) == bool(g_state[0]["no_more_waypoints"])
    np.testing.assert_allclose(ts["cte"].to_numpy(), cte, rtol=0, atol=1e-9)
    # the autopilot's own index (column "waypoint") is not what the metrics used: its merged turns (measured:
    # indices 1, 3, 5) never steer to waypoints 2 and 4, which the metrics' progression visits
    assert np.any(ts["waypoint"].to_numpy() != np.array(ours))


@pytest.mark.requires("shapely")
def test_path_distance_is_the_point_to_polyline_distance(case10_robust) -> None:  # type: ignore[no-untyped-def]
    """Oracle: shapely's ``LineString.distance`` (GEOS), on random points and on the run's cte_path column."""
    from shapely.geometry import LineString, Point

    wp = np.ascontiguousarray(case10_robust.scenario.waypoint_array(), dtype=np.float64)
    line = LineString(wp[:, :2])
    rng = np.random.default_rng(9)
    for x, y in rng.uniform(-1500.0, 2500.0, size=(300, 2)):
        assert path_distance(wp, x, y) == pytest.approx(line.distance(Point(x, y)), rel=1e-12, abs=1e-9)
    for x, y in wp[:, :2]:
        assert path_distance(wp, x, y) == 0.0
    ts = case10_robust.timeseries
    ref = np.array([line.distance(Point(x, y)) for x, y in zip(ts["x"], ts["y"], strict=True)])
    np.testing.assert_allclose(ts["cte_path"].to_numpy(), ref, rtol=1e-12, atol=1e-9)
    m = case10_robust.metrics
    assert m["cte_path_mean"] == pytest.approx(ref.mean(), rel=1e-12)
    assert m["cte_path_max"] == pytest.approx(ref.max(), rel=1e-12)
    assert m["cte_path_mean"] <= m["cte_mean"] + 1e-9  # the nearest point of the polyline is never farther


def test_rudder_rate_metric_is_the_mean_absolute_rudder_difference(case10_robust) -> None:  # type: ignore[no-untyped-def]
    """Oracle: numpy on the run's achieved-rudder column, mean(|diff(rudder)|) / dt in deg/s."""
    ts = case10_robust.timeseries
    dt = case10_robust.scenario.dt
    expected = math.degrees(float(np.mean(np.abs(np.diff(ts["rudder"].to_numpy()))))) / dt
    assert case10_robust.metrics["rudder_rate_mean_deg_s"] == pytest.approx(expected, rel=1e-12)
    limit = math.degrees(load_vessel(case10_robust.scenario.vessel).rudder.max_rate)
    assert 0.0 < expected <= limit + 1e-9  # the achieved rudder never moves faster than its rate limit


# ------------------------------------------------------------------------------------------ profiles and suites
def test_unknown_profile_is_a_config_error_naming_the_allowed_ones() -> None:
    """Oracle: ``scenario.AUTOPILOT_PROFILES`` (monograph, robust), for a scenario file and for --autopilot."""
    assert AUTOPILOT_PROFILES == ("monograph", "robust")
    with pytest.raises(ConfigError) as bad_file:
        scenario_from_dict({"waypoints": [{"x": 100.0, "y": 0.0, "speed": 3.0}], "autopilot": {"profile": "fancy"}})
    with pytest.raises(ConfigError) as bad_option:
        with_autopilot(case_scenario(1), "fancy")
    for exc in (bad_file, bad_option):
        msg = str(exc.value)
        assert "profile" in msg and "monograph" in msg and "robust" in msg
    assert "fancy" in str(bad_option.value)
    assert with_autopilot(case_scenario(1), None).autopilot.profile == "monograph"  # the case files keep theirs
    assert with_autopilot(case_scenario(1), "robust").autopilot.profile == "robust"
    res = runner.invoke(app, ["cases", "--autopilot", "fancy", "--runs", "1", "--json"])
    assert res.exit_code == 2 and "monograph" in res.output and "robust" in res.output


def test_cases_suite_robustness_json_lists_every_scenario_with_the_new_metrics() -> None:
    """Oracle: the files of ``cases/robustness`` (``suite_files``) and the issue's metric keys."""
    files = suite_files("robustness")
    assert len(files) >= 12
    names = [load_scenario(p).name for p in files]
    assert {load_scenario(p).vessel for p in files} == set(VESSELS)
    res = runner.invoke(app, ["cases", "--suite", "robustness", "--runs", "1", "--json"])
    assert res.exit_code == 0, res.output
    rows = json.loads(res.stdout)["cases"]
    assert [r["name"] for r in rows] == names
    for r in rows:
        assert {"cte_mean", "cte_path_mean", "cte_path_max", "rudder_rate_mean_deg_s", "success",
                "reached_final", "autopilot", "vessel"} <= set(r)
        assert r["runs"] == 1 and r["autopilot"] == "robust"  # the suite's files choose the robust profile
        assert math.isfinite(r["cte_path_mean"]) and math.isfinite(r["rudder_rate_mean_deg_s"])


def test_unknown_suite_exits_2_naming_the_known_suites() -> None:
    """Oracle: the suite folders under ``cases/`` (robustness)."""
    res = runner.invoke(app, ["cases", "--suite", "no_such_suite", "--runs", "1", "--json"])
    assert res.exit_code == 2
    assert "no_such_suite" in res.output and "robustness" in res.output and "Traceback" not in res.output
    with pytest.raises(ConfigError, match="robustness"):
        suite_files("no_such_suite")


# --------------------------------------------------------------------- approach terms of the ILOS (closed form)
def _straight_east(**params: float) -> tuple[PathGuidance, float, float]:
    """A 10 km leg along +x (chi_p = 0): the wheel-over lead sees no turn, so psi_d is the approach alone.
    Returns the guidance, the look-ahead Delta (m) it uses at 5 m/s and L (m)."""
    m = identify_manoeuvring("tanker_l186")
    pp = PathParams(**{"cte_lead_T": 0.0, "kick_angle": 0.0, **params})  # one term at a time
    g = PathGuidance(np.array([[0.0, 0.0, 5.0], [10000.0, 0.0, 5.0]]), m, pp)
    delta = min(max(pp.lookahead_L * m.L, pp.lookahead_min_L * m.L), pp.lookahead_max_L * m.L)
    return g, delta, m.L


def test_the_ilos_approach_angle_is_atan_of_the_error_over_the_look_ahead() -> None:
    """psi_d = chi_p - atan(e / Delta) with beta = 0 (v = 0), e = +40 m (left of the path): steer right."""
    g, delta, _ = _straight_east()
    out = g.step(2000.0, 40.0, 0.0, 5.0, 0.0)
    assert wrap_pi(out.theta_d) == pytest.approx(-math.atan(40.0 / delta), abs=1e-12)
    assert out.u_d == 5.0


def test_the_cross_track_lead_uses_the_error_predicted_from_the_course_over_ground() -> None:
    """cte_lead_T: the approach is taken on e + T_lead U sin(course - chi_p), T_lead = cte_lead_T T' L / U.  On the
    path (e = 0), heading 20 deg to the left of it, no sway: the predicted error is cte_lead_T T' L sin(20 deg)."""
    g, delta, L = _straight_east(cte_lead_T=0.3)
    m = g.model
    out = g.step(2000.0, 0.0, math.radians(20.0), 5.0, 0.0)
    lead = 0.3 * m.T_prime * L * math.sin(math.radians(20.0))
    assert wrap_pi(out.theta_d) == pytest.approx(-math.atan(lead / delta), abs=1e-12)
    # with sway the course over ground is psi + atan2(v, u) (v > 0 to port), and beta = atan2(v, u) comes off too
    g.reset()
    u, v = 5.0, 1.0
    out = g.step(2000.0, 0.0, math.radians(20.0), u, v)
    course = math.radians(20.0) + math.atan2(v, u)
    lead = 0.3 * m.T_prime * L * math.sin(course)
    assert wrap_pi(out.theta_d) == pytest.approx(-math.atan(lead / delta) - math.atan2(v, u), abs=1e-12)


@pytest.mark.parametrize(("cx", "cy", "theta_deg", "v_w"), [(0.0, 1.2, -10.0, 0.0), (-0.8, -0.9, 25.0, 0.3),
                                                        (1.0, 0.5, 5.0, -0.2)])
def test_the_crab_from_the_known_current_points_the_course_over_ground_along_the_path(
        cx: float, cy: float, theta_deg: float, v_w: float) -> None:
    """``crab_known_current``: on the path (e = 0) of a leg along +x, the desired heading psi_d is the one whose
    velocity through the water (the ship's present speed and hull drift through the water) plus the known current
    points along the leg.  Oracle: the ground velocity rebuilt from psi_d by vector addition has no component across
    the leg (the kernel solves the crab with an arcsine instead)."""
    g, _, _ = _straight_east()
    g = PathGuidance(g.waypoints, g.model, g.params, current=(cx, cy))
    theta = math.radians(theta_deg)
    u_w = 4.5  # through the water, body frame (v_w > 0 to port)
    # over ground in the body frame: the water velocity plus the current turned into the body frame
    u = u_w + cx * math.cos(theta) + cy * math.sin(theta)
    v = v_w - cx * math.sin(theta) + cy * math.cos(theta)
    out = g.step(2000.0, 0.0, theta, u, v)
    psi_d = out.theta_d
    beta_w = math.atan2(v_w, u_w)  # the hull keeps its drift through the water at the new heading
    U_w = math.hypot(u_w, v_w)
    ground = np.array([U_w * math.cos(psi_d + beta_w) + cx, U_w * math.sin(psi_d + beta_w) + cy])
    assert ground[1] == pytest.approx(0.0, abs=1e-9)
    assert ground[0] > 0.0  # along the leg, not against it
    # without the option the crab is the course over ground measured now: psi_d = -atan2(v, u)
    g0 = PathGuidance(g.waypoints, g.model, PathParams(cte_lead_T=0.0, kick_angle=0.0, crab_known_current=False),
                      current=(cx, cy))
    assert wrap_pi(g0.step(2000.0, 0.0, theta, u, v).theta_d) == pytest.approx(-math.atan2(v, u), abs=1e-12)


def test_the_options_measured_worse_are_gone() -> None:
    """Issue 20: the robust profile's options that were off by default and measured worse are no settings any
    more (an old file naming one is refused, naming it)."""
    for name in ("lookahead_decay_L", "crab_gamma", "crab_tau_T", "turn_drift_correction", "virtual_ahead", "kappa",
                 "integral_band_B", "wheel_over_R", "drift_tau_T"):
        assert name not in PathParams.model_fields
        with pytest.raises(ValueError, match=name):
            PathParams(**{name: 0.0})


def test_the_kick_raises_the_speed_order_while_the_heading_is_far_off() -> None:
    """kick_angle: while |wrap(psi_d - psi)| > kick_angle the desired speed is kick_speed_ratio times the leg's (at
    most the full-ahead speed n_max / rev_per_speed); else the leg's speed."""
    g, _, _ = _straight_east(kick_angle=math.radians(30.0))
    m = g.model
    kick = PathParams().kick_speed_ratio * 5.0
    assert kick < m.n_max / m.rev_per_speed
    assert g.step(2000.0, 0.0, math.radians(45.0), 5.0, 0.0).u_d == pytest.approx(kick)
    assert g.step(2000.0, 0.0, math.radians(10.0), 5.0, 0.0).u_d == 5.0
    assert g.step(2000.0, 0.0, math.radians(350.0), 5.0, 0.0).u_d == 5.0  # 10 deg off across 0/2pi: no kick
    assert g.step(2000.0, 0.0, math.radians(300.0), 5.0, 0.0).u_d == pytest.approx(kick)
    g2, _, _ = _straight_east(kick_angle=math.radians(30.0), kick_speed_ratio=10.0)  # capped at full ahead
    assert g2.step(2000.0, 0.0, math.radians(45.0), 5.0, 0.0).u_d == pytest.approx(m.n_max / m.rev_per_speed)


def test_turn_growths_are_the_over_ground_curvature_of_a_steady_turn_in_a_current() -> None:
    """Independent check: integrate the track over ground of a ship turning at a steady rate r = U / R through the
    water in a uniform current (x' = U cos psi + c_x, y' = U sin psi + c_y, psi' = r), take its radius of
    curvature from finite differences of the positions, and compare the widest over a 90 deg turn with the
    formula's (exact; the difference is the finite differences' and the formula's nine headings: 0.5 %)."""
    from shipsim.gnc.robust.path import turn_growths

    def current_turn_growth(*a: float) -> float:  # the widest over the turn
        return float(np.max(turn_growths(*a)))

    U, R, dt = 4.0, 400.0, 0.05
    for c, toward in ((1.2, 0.0), (1.2, math.pi / 2), (1.2, -2.5), (0.6, 1.0)):
        cx, cy = c * math.cos(toward), c * math.sin(toward)
        for chi_in, sweep in ((0.3, math.pi / 2), (2.0, -math.pi / 2)):
            n = int(abs(sweep) * R / U / dt)
            psi = chi_in + np.sign(sweep) * (U / R) * dt * np.arange(n + 1)
            x = np.cumsum(U * np.cos(psi) + cx) * dt
            y = np.cumsum(U * np.sin(psi) + cy) * dt
            dx, dy = np.gradient(x, dt), np.gradient(y, dt)
            ddx, ddy = np.gradient(dx, dt), np.gradient(dy, dt)
            radius = (dx * dx + dy * dy) ** 1.5 / np.abs(dx * ddy - dy * ddx)
            widest = float(np.max(radius[5:-5])) / R
            assert current_turn_growth(chi_in, chi_in + sweep, cx / U, cy / U) == pytest.approx(widest, rel=0.005)
            # and heading by heading (the route plans each turn's circle on their mean)
            at = np.linspace(0.0, 1.0, 9)
            pointwise = np.interp(chi_in + sweep * at, psi if sweep > 0 else psi[::-1],
                                  radius if sweep > 0 else radius[::-1]) / R
            growths = turn_growths(chi_in, chi_in + sweep, cx / U, cy / U)
            np.testing.assert_allclose(growths[1:-1], pointwise[1:-1], rtol=0.005)
    assert current_turn_growth(0.0, 1.0, 0.0, 0.0) == 1.0


def test_the_wheel_over_lead_is_the_ships_time_laid_out_over_ground() -> None:
    """The wheel-over lead is wheel_over_T Nomoto time constants at the speed through the water: in metres over
    ground it grows by V_g / U_w.  A ship at 4 m/s through the water on a leg east before a turn north, placed
    0.9 or 1.1 leads before its arc: with 1 m/s of current along the leg (5 m/s over ground, 1.25 leads) it already
    steers into the turn at both, without current (1 lead) at the first only, stemming it (3 m/s, 0.75 leads) at
    neither."""
    m = identify_manoeuvring(load_vessel("tanker_l186"))
    pp = PathParams(cte_lead_T=0.0, kick_angle=0.0)
    lead = pp.wheel_over_T * m.T_prime * m.L
    wp = np.array([[0.0, 0.0, 4.0], [4000.0, 0.0, 4.0], [4000.0, 4000.0, 4.0]])
    for c, ground, turning in ((1.0, 5.0, (True, True)), (0.0, 4.0, (True, False)), (-1.0, 3.0, (False, False))):
        g = PathGuidance(wp, m, pp, current=(c, 0.0))
        arc = g.segments[g.segments[:, SEG_KIND] == 1.0][0]
        for ahead, expected in zip((0.9 * lead, 1.1 * lead), turning, strict=True):
            g.reset()
            out = g.step(float(arc[SEG_X0]) - ahead, 0.0, 0.0, ground, 0.0)
            assert (wrap_pi(out.theta_d) > 1e-6) == expected, (c, ahead / lead)
            assert wrap_pi(out.theta_d) >= -1e-12  # never away from the turn


def test_a_turn_planned_in_a_following_current_is_wider_than_in_a_head_current() -> None:
    """The route's circle of a 60 deg turn: wider where the current follows the ship through the turn, tighter where
    it stems it, and the design circle without a current."""
    model = identify_manoeuvring(load_vessel("tanker_l186"))
    wp = np.array([[0.0, 0.0, 4.0], [3000.0, 0.0, 4.0], [4500.0, 2598.1, 4.0]])

    def radius(current: tuple[float, float]) -> float:
        seg = PathParams().kernel_params(wp, model, current).segments
        return float(seg[seg[:, SEG_KIND] == 1.0][0, SEG_R])

    still = radius((0.0, 0.0))
    assert still == pytest.approx(PathParams().radius_factor * model.R_turn, rel=1e-9)
    follow, stem = radius((1.0, 0.5)), radius((-1.0, -0.5))
    assert follow > 1.2 * still and stem < 0.9 * still
    # the circle is the design circle grown by the mean of the turn's growths (not their widest), at least the
    # feasible radius (the stemming current's 209 m circle is below the tanker's 1.05 R_min = 271 m)
    from shipsim.gnc.robust.path import turn_growths

    chi_out = math.atan2(2598.1, 1500.0)
    for c, got in (((1.0, 0.5), follow), ((-1.0, -0.5), stem)):
        growths = turn_growths(0.0, chi_out, c[0] / 4.0, c[1] / 4.0)
        planned = max(still * float(np.mean(growths)), PathParams().feasible_factor * model.R_min)
        assert got == pytest.approx(planned, rel=1e-9)
    widest = still * float(np.max(turn_growths(0.0, chi_out, 0.25, 0.125)))
    assert follow < widest - 10.0  # the widest growth's circle would be wider still


def test_the_look_ahead_and_the_cross_track_lead_are_laid_out_over_ground() -> None:
    """On a leg east, 40 m left of it, heading along it: the LOS point (returned) is Delta ahead, Delta = lookahead_L
    L V_g / U_w (1.25 Delta with 1 m/s of current along the leg at 4 m/s through the water, 0.75 stemming it).
    Heading 5 deg off the leg on it: the cross-track lead's lateral distance cte_lead_T T' L (V_g / U_w) sin 5 deg
    over the same Delta gives the same approach angle with or without the current (both get the factor)."""
    m = identify_manoeuvring(load_vessel("tanker_l186"))
    pp = PathParams(kick_angle=0.0, crab_compensation=False)
    delta0 = pp.lookahead_L * m.L
    lead = pp.cte_lead_T * m.T_prime * m.L
    wp = np.array([[0.0, 0.0, 4.0], [20000.0, 0.0, 4.0]])
    for c, factor in ((0.0, 1.0), (1.0, 1.25), (-1.0, 0.75)):
        g = PathGuidance(wp, m, pp, current=(c, 0.0))
        out = g.step(2000.0, 40.0, 0.0, 4.0 + c, 0.0)
        d = math.hypot(out.x_los - 2000.0, out.y_los - 40.0)
        assert d == pytest.approx(factor * delta0, rel=1e-9)
        assert math.atan2(out.y_los - 40.0, out.x_los - 2000.0) == pytest.approx(-math.atan(40.0 / d), abs=1e-12)
        g.reset()
        off = math.radians(5.0)
        out = g.step(2000.0, 0.0, off, 4.0 + c, 0.0)  # u over ground along the body axis: U_w 4 m/s on the leg
        approach = -math.atan2(out.y_los, out.x_los - 2000.0)
        u_c, v_c = c * math.cos(off), -c * math.sin(off)
        ratio = math.hypot(4.0 + c, 0.0) / math.hypot(4.0 + c - u_c, -v_c)
        assert approach == pytest.approx(math.atan(ratio * lead * math.sin(off) / (ratio * delta0)), rel=1e-9)
