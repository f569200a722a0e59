"""Simulator: closed forms, signs, determinism, one implementation, bad input and divergence."""

from __future__ import annotations

import math
import pickle

import numba
import numpy as np
import pytest

from shipsim.conventions import wrap_pi
from shipsim.environment import environment_from_dict, load_environment
from shipsim.environment.params import EnvironmentParams
from shipsim.environment.waves import jonswap
from shipsim.errors import InputError, SimulationDivergedError
from shipsim.simulator import PlantParams, Simulator, advance, observe, simulate
from shipsim.state import MOTION_FIELDS, STATE_DTYPE, STATE_FIELDS, ShipState
from shipsim.status import CODES, RunStatus
from shipsim.vessel import load_vessel
from shipsim.vessel.params import VesselParams

TANKER = load_vessel("tanker_l186")
KVLCC2 = load_vessel("kvlcc2")
CALM = load_environment("calm")
MAIN = load_environment("main")


def _table(records: np.ndarray, fields: tuple[str, ...]) -> np.ndarray:
    """Records as a float64[n, len(fields)] table, columns in the order of ``fields``."""
    return np.column_stack([records[f] for f in fields])


def _steps(sim: Simulator, n: int, rudder: float, prop: float) -> np.ndarray:
    lf, _ = sim.run(np.full(n, rudder), np.full(n, prop))
    assert sim.status is RunStatus.RUNNING
    return lf


# ------------------------------------------------------------------ closed forms
@pytest.mark.parametrize("rev_s", [0.6, 1.2, 1.75])
def test_steady_speed_is_the_thrust_resistance_balance(rev_s: float) -> None:
    """Closed form (Vessel.steady_speed): (1-t) rho n^2 D^4 K_T(J) = -X_|u|u u^2 on a straight course.

    From 70 % of that speed the surge converges (time constant 400-800 s) to it within 1e-5 after 6000 s.
    """
    u_ss = TANKER.steady_speed(rev_s)
    sim = Simulator(TANKER, CALM, record=False)
    sim.reset(ShipState(u=0.7 * u_ss, propeller=rev_s))
    lf = _steps(sim, 60000, 0.0, rev_s)
    assert lf["u"][-1] == pytest.approx(u_ss, rel=1e-5)
    assert np.all(lf["v"] == 0.0) and np.all(lf["r"] == 0.0)  # no sway, no yaw on a symmetric straight run
    # started at the balance it stays there to rounding
    sim.reset(ShipState(u=u_ss, propeller=rev_s))
    lf = _steps(sim, 1000, 0.0, rev_s)
    assert np.max(np.abs(lf["u"] - u_ss)) < 1e-9


def test_ship_without_propulsion_drifts_with_the_current() -> None:
    """Closed form: moving with the water (zero relative velocity, no wind) there is no load, so the ship keeps
    the current's velocity exactly: x(t) = x0 + V_c t, whatever its heading."""
    env = environment_from_dict({"current": {"speed": 1.0, "toward_deg": 330.0}})
    vc = np.array([math.cos(math.radians(330)), math.sin(math.radians(330))])
    for theta in (0.0, 1.0, 4.0):
        u = vc[0] * math.cos(theta) + vc[1] * math.sin(theta)
        v = -vc[0] * math.sin(theta) + vc[1] * math.cos(theta)
        sim = Simulator(TANKER, env, record=False)
        sim.reset(ShipState(x=10.0, y=-5.0, theta=theta, u=u, v=v))
        lf = _steps(sim, 10000, 0.0, 0.0)
        t = 1000.0
        assert lf["x"][-1] == pytest.approx(10.0 + vc[0] * t, abs=1e-6)
        assert lf["y"][-1] == pytest.approx(-5.0 + vc[1] * t, abs=1e-6)
        assert lf["theta"][-1] == pytest.approx(theta, abs=1e-12)


