"""The PIANC WG121 (2014) concept-design width of a one-way channel, for the study's ship and conditions.

W = W_BM + sum W_i + W_BR + W_BG (one-way), in beams B.  The class of each factor is derived from the study (its
speed, the largest cross and longitudinal current and cross wind its conditions can give over every leg, the
largest significant wave height, the depth over the draught) or taken from the study's ``[pianc]`` design inputs
(manoeuvrability, aids to navigation, bottom, cargo hazard, bank type), and printed beside the width.

Sources (``shared/reference/fast-time-and-channel-design.md``): W_BM and the rows for vessel speed, cross wind,
cross current and longitudinal current are verified against Kubla's transcription of PIANC 2014; the rows for
waves, aids to navigation, bottom surface, depth, cargo hazard and bank clearance come from third-party code
(pyCoastal) and stay marked ``verified: False`` here and in every output.  The outer-channel (open water)
columns are used.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import asdict, dataclass
from typing import Any

from shipsim.conventions import KNOT
from shipsim.environment import load_environment
from shipsim.studies.config import Study
from shipsim.vessel import load_vessel

SPEED_COLUMN = {"fast": 0, "moderate": 1, "slow": 2}

W_BM = {"good": 1.3, "moderate": 1.5, "poor": 1.8}
VESSEL_SPEED = (0.1, 0.0, 0.0)
CROSS_WIND = {"mild": (0.1, 0.2, 0.3), "moderate": (0.3, 0.4, 0.6), "severe": (0.5, 0.7, 1.1)}
CROSS_CURRENT = {"negligible": (0.0, 0.0, 0.0), "low": (0.2, 0.25, 0.3), "moderate": (0.5, 0.7, 1.0),
                 "strong": (1.0, 1.2, 1.6)}
LONG_CURRENT = {"low": (0.0, 0.0, 0.0), "moderate": (0.0, 0.1, 0.2), "strong": (0.1, 0.2, 0.4)}
WAVES = {"low": 0.0, "moderate": 0.5, "high": 1.0}  # unverified
AIDS = {"excellent": 0.0, "good": 0.2, "moderate": 0.4}  # unverified
BOTTOM = {"smooth_soft": 0.1, "rough_hard": 0.2}  # unverified; applies where h < 1.5 T
DEPTH = {"deep": 0.0, "moderate": 0.1, "shallow": 0.2}  # unverified
CARGO = {"low": 0.0, "medium": 0.5, "high": 1.0}  # unverified
BANK = {"sloping": (0.7, 0.5, 0.3), "steep_hard": (1.3, 1.0, 0.5)}  # unverified, per side


@dataclass(frozen=True)
class PiancRow:
    """One term of the width: its factor, the class found, the value in beams and in metres."""

    factor: str
    cls: str
    beams: float
    metres: float
    verified: bool
    basis: str


@dataclass(frozen=True)
class PiancWidth:
    """The concept width and its terms."""

    rows: tuple[PiancRow, ...]
    beam_m: float

    @property
    def width_m(self) -> float:
        """Sum of every term, m (the unverified rows included)."""
        return sum(r.metres for r in self.rows)

    @property
    def verified_width_m(self) -> float:
        """Sum of the verified terms only, m."""
        return sum(r.metres for r in self.rows if r.verified)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: the widths and each row (``class`` for the class found)."""
        return {"width_m": self.width_m, "verified_width_m": self.verified_width_m, "beam_m": self.beam_m,
                "rows": [{**{k: v for k, v in asdict(r).items() if k != "cls"}, "class": r.cls} for r in self.rows]}


def speed_class(speed_m_s: float) -> str:
    """PIANC's vessel speed class: fast > 12 kn, moderate 8-12 kn, slow below 8 kn (the table starts at 5 kn)."""
    kn = speed_m_s / KNOT
    return "fast" if kn > 12.0 else ("moderate" if kn >= 8.0 else "slow")


def _upper(value: float | list[float]) -> float:
    return float(value[1]) if isinstance(value, list) else float(value)


def _direction_range(section: Any) -> tuple[float, float] | None:
    """The 'toward' directions (rad, from east CCW) a sampled section can take, as (low, high); None: no
    direction."""
    from shipsim.conventions import from_deg_to_toward_rad

    if section.toward_deg is not None:
        v = section.toward_deg
        lo, hi = (v[0], v[1]) if isinstance(v, list) else (v, v)
        return math.radians(lo), math.radians(hi)
    if section.from_deg is not None:
        v = section.from_deg
        lo, hi = (v[0], v[1]) if isinstance(v, list) else (v, v)
        a, b = from_deg_to_toward_rad(lo), from_deg_to_toward_rad(hi)
        return min(a, b), max(a, b)  # toward = 270 deg - from: a from-range maps onto a toward-range
    return None


def _components(speed: float, directions: tuple[float, float] | None, legs: list[float]) -> tuple[float, float]:
    """The largest |cross| and |along| components (m/s) over the legs' directions and the direction range."""
    if speed <= 0.0 or directions is None:
        return 0.0, 0.0
    lo, hi = directions
    angles = [lo + (hi - lo) * k / 36.0 for k in range(37)]
    cross = max(abs(speed * math.sin(a - leg)) for a in angles for leg in legs)
    along = max(abs(speed * math.cos(a - leg)) for a in angles for leg in legs)
    return cross, along


