"""Vessel files: the monograph's tanker data, the published KVLCC2 set, derived values, bad input."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from shipsim.errors import ConfigError, UnknownNameError
from shipsim.resources import resolve
from shipsim.vessel import Vessel, builtin_vessels, load_vessel, vessel_from_dict


def _raw(name: str) -> dict:
    return tomllib.loads(resolve("vessels", name).read_text())


def test_builtins() -> None:
    assert builtin_vessels() == ["kvlcc2", "tanker_l186"]
    for name in builtin_vessels():
        v = load_vessel(name)
        assert isinstance(v, Vessel)
        assert v.name == name


def test_tanker_matches_the_monograph() -> None:
    """Oracle: shared/reference/seed_cases.json (the monograph's TankerL186B32_T085), to 1e-6 relative."""
    v = load_vessel("tanker_l186")
    assert (v.L_pp, v.beam, v.draft) == (186.4, 32.2, 8.5)
    assert v.mass == pytest.approx(40415e3, rel=1e-12)
    assert v.X_udot == pytest.approx(-3375e3, rel=1e-6)
    assert v.X_uu == pytest.approx(-8.36e3, rel=1e-6)
    assert v.propeller.diameter == 7.0
    assert v.propeller.max_rev_s == 1.75
    assert v.rudder.max_angle == pytest.approx(math.radians(35.0))
    assert v.rudder.max_rate == pytest.approx(math.radians(2.32))
    for J in (0.0, 0.3, 0.7):
        assert v.propeller.k_t(J) == pytest.approx(0.3246 - 0.3139 * J, abs=1e-12)


def test_tanker_resistance_check() -> None:
    """Closed form: the straight-ahead resistance is -X_|u|u u^2 (8.36 kN at 1 m/s, 836 kN at 10 m/s)."""
    v = load_vessel("tanker_l186")
    assert v.resistance(1.0) == pytest.approx(8.36e3, rel=1e-6)
    assert v.resistance(10.0) == pytest.approx(836e3, rel=1e-6)


def test_kvlcc2_is_the_published_set() -> None:
    """Oracle: Yasukawa & Yoshimura 2015, as transcribed in shared/reference (section 1)."""
    v = load_vessel("kvlcc2")
    h = v.hull
    assert (h.R_0_dash, h.X_vv, h.X_vr, h.X_rr, h.X_vvvv) == (0.022, -0.040, 0.002, 0.011, 0.771)
    assert (h.Y_v, h.Y_r, h.Y_vvv, h.Y_vvr, h.Y_vrr, h.Y_rrr) == (-0.315, 0.083, -1.607, 0.379, -0.391, 0.008)
    assert (h.N_v, h.N_r, h.N_vvv, h.N_vvr, h.N_vrr, h.N_rrr) == (-0.137, -0.049, -0.030, -0.294, 0.055, -0.013)
    am = v.added_mass
    assert (am.m_x_dash, am.m_y_dash, am.J_z_dash) == (0.022, 0.223, 0.011)
    p, r = v.propeller, v.rudder
    assert (p.k0, p.k1, p.k2, p.t_P, p.w_P0, p.x_P_dash) == (0.2931, -0.2753, -0.1385, 0.220, 0.40, -0.48)
    assert (r.t_R, r.a_H, r.x_H_dash, r.x_R_dash, r.epsilon, r.kappa, r.l_R_dash, r.f_alpha) == (
        0.387, 0.312, -0.464, -0.500, 1.09, 0.50, -0.710, 2.747)
    assert (r.gamma_R_minus, r.gamma_R_plus) == (0.395, 0.640)
    assert v.eta == pytest.approx(0.626, abs=0.005)
    assert v.block_coefficient == pytest.approx(0.810, abs=0.001)
    assert v.service_speed == pytest.approx(15.5 * 1852 / 3600)


def test_every_coefficient_has_a_source_comment() -> None:
    """Every `key = value` line of a built-in vessel file carries a comment naming its source (name and
    description excepted)."""
    for name in builtin_vessels():
        lines = resolve("vessels", name).read_text().splitlines()
        uncommented = [ln for ln in lines if "=" in ln and "#" not in ln and not ln.startswith("[")
                       and ln.split("=")[0].strip() not in ("name", "description")]
        assert not uncommented, uncommented


def test_derived_values_follow_their_formulas() -> None:
    """Derived properties equal the MMG non-dimensionalisation (Yasukawa & Yoshimura 2015 eq. 3)."""
    v = load_vessel("kvlcc2")
    q2 = 0.5 * v.rho * v.L_pp**2 * v.draft
    assert v.X_udot == pytest.approx(-0.022 * q2)
    assert v.Y_vdot == pytest.approx(-0.223 * q2)
    assert v.N_rdot == pytest.approx(-0.011 * q2 * v.L_pp**2)
    assert v.I_zG == pytest.approx(v.mass * (0.25 * v.L_pp) ** 2)
    assert v.X_uu == pytest.approx(-0.5 * v.rho * v.L_pp * v.draft * 0.022)
    assert v.displacement == pytest.approx(v.mass / v.rho)


def test_self_propulsion_and_steady_speed_are_inverse() -> None:
    """Closed form: steady_speed(self_propulsion_rev_s(U)) = U, and thrust balances resistance there."""
    for name in builtin_vessels():
        v = load_vessel(name)
        for u in (2.0, 5.0, v.service_speed):
            n = v.self_propulsion_rev_s(u)
            assert v.steady_speed(n) == pytest.approx(u, rel=1e-10)
            p = v.propeller
            J = (1 - p.w_P0) * u / (n * p.diameter)
            thrust = (1 - p.t_P) * v.rho * n**2 * p.diameter**4 * p.k_t(J)
            assert thrust == pytest.approx(v.resistance(u), rel=1e-10)


def test_kvlcc2_self_propulsion_point() -> None:
    """Oracle: shared/reference section 1.2, bisection of the same balance: n = 1.753 rev/s at 15.5 kn (0.5 %)."""
    v = load_vessel("kvlcc2")
    assert v.self_propulsion_rev_s(v.service_speed) == pytest.approx(1.753, rel=5e-3)


def test_hull_outline() -> None:
    v = load_vessel("tanker_l186")
    pts = v.hull_outline()
    assert pts.shape == (40, 2)
    assert v.hull_outline(64).shape == (64, 2)
    # relative to the CG: the bow is at L/2 - x_G forward, the stern at -L/2 - x_G
    assert pts[:, 0].max() == pytest.approx(v.L_pp / 2 - v.x_G, abs=1.0)
    assert pts[:, 0].min() == pytest.approx(-v.L_pp / 2 - v.x_G, abs=1.0)
    assert pts[:, 1].max() == pytest.approx(v.beam / 2, abs=1e-9)
    assert pts[:, 1].min() == pytest.approx(-v.beam / 2, abs=1e-9)
    # a simple counterclockwise polygon: positive shoelace area, less than the bounding box
    x, y = pts[:, 0], pts[:, 1]
    area = 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
    assert 0.7 * v.L_pp * v.beam < area < v.L_pp * v.beam
    with pytest.raises(ConfigError, match="n must be >= 8"):
        v.hull_outline(3)


def test_frozen() -> None:
    v = load_vessel("kvlcc2")
    with pytest.raises(Exception, match="frozen"):
        v.L_pp = 1.0  # type: ignore[misc]


def test_unknown_key_is_rejected_with_its_name() -> None:
    d = _raw("tanker_l186")
    d["rudder"]["max_angel_deg"] = 30.0
    with pytest.raises(ConfigError, match=r"rudder\.max_angel_deg"):
        vessel_from_dict(d)
    d = _raw("tanker_l186")
    d["speed"] = 3.0
    with pytest.raises(ConfigError, match="speed"):
        vessel_from_dict(d)


def test_missing_key_is_named() -> None:
    d = _raw("tanker_l186")
    del d["propeller"]["diameter"]
    with pytest.raises(ConfigError, match=r"propeller\.diameter"):
        vessel_from_dict(d)


@pytest.mark.parametrize(
    ("section", "key", "value", "match"),
    [
        (None, "L_pp", -186.4, r"L_pp: Input should be greater than 0"),
        (None, "mass", 0.0, r"mass: Input should be greater than 0"),
        ("propeller", "diameter", -7.0, r"propeller\.diameter: Input should be greater than 0"),
        ("propeller", "min_rev_s", 1.0, r"propeller\.min_rev_s: Input should be less than or equal to 0"),
        ("rudder", "max_angle_deg", 120.0, r"rudder\.max_angle_deg: Input should be less than or equal to 90"),
        ("propeller", "wake_model", "magic", r"propeller\.wake_model"),
    ],
)
def test_bad_values_name_field_and_range(section: str | None, key: str, value: object, match: str) -> None:
    d = _raw("tanker_l186")
    (d if section is None else d[section])[key] = value
    with pytest.raises(ConfigError, match=match):
        vessel_from_dict(d)


def test_unknown_name(tmp_path: Path) -> None:
    with pytest.raises(UnknownNameError, match="kvlcc2, tanker_l186"):
        load_vessel("titanic")
    bad = tmp_path / "bad.toml"
    bad.write_text("name = [")
    with pytest.raises(ConfigError, match="not valid TOML"):
        load_vessel(bad)


def test_load_by_path(tmp_path: Path) -> None:
    p = tmp_path / "mine.toml"
    p.write_text(resolve("vessels", "tanker_l186").read_text().replace('name = "tanker_l186"', 'name = "mine"'))
    assert load_vessel(p).name == "mine"