def test_a_manoeuvre_in_current_is_the_calm_one_carried_by_the_current() -> None:
    """Closed form (Galilean invariance for a uniform steady current): with the same velocity relative to the
    water, the track in current = the calm-water track + V_c t, the heading identical.  Tests the current
    rotation terms d(u_c, v_c)/dt = (r v_c, -r u_c) during a 35 deg turn."""
    env = environment_from_dict({"current": {"speed": 1.0, "toward_deg": 280.0}})
    vc = np.array([math.cos(math.radians(280)), math.sin(math.radians(280))])
    u0, n = TANKER.service_speed, TANKER.self_propulsion_rev_s(TANKER.service_speed)
    theta0 = 0.7
    calm = Simulator(TANKER, CALM, record=False)
    calm.reset(ShipState(theta=theta0, u=u0, propeller=n))
    lf_calm = _steps(calm, 3000, math.radians(35), n)
    sim = Simulator(TANKER, env, record=False)
    uc = vc[0] * math.cos(theta0) + vc[1] * math.sin(theta0)
    vcb = -vc[0] * math.sin(theta0) + vc[1] * math.cos(theta0)
    sim.reset(ShipState(theta=theta0, u=u0 + uc, v=vcb, propeller=n))
    lf = _steps(sim, 3000, math.radians(35), n)
    t = np.arange(3001) * 0.1
    assert np.max(np.abs(lf["x"] - vc[0] * t - lf_calm["x"])) < 1e-6
    assert np.max(np.abs(lf["y"] - vc[1] * t - lf_calm["y"])) < 1e-6
    assert np.max(np.abs(np.array([wrap_pi(a) for a in lf["theta"] - lf_calm["theta"]]))) < 1e-9


# ------------------------------------------------------------------ signs
def test_positive_rudder_turns_to_port() -> None:
    """docs/conventions.md: a positive rudder turns the ship counterclockwise (theta and y grow heading east),
    the ship drifts outward (v < 0, to starboard) and r > 0."""
    u0, n = TANKER.service_speed, TANKER.self_propulsion_rev_s(TANKER.service_speed)
    sim = Simulator(TANKER, CALM)
    sim.reset(ShipState(u=u0, propeller=n))
    for _ in range(600):
        s = sim.step(math.radians(20), n)
    assert s.r > 0 and s.y > 0 and 0 < s.theta < math.pi and s.v < 0
    assert s.rudder == pytest.approx(math.radians(20))
    sim.reset(ShipState(u=u0, propeller=n))
    for _ in range(600):
        s = sim.step(math.radians(-20), n)
    assert s.r < 0 and s.y < 0 and s.theta > math.pi and s.v > 0


def test_wind_and_drift_push_downwind() -> None:
    """A ship at rest heading east in a wind (or waves) travelling toward north is pushed north (to port)."""
    for env in (environment_from_dict({"wind": {"speed": 15.0, "toward_deg": 90.0}}),
                environment_from_dict({"waves": {"height": 3.0, "period": 10.0, "toward_deg": 90.0}})):
        sim = Simulator(TANKER, env, record=False)
        lf = _steps(sim, 600, 0.0, 0.0)
        assert lf["v"][-1] > 0.0 and lf["y"][-1] > 0.0
    # a head wind slows the ship below its calm-water speed
    n = TANKER.self_propulsion_rev_s(TANKER.service_speed)
    head = Simulator(TANKER, environment_from_dict({"wind": {"speed": 20.0, "toward_deg": 180.0}}), record=False)
    head.reset(ShipState(u=TANKER.service_speed, propeller=n))
    assert _steps(head, 600, 0.0, n)["u"][-1] < TANKER.service_speed - 0.01


def test_wind_loads_vanish_continuously_with_the_wind() -> None:
    """Review fix.  The straight-ahead resistance X_|u|u (R'_0) is the ship's resistance in still air (the calm
    closed form above); the wind load is the change from still air, F(apparent wind) - F(-ship velocity).  It
    used to be F(apparent wind) when the wind was non-zero and 0 in calm, so a 1e-6 m/s wind slowed the tanker
    by 0.08 m/s (1.1 %).  Oracle: continuity in the wind speed -> the calm closed form (Vessel.steady_speed);
    tolerance 1e-6 relative (convergence of the surge after 3000 s, time constant about 500 s, from 1 %)."""
    n = TANKER.self_propulsion_rev_s(TANKER.service_speed)
    u_calm = TANKER.steady_speed(n)
    for toward in (0.0, 90.0, 180.0):
        env = environment_from_dict({"wind": {"speed": 1e-6, "toward_deg": toward}})
        sim = Simulator(TANKER, env, record=False)
        sim.reset(ShipState(u=0.99 * u_calm, propeller=n))
        lf = _steps(sim, 30000, 0.0, n)
        assert lf["u"][-1] == pytest.approx(u_calm, rel=1e-6)
    # a following wind at the ship's speed: no apparent wind, so the still-air drag in X_|u|u is given back
    env = environment_from_dict({"wind": {"speed": u_calm, "toward_deg": 0.0}})
    sim = Simulator(TANKER, env, record=False)
    sim.reset(ShipState(u=u_calm, propeller=n))
    assert _steps(sim, 3000, 0.0, n)["u"][-1] > u_calm + 0.01