def _field_components(study: Study, path: str) -> tuple[float, float]:
    """The largest |cross| and |along| components (m/s) of a current field along the centreline (every 25 m of
    each leg, every frame of the field)."""
    import numpy as np

    from shipsim.environment.current_field import load_current_field, sample
    from shipsim.vessel import load_vessel

    cf, _ = load_current_field(path, sail_crs=study.channel.crs, draft=load_vessel(study.vessel).draft,
                               start_time=None)
    cross = along = 0.0
    pts = study.channel.centreline
    for a, b in itertools.pairwise(pts):
        length = math.hypot(b[0] - a[0], b[1] - a[1])
        tx, ty = (b[0] - a[0]) / length, (b[1] - a[1]) / length
        for f in np.linspace(0.0, 1.0, max(2, int(length / 25.0) + 1)):
            x, y = a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])
            for k in range(cf.u.shape[0]):
                ce, cn = sample(cf, x, y, cf.t0 + k * cf.dt)[:2]
                cross = max(cross, abs(-ce * ty + cn * tx))
                along = max(along, abs(ce * tx + cn * ty))
    return cross, along


def design_conditions(study: Study) -> dict[str, float]:
    """The worst the study's conditions give over its legs: cross and longitudinal current (m/s), cross wind
    (m/s), significant wave height (m)."""
    pts = study.channel.centreline
    legs = [math.atan2(b[1] - a[1], b[0] - a[0]) for a, b in itertools.pairwise(pts)]
    out = {"cross_current": 0.0, "long_current": 0.0, "cross_wind": 0.0, "wave_height": 0.0}
    for c in study.conditions:
        if c.weight <= 0.0:
            continue
        if c.environment is not None:
            env = load_environment(c.environment)
            cur = _components(env.current.speed, (env.current.direction,) * 2, legs)
            wind = _components(env.wind.speed, (env.wind.direction,) * 2, legs)
            hs = env.waves.height
        else:
            cur = _components(_upper(c.current.speed), _direction_range(c.current), legs) if c.current else (0, 0)
            if c.current_field is not None:
                cur = _field_components(study, str(c.current_field))
            wind = _components(_upper(c.wind.speed), _direction_range(c.wind), legs) if c.wind else (0, 0)
            hs = _upper(c.waves.height) if c.waves else 0.0
        out["cross_current"] = max(out["cross_current"], cur[0])
        out["long_current"] = max(out["long_current"], cur[1])
        out["cross_wind"] = max(out["cross_wind"], wind[0])
        out["wave_height"] = max(out["wave_height"], hs)
    return out


def pianc_width(study: Study) -> PiancWidth:
    """The concept-design width of the study's channel for its ship and conditions (see the module docstring)."""
    vessel = load_vessel(study.vessel)
    B = vessel.beam
    speed = max(study.channel.leg_speeds())
    sc = speed_class(speed)
    col = SPEED_COLUMN[sc]
    d = design_conditions(study)
    p = study.pianc
    rows: list[PiancRow] = []

    def add(factor: str, cls: str, beams: float, verified: bool, basis: str) -> None:
        rows.append(PiancRow(factor, cls, beams, beams * B, verified, basis))

    add("basic manoeuvring lane W_BM", p.manoeuvrability, W_BM[p.manoeuvrability], True, "design input")
    add("vessel speed", sc, VESSEL_SPEED[col], True, f"{speed / KNOT:.1f} kn")
    wind_kn = d["cross_wind"] / KNOT
    wind_cls = "mild" if wind_kn < 15.0 else ("moderate" if wind_kn <= 33.0 else "severe")
    add("cross wind", wind_cls, CROSS_WIND[wind_cls][col], True, f"{wind_kn:.1f} kn across a leg")
    cc_kn = d["cross_current"] / KNOT
    cc_cls = ("negligible" if cc_kn <= 0.2 else "low" if cc_kn <= 0.5 else "moderate" if cc_kn <= 1.5
              else "strong")
    add("cross current", cc_cls, CROSS_CURRENT[cc_cls][col], cc_kn <= 2.0,
        f"{cc_kn:.2f} kn across a leg" + ("" if cc_kn <= 2.0 else " (beyond the table's 2 kn)"))
    lc_kn = d["long_current"] / KNOT
    lc_cls = "low" if lc_kn <= 1.5 else ("moderate" if lc_kn <= 3.0 else "strong")
    add("longitudinal current", lc_cls, LONG_CURRENT[lc_cls][col], True, f"{lc_kn:.2f} kn along a leg")
    hs = d["wave_height"]
    w_cls = "low" if hs < 1.0 else ("moderate" if hs <= 3.0 else "high")
    add("waves", w_cls, WAVES[w_cls], False, f"H_s {hs:.1f} m")
    add("aids to navigation", p.aids_to_navigation, AIDS[p.aids_to_navigation], False, "design input")
    h_t = study.channel.nominal_depth / vessel.draft
    add("bottom surface", p.bottom if h_t < 1.5 else "deep (h >= 1.5 T)", BOTTOM[p.bottom] if h_t < 1.5 else 0.0,
        False, f"h/T {h_t:.2f}")
    depth_cls = "deep" if h_t >= 1.5 else ("moderate" if h_t >= 1.25 else "shallow")
    add("depth", depth_cls, DEPTH[depth_cls], False, f"h/T {h_t:.2f}")
    add("cargo hazard", p.cargo_hazard, CARGO[p.cargo_hazard], False, "design input")
    bank = BANK[p.bank][col]
    add("bank clearance W_BR (port)", p.bank, bank, False, "design input")
    add("bank clearance W_BG (starboard)", p.bank, bank, False, "design input")
    return PiancWidth(tuple(rows), B)


__all__ = ["PiancRow", "PiancWidth", "design_conditions", "pianc_width", "speed_class"]
