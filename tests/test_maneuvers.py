"""Manoeuvres: KVLCC2 against an independent MMG implementation, the tanker against IMO MSC.137(76), the CLI.

Oracle for KVLCC2: shipmmg 0.0.11 (ShipMMG/shipmmg, an independent implementation of the same MMG standard
method), given the same coefficient set, mass, inertia and propeller rev/s, integrated by scipy's RK45 at rtol
1e-9.  Its known differences from ours (shared/reference section 2.3): Hirano's wake w_P0 exp(-4 beta_P^2)
instead of Yasukawa & Yoshimura's C1/C2 form, and its drift angle taken at a point offset by x_G.  Tolerances
are the issue's: advance and tactical diameter within 5 %, overshoots within 1.5 deg; run with the same wake
model the two agree much closer (1 %, 0.5 deg).
Second oracle: the scalar MMG-2015 RK4 script of shared/reference section 2.3 (same model form, n = 1.753 rev/s,
dt 0.1 s): 3.08 L / 1.33 L / 3.12 L and overshoots 5.0/13.6 and 10.5/15.7 deg, given to 2-3 digits.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

from shipsim.cli import app
from shipsim.maneuvers import (
    imo_criteria,
    stopping,
    turning_circle,
    zigzag,
    zigzag_10_limits,
    zigzag_overshoots,
)
from shipsim.vessel import Vessel, load_vessel

SHIPMMG = "shipmmg.mmg_3dof"  # the independent oracle: only the tests marked requires(SHIPMMG) need it

KVLCC2 = load_vessel("kvlcc2")
TANKER = load_vessel("tanker_l186")


def _hirano(v: Vessel) -> Vessel:
    return v.model_copy(update={"propeller": v.propeller.model_copy(update={"wake_model": "hirano"})})


def _shipmmg() -> Any:
    import shipmmg.mmg_3dof

    return shipmmg.mmg_3dof


def _shipmmg_params(v: Vessel) -> tuple[object, object]:
    mmg = _shipmmg()
    L, d, q2 = v.L_pp, v.draft, 0.5 * v.rho * v.L_pp**2 * v.draft
    h, p, r, am = v.hull, v.propeller, v.rudder, v.added_mass
    basic = mmg.Mmg3DofBasicParams(
        L_pp=L, B=v.beam, d=d, x_G=v.x_G, D_p=p.diameter, m=v.mass, I_zG=v.I_zG, A_R=r.area, η=v.eta,
        m_x=am.m_x_dash * q2, m_y=am.m_y_dash * q2, J_z=am.J_z_dash * q2 * L * L, f_α=r.f_alpha, ϵ=r.epsilon,
        t_R=r.t_R, x_R=r.x_R_dash * L, a_H=r.a_H, x_H=r.x_H_dash * L, γ_R_minus=r.gamma_R_minus,
        γ_R_plus=r.gamma_R_plus, l_R=r.l_R_dash, κ=r.kappa, t_P=p.t_P, w_P0=p.w_P0, x_P=p.x_P_dash,
    )
    man = mmg.Mmg3DofManeuveringParams(
        k_0=p.k0, k_1=p.k1, k_2=p.k2, R_0_dash=h.R_0_dash, X_vv_dash=h.X_vv, X_vr_dash=h.X_vr, X_rr_dash=h.X_rr,
        X_vvvv_dash=h.X_vvvv, Y_v_dash=h.Y_v, Y_r_dash=h.Y_r, Y_vvv_dash=h.Y_vvv, Y_vvr_dash=h.Y_vvr,
        Y_vrr_dash=h.Y_vrr, Y_rrr_dash=h.Y_rrr, N_v_dash=h.N_v, N_r_dash=h.N_r, N_vvv_dash=h.N_vvv,
        N_vvr_dash=h.N_vvr, N_vrr_dash=h.N_vrr, N_rrr_dash=h.N_rrr,
    )
    return basic, man


def _shipmmg_turning(v: Vessel, rudder_deg: float) -> tuple[float, float, float]:
    """shipmmg turning to starboard (its positive rudder): advance, transfer, tactical diameter in L."""
    mmg = _shipmmg()
    basic, man = _shipmmg_params(v)
    u0 = v.service_speed
    n = v.self_propulsion_rev_s(u0)
    t = np.arange(0.0, 1000.0, 0.1)
    delta = np.minimum(t * v.rudder.max_rate, math.radians(rudder_deg))
    sol = mmg.simulate_mmg_3dof(basic, man, t, delta, np.full(t.size, n), u0=u0, rtol=1e-9, atol=1e-9)
    _, _, _, x, y, psi, _, _ = sol.sol(t)
    i90 = int(np.nonzero(psi >= math.pi / 2)[0][0])
    i180 = int(np.nonzero(psi >= math.pi)[0][0])

    def at(a: np.ndarray, i: int, level: float) -> float:
        f = (level - psi[i - 1]) / (psi[i] - psi[i - 1])
        return float(a[i - 1] + f * (a[i] - a[i - 1]))

    L = v.L_pp
    return at(x, i90, math.pi / 2) / L, at(y, i90, math.pi / 2) / L, at(y, i180, math.pi) / L


def _shipmmg_zigzag(v: Vessel, angle_deg: float, first: str = "starboard", t_end: float = 900.0) -> list[float]:
    """shipmmg zigzag; each leg one solve_ivp with a terminal heading event (rtol 1e-9)."""
    mmg = _shipmmg()
    basic, man = _shipmmg_params(v)
    u0 = v.service_speed
    n = v.self_propulsion_rev_s(u0)
    angle, rate, dt = math.radians(angle_deg), v.rudder.max_rate, 0.1
    first_mmg = 1.0 if first == "starboard" else -1.0  # shipmmg's rudder and heading are positive to starboard
    t0, state, delta0, sign = 0.0, [u0, 0.0, 0.0, 0.0, 0.0, 0.0], 0.0, first_mmg
    psis = []
    while t0 < t_end - 1e-9:
        t = np.arange(t0, t_end + dt / 2, dt)
        dl = np.clip(delta0 + sign * rate * (t - t0), -angle, angle)

        def event(_t: float, X: np.ndarray, sign: float = sign) -> float:
            return sign * X[5] - angle

        event.terminal = True  # type: ignore[attr-defined]
        event.direction = 1  # type: ignore[attr-defined]
        sol = mmg.simulate_mmg_3dof(basic, man, t, dl, np.full(t.size, n), u0=state[0], v0=state[1], r0=state[2],
                                    x0=state[3], y0=state[4], ψ0=state[5], rtol=1e-9, atol=1e-9, events=event)
        te = float(sol.t[-1])
        psis.append(sol.sol(t[t < te] if te < t[-1] else t)[5])
        if te >= t[-1] - 1e-9:
            break
        state = list(sol.sol(te)[:6])
        delta0 = float(np.interp(te, t, dl))
        t0, sign = te, -sign
    psi_deg = np.degrees(np.concatenate(psis))
    return zigzag_overshoots(-psi_deg, angle_deg, -first_mmg)[0]  # shipmmg psi is clockwise: change = -psi


@pytest.fixture(scope="module")
def kvlcc2_turn() -> tuple[float, float, float]:
    return _shipmmg_turning(KVLCC2, 35.0)


@pytest.mark.requires(SHIPMMG)
def test_kvlcc2_turning_against_shipmmg(kvlcc2_turn: tuple[float, float, float]) -> None:
    adv, trf, td = kvlcc2_turn
    ours = turning_circle(KVLCC2, -35.0)  # to starboard, as shipmmg's positive rudder
    assert ours.advance_L == pytest.approx(adv, rel=0.05)
    assert ours.tactical_diameter_L == pytest.approx(td, rel=0.05)
    assert ours.transfer_L == pytest.approx(trf, rel=0.05)
    same_wake = turning_circle(_hirano(KVLCC2), -35.0)
    assert same_wake.advance_L == pytest.approx(adv, rel=0.01)
    assert same_wake.tactical_diameter_L == pytest.approx(td, rel=0.01)


def test_kvlcc2_turning_against_the_reference_script() -> None:
    """Second oracle (shared/reference 2.3): 3.08 / 1.33 / 3.12 L; 2 % covers its 3-digit rounding and side."""
    ours = turning_circle(KVLCC2, 35.0)
    assert ours.advance_L == pytest.approx(3.08, rel=0.02)
    assert ours.transfer_L == pytest.approx(1.33, rel=0.02)
    assert ours.tactical_diameter_L == pytest.approx(3.12, rel=0.02)
    assert ours.approach_speed_m_s == pytest.approx(15.5 * 1852 / 3600)
    assert ours.propeller_rev_s == pytest.approx(1.753, rel=5e-3)


@pytest.mark.requires(SHIPMMG)
@pytest.mark.parametrize("first", ["starboard", "port"])
@pytest.mark.parametrize("angle", [10.0, 20.0])
def test_kvlcc2_zigzag_against_shipmmg(angle: float, first: str) -> None:
    """Both first sides: the YY15 set is asymmetric (gamma_R, C2), and so are both implementations."""
    ref = _shipmmg_zigzag(KVLCC2, angle, first)
    ours = zigzag(KVLCC2, angle, first=first)  # type: ignore[arg-type]
    assert len(ref) >= 2 and len(ours.overshoot_deg) >= 2
    assert ours.first_overshoot_deg == pytest.approx(ref[0], abs=1.5)
    assert ours.second_overshoot_deg == pytest.approx(ref[1], abs=1.5)
    same = zigzag(_hirano(KVLCC2), angle, first=first)  # type: ignore[arg-type]
    assert same.first_overshoot_deg == pytest.approx(ref[0], abs=0.5)
    assert same.second_overshoot_deg == pytest.approx(ref[1], abs=0.5)


def test_kvlcc2_zigzag_against_the_reference_script() -> None:
    """Second oracle (shared/reference 2.3): 10/10 5.0/13.6 deg, 20/20 10.5/15.7 deg, within 1 deg."""
    z10 = zigzag(KVLCC2, 10.0)
    z20 = zigzag(KVLCC2, 20.0)
    assert z10.overshoot_deg[:2] == pytest.approx([5.0, 13.6], abs=1.0)
    assert z20.overshoot_deg[:2] == pytest.approx([10.5, 15.7], abs=1.0)


def test_tanker_meets_every_imo_criterion() -> None:
    """IMO MSC.137(76) 5.3: turning, initial turning, 10/10 (limits at the tanker's L/V), 20/20, stopping."""
    crit = imo_criteria(TANKER)
    assert len(crit) == 7
    failed = [c.to_dict() for c in crit if not c.passed]
    assert not failed, failed
    lv = TANKER.L_pp / TANKER.service_speed
    z10 = {c.name: c for c in crit}["zigzag 10/10: first overshoot"]
    assert z10.limit == pytest.approx(5 + 0.5 * lv)


def test_zigzag_10_limits() -> None:
    """IMO MSC.137(76) 5.3.3.1 worked values of shared/reference section 3."""
    assert zigzag_10_limits(5.0) == (10.0, 25.0)
    assert zigzag_10_limits(24.1) == pytest.approx((17.05, 35.575))
    assert zigzag_10_limits(40.1) == (20.0, 40.0)


def test_overshoot_extraction_on_a_synthetic_record() -> None:
    """A triangle-like record peaking at -13, +16, -12 with switches at +-10 -> overshoots 3, 6, 2 deg."""
    knots_t = [0, 13, 29, 41, 60]
    knots_v = [0.0, -13.0, 16.0, -12.0, 5.0]
    change = np.interp(np.arange(61), knots_t, knots_v)
    os_, idx = zigzag_overshoots(change, 10.0, -1.0)
    assert os_ == pytest.approx([3.0, 6.0, 2.0])
    assert idx == [13, 29, 41]


def test_stopping_figures() -> None:
    res = stopping(TANKER)
    assert res.status == "finished"
    assert 0 < res.head_reach_L <= res.track_reach_L < 15.0
    assert res.track.u[-1] < 0.05


def test_turning_rejects_bad_rudder() -> None:
    from shipsim.errors import InputError

    with pytest.raises(InputError, match="rudder_deg must be non-zero and within"):
        turning_circle(TANKER, 50.0)
    with pytest.raises(InputError, match="approach speed"):
        turning_circle(TANKER, 35.0, speed=-1.0)


# ------------------------------------------------------------------ CLI
runner = CliRunner()


def test_cli_turning_json() -> None:
    res = runner.invoke(app, ["maneuver", "turning", "--vessel", "kvlcc2", "--json"])
    assert res.exit_code == 0, res.output
    d = json.loads(res.stdout)
    for key in ("advance_L", "transfer_L", "tactical_diameter_L", "advance_m", "transfer_m", "tactical_diameter_m",
                "approach_speed_m_s"):
        assert isinstance(d[key], float)
    assert d["rudder_deg"] == 35.0


def test_cli_zigzag_and_stopping_json() -> None:
    res = runner.invoke(app, ["maneuver", "zigzag", "--vessel", "tanker_l186", "--angle", "20", "--json"])
    assert res.exit_code == 0, res.output
    d = json.loads(res.stdout)
    assert isinstance(d["overshoot_deg"], list) and len(d["overshoot_deg"]) >= 2
    assert d["first_overshoot_deg"] == d["overshoot_deg"][0]
    res = runner.invoke(app, ["maneuver", "stopping", "--vessel", "tanker_l186", "--json"])
    assert res.exit_code == 0, res.output
    assert json.loads(res.stdout)["track_reach_L"] > 0


def test_cli_table_and_plot(tmp_path: Path) -> None:
    png = tmp_path / "turn.png"
    res = runner.invoke(app, ["maneuver", "turning", "--vessel", "tanker_l186", "--rudder", "-35", "--plot",
                              str(png)])
    assert res.exit_code == 0, res.output
    assert "tactical diameter" in res.stdout and "starboard" in res.stdout
    assert png.is_file() and png.stat().st_size > 1000


def test_cli_unknown_vessel() -> None:
    res = runner.invoke(app, ["maneuver", "turning", "--vessel", "titanic", "--json"])
    assert res.exit_code == 2
    assert "titanic" in res.output


def test_demo_prints_the_tanker_table() -> None:
    res = runner.invoke(app, ["demo"])
    assert res.exit_code == 0, res.output
    assert "tanker_l186" in res.stdout and "7/7 IMO criteria met" in res.stdout
    # and the short channel study: the PIANC width beside the simulated widths, and where the report is
    assert "PIANC 2014 concept width" in res.stdout and "95 % envelope" in res.stdout
    assert "report: runs/demo/demo_channel/report.html" in res.stdout