def test_actuator_saturation_and_rate_limits() -> None:
    """Rudder moves at 2.32 deg/s up to 35 deg; propeller at max_rate up to max_rev_s (vessel file limits)."""
    sim = Simulator(TANKER, CALM, dt=0.1)
    sim.reset(ShipState(u=5.0, propeller=1.0))
    for _ in range(10):
        s = sim.step(math.radians(80.0), 9.0)
    assert s.rudder == pytest.approx(math.radians(2.32), rel=1e-12)
    assert s.propeller == pytest.approx(1.0 + 0.05, rel=1e-12)
    for _ in range(200):
        s = sim.step(math.radians(80.0), 9.0)
    assert s.rudder == pytest.approx(TANKER.rudder.max_angle)
    assert s.propeller == pytest.approx(TANKER.propeller.max_rev_s)


# ------------------------------------------------------------------ waves
def test_wave_motion_peaks_at_the_encounter_frequency() -> None:
    """Oracle: the encounter relation w_e = w + w^2 U / g (head seas).  The surge WF motion (reported - LF) of the
    tanker heading east into waves travelling west has its spectral peak at w_e of the peak of
    |RAO_surge(w)|^2 S(w) (RAO = sinc(kL/2), computed on a fine grid).  Tolerance 0.02 rad/s: one component bin
    (0.009 rad/s) times the Doppler stretch (1.8) plus the FFT resolution (0.0015 rad/s)."""
    env = environment_from_dict({"waves": {"height": 2.0, "period": 12.0, "toward_deg": 180.0, "components": 120}})
    n = TANKER.self_propulsion_rev_s(TANKER.service_speed)
    sim = Simulator(TANKER, env, seed=3, record=False)
    sim.reset(ShipState(u=TANKER.service_speed, propeller=n))
    _steps(sim, 20000, 0.0, n)  # settle the speed under the mean drift
    m = 2**15
    lf, obs = sim.run(np.zeros(m), np.full(m, n))
    assert sim.status is RunStatus.RUNNING
    wf = obs["x"] - lf["x"]
    U = float(np.mean(lf["u"]))
    spec = np.abs(np.fft.rfft((wf - wf.mean()) * np.hanning(wf.size))) ** 2
    we = 2 * np.pi * np.fft.rfftfreq(wf.size, d=0.1)
    we_peak = float(we[np.argmax(spec)])
    w = np.linspace(0.2, 1.5, 20001)
    k = w**2 / 9.80665
    resp = jonswap(w, 2.0, 12.0, 3.3) * np.sinc(k * TANKER.L_pp / 2 / np.pi) ** 2
    w_star = float(w[np.argmax(resp)])
    expected = w_star + w_star**2 * U / 9.80665
    assert we_peak == pytest.approx(expected, abs=0.02)
    assert we_peak - w_star > 0.1  # visibly Doppler-shifted (by 0.2 rad/s here) above the wave frequency
    # and the components do follow deep-water dispersion
    waves = sim.params.environment.waves
    assert np.allclose(waves.k, waves.omega ** 2 / 9.80665)


def test_calm_reported_state_is_the_lf_state() -> None:
    sim = Simulator(TANKER, CALM)
    sim.reset(ShipState(u=5.0, propeller=1.0))
    for _ in range(50):
        s = sim.step(0.1, 1.0)
    lf = sim.lf_state
    assert (s.x, s.y, s.theta, s.u, s.v, s.r) == (lf.x, lf.y, lf.theta, lf.u, lf.v, lf.r)


def test_wave_motion_is_small_and_bounded() -> None:
    """In `main` (Hs 2 m) the tanker's WF motion is of the order of the wave amplitude: |dx|, |dy| < 2 m,
    |dtheta| < 1 deg (plausibility bound, not an oracle)."""
    n = TANKER.self_propulsion_rev_s(4.0)
    sim = Simulator(TANKER, MAIN, record=False)
    sim.reset(ShipState(theta=1.2, u=4.0, propeller=n))
    lf, obs = sim.run(np.zeros(3000), np.full(3000, n))
    assert np.max(np.abs(obs["x"] - lf["x"])) < 2.0
    assert np.max(np.abs(obs["y"] - lf["y"])) < 2.0
    assert np.max(np.abs([wrap_pi(a) for a in obs["theta"] - lf["theta"]])) < math.radians(1.0)
    assert np.max(np.abs(obs["x"] - lf["x"])) > 0.05  # and it is there


# ------------------------------------------------------------------ determinism, one implementation
def _record(seed: int, n: int = 400) -> np.ndarray:
    sim = Simulator(TANKER, MAIN, seed=seed)
    sim.reset(ShipState(theta=1.2, u=2.0, propeller=1.0))
    out = []
    for i in range(n):
        s = sim.step(0.2 * math.sin(0.01 * i), 1.2)
        out.append((s.x, s.y, s.theta, s.u, s.v, s.r, s.rudder, s.propeller))
    return np.array(out)


def test_same_seed_same_states_bit_for_bit() -> None:
    a, b, c = _record(5), _record(5), _record(6)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


def test_step_and_simulate_are_one_implementation() -> None:
    """Simulator.step (one kernel call per step) and the compiled simulate loop give identical arrays."""
    n = 500
    rud = 0.3 * np.sin(0.02 * np.arange(n))
    prop = np.full(n, 1.3)
    a = Simulator(TANKER, MAIN, seed=2)
    a.reset(ShipState(theta=0.4, u=3.0, propeller=1.0))
    for i in range(n):
        a.step(float(rud[i]), float(prop[i]))
    b = Simulator(TANKER, MAIN, seed=2, record=False)
    b.reset(ShipState(theta=0.4, u=3.0, propeller=1.0))
    lf, obs = b.run(rud, prop)
    lf_a = np.array([[getattr(s_, f) for f in STATE_FIELDS] for s_ in a.lf_history])
    obs_a = np.array([(s_.x, s_.y, s_.theta, s_.u, s_.v, s_.r) for s_ in a.history])
    assert np.array_equal(lf_a, _table(lf, STATE_FIELDS))
    assert np.array_equal(obs_a, _table(obs, MOTION_FIELDS))
    assert a.time == pytest.approx(n * 0.1)


@numba.njit
def _user_loop(x: np.void, vp: VesselParams, ep: EnvironmentParams, n: int, out: np.ndarray) -> int:
    for i in range(n):
        code = advance(x, 0.0, 0.1, 0.1, 1.0, vp, ep)
        if code != CODES.running:
            return code
        observe(x, (i + 1) * 0.1, vp, ep, out)
    return CODES.running


def test_kernels_compose_inside_a_user_njit_loop() -> None:
    """The lead's closed loop calls advance/observe from its own compiled loop: same result as Simulator.step."""
    sim = Simulator(TANKER, MAIN, seed=1)
    params = sim.params
    assert isinstance(params, PlantParams)
    vp, ep = params.vessel, params.environment
    assert isinstance(vp, VesselParams) and isinstance(ep, EnvironmentParams)
    assert ep.waves.omega.dtype == ep.waves.sinc.dtype == np.float64 and ep.waves.omega.size > 0
    assert ep.waves.sinc.ndim == 2
    sim.reset(ShipState(u=3.0, propeller=1.0))
    rec = sim.lf_state.to_record()
    assert rec.dtype == STATE_DTYPE and rec.shape == (1,)
    out = np.zeros(6)
    assert _user_loop(rec[0], vp, ep, 100, out) == CODES.running
    for _ in range(100):
        s = sim.step(0.1, 1.0)
    assert np.array_equal(_table(rec, STATE_FIELDS), _table(sim.lf_state.to_record(), STATE_FIELDS))
    assert tuple(out) == (s.x, s.y, s.theta, s.u, s.v, s.r)


def test_pickle_round_trip_continues_identically() -> None:
    sim = Simulator(TANKER, MAIN, seed=4)
    sim.reset(ShipState(u=3.0, propeller=1.0))
    for _ in range(10):
        sim.step(0.1, 1.0)
    clone = pickle.loads(pickle.dumps(sim))
    assert clone.step(0.2, 1.1) == sim.step(0.2, 1.1)


# ------------------------------------------------------------------ bad input, divergence
def test_bad_commands_and_arguments_raise_input_error() -> None:
    sim = Simulator(TANKER, CALM)
    with pytest.raises(InputError, match="rudder_cmd must be finite"):
        sim.step(float("nan"), 1.0)
    with pytest.raises(InputError, match="propeller_cmd must be finite"):
        sim.step(0.0, float("inf"))
    with pytest.raises(InputError, match="rudder_cmd must be a finite number"):
        sim.step("left", 1.0)  # type: ignore[arg-type]
    with pytest.raises(InputError, match=r"dt must be in \(0, 10\] s"):
        Simulator(TANKER, CALM, dt=0.0)
    with pytest.raises(InputError, match=r"dt must be in \(0, 10\] s"):
        Simulator(TANKER, CALM, dt=-0.1)
    with pytest.raises(InputError, match="seed must be a non-negative integer"):
        Simulator(TANKER, CALM, seed=-1)
    with pytest.raises(InputError, match=r"initial_state\.u must be finite"):
        sim.reset(ShipState(u=float("nan")))
    with pytest.raises(InputError, match="equal length"):
        sim.run(np.zeros(3), np.zeros(4))


def test_divergence_stops_with_status_and_keeps_history() -> None:
    """Speeds beyond the physical bound stop the run: status diverged, the states so far kept."""
    sim = Simulator(TANKER, CALM)
    sim.reset(ShipState(u=5.0, propeller=1.0))
    for _ in range(5):
        sim.step(0.0, 1.0)
    good = sim.lf_state
    sim.set_lf_state(ShipState(x=good.x, u=500.0, propeller=1.0))
    with pytest.raises(SimulationDivergedError, match=r"status diverged: .*left the physical bounds"):
        sim.step(0.0, 1.0)
    assert sim.status is RunStatus.DIVERGED
    assert len(sim.history) == 6 and sim.history[-1].time == pytest.approx(0.5)
    assert sim.lf_state.u == 500.0  # the state before the failing step is kept, not overwritten
    with pytest.raises(SimulationDivergedError, match="call reset"):
        sim.step(0.0, 1.0)
    sim.reset()
    assert sim.status is RunStatus.RUNNING


def test_advance_reports_nan_and_leaves_the_state() -> None:
    sim = Simulator(TANKER, CALM)
    vp, ep = sim.params
    x = np.zeros(1, STATE_DTYPE)
    x["u"] = float("nan")
    before = x.copy()
    assert advance(x[0], 0.0, 0.1, 0.0, 1.0, vp, ep) == CODES.diverged
    assert np.array_equal(_table(x, STATE_FIELDS), _table(before, STATE_FIELDS), equal_nan=True)
    lf = np.full((4, len(STATE_FIELDS)), np.nan).view(STATE_DTYPE)[:, 0]
    obs = np.full((4, 6), np.nan)
    done, code = simulate(x[0], 0.0, 0.1, np.zeros(3), np.ones(3), vp, ep, lf, obs)
    assert (done, code) == (0, CODES.diverged)


def test_going_astern_is_damped_and_bounded() -> None:
    """Outside MMG's range but must stay physical: coasting astern decelerates monotonically, and full astern from
    rest reaches a bounded steady astern speed (the mirrored-curve astern thrust balances the resistance)."""
    sim = Simulator(TANKER, CALM, record=False)
    sim.reset(ShipState(u=-2.0))
    lf = _steps(sim, 6000, 0.0, 0.0)
    assert np.all(np.diff(lf["u"]) >= 0.0) and -2.0 < lf["u"][-1] < 0.0
    sim.reset(ShipState())
    lf = _steps(sim, 36000, 0.0, TANKER.propeller.min_rev_s)
    assert -10.0 < lf["u"][-1] < -1.0
    assert abs(lf["u"][-1] - lf["u"][-600]) < 1e-3  # steady


@pytest.mark.parametrize("env_name", ["main", "case11"])
def test_random_commands_never_diverge(env_name: str) -> None:
    """Two hours of random rudder and ahead/astern commands in the monograph's environments stay in bounds."""
    rng = np.random.default_rng(11)
    env = load_environment(env_name)
    sim = Simulator(TANKER, env, seed=1, record=False)
    sim.reset(ShipState(theta=1.2, u=2.0))
    n = 72000
    rc = np.repeat(rng.uniform(-0.7, 0.7, n // 600), 600)
    pc = np.repeat(rng.uniform(-1.75, 1.75, n // 600), 600)
    lf, obs = sim.run(rc, pc)
    assert sim.status is RunStatus.RUNNING
    assert np.all(np.isfinite(_table(obs, MOTION_FIELDS))) and np.max(np.abs(lf["u"])) < 12.0
