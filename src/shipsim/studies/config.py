"""Study files: the channel, the ship, the autopilot, how many runs, and the conditions they meet (TOML, validated).

A study is what a port-channel designer runs: hundreds of fast-time runs of the design ship along the access
channel's centreline, each with its own start offset and its own draw of the conditions, from which the track
envelope and the channel width follow (:mod:`shipsim.studies.stats`).  Unknown keys are rejected; a bad value
is an error naming the field and the allowed range, before any run starts.

Units: SI (m, m/s) except keys ending in ``_deg`` (degrees); positions are metres in the earth frame (x east,
y north).  A sampled value is either a number (fixed) or ``[low, high]`` (drawn uniformly per run).
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import AfterValidator, Field, field_validator, model_validator

from shipsim import resources
from shipsim.models import Finite, StrictModel

Pair = Annotated[list[Finite], Field(min_length=2, max_length=2)]


def _within(lo: float | None, hi: float | None) -> AfterValidator:
    """A check that a sampled value (a number or [low, high]) is ordered and inside [lo, hi]."""

    def check(value: float | list[float]) -> float | list[float]:
        vals = value if isinstance(value, list) else [value]
        if isinstance(value, list) and value[0] > value[1]:
            raise ValueError(f"the range [{value[0]}, {value[1]}] has low > high")
        for v in vals:
            if lo is not None and v < lo:
                raise ValueError(f"{v} is below its lower bound {lo}")
            if hi is not None and v > hi:
                raise ValueError(f"{v} is above its upper bound {hi}")
        return value

    return AfterValidator(check)


Sampled = Finite | Pair
"""A number (fixed) or [low, high] (drawn uniformly per run)."""
Direction = Annotated[Sampled, _within(None, None)]
"""A direction in degrees, fixed or a range."""


class _SampledDirectional(StrictModel):
    toward_deg: Direction | None = Field(default=None, description="direction of travel, deg from east CCW")
    from_deg: Direction | None = Field(default=None, description="nautical direction it comes from, deg from north CW")

    @model_validator(mode="after")
    def _one_direction(self) -> _SampledDirectional:
        if self.toward_deg is not None and self.from_deg is not None:
            raise ValueError("give either toward_deg (from east CCW, toward) or from_deg (nautical, from), not both")
        return self


class SampledCurrent(_SampledDirectional):
    """A uniform current: speed (m/s, 0 to 10) and direction, each fixed or a range."""

    speed: Annotated[Sampled, _within(0.0, 10.0)] = 0.0


class SampledWind(_SampledDirectional):
    """A steady wind at 10 m: speed (m/s, 0 to 60) and direction, each fixed or a range."""

    speed: Annotated[Sampled, _within(0.0, 60.0)] = 0.0


class SampledWaves(_SampledDirectional):
    """A long-crested JONSWAP sea: significant height (m, 0 to 20), peak period (s, 1 to 30) and direction."""

    height: Annotated[Sampled, _within(0.0, 20.0)] = 0.0
    period: Annotated[Sampled, _within(1.0, 30.0)] = 10.0


class Condition(StrictModel):
    """One family of conditions: a fixed environment (a built-in name or a TOML file) or sampled current, wind
    and waves (a missing section is none), and its share of the runs.  ``current_field`` (a CF NetCDF file)
    takes the place of the uniform current, with ``start_time`` (ISO 8601, fixed or [first, last] drawn
    uniformly per run: the tide's phase) the field's time at the run's start."""

    name: str = ""
    weight: Finite = Field(default=1.0, ge=0.0, description="share of the runs (relative to the others)")
    environment: str | None = Field(default=None, description="a built-in environment or a TOML file, fixed")
    current: SampledCurrent | None = None
    current_field: str | None = Field(default=None, description="a CF-convention NetCDF current field")
    start_time: str | Annotated[list[str], Field(min_length=2, max_length=2)] | None = Field(
        default=None, description="the field's time at the run's start, ISO 8601, or [first, last] (sampled)")
    wind: SampledWind | None = None
    waves: SampledWaves | None = None
    tide_m: Annotated[Sampled, _within(-30.0, 30.0)] | None = Field(
        default=None, description="water level above the bathymetry's datum, m, fixed or [low, high] (sampled)")

    @model_validator(mode="after")
    def _fixed_or_sampled(self) -> Condition:
        if self.environment is not None and any(s is not None for s in (self.current, self.wind, self.waves,
                                                                        self.current_field, self.tide_m)):
            raise ValueError("give either environment (fixed) or current/current_field/wind/waves/tide_m "
                             "(sampled), not both")
        if self.current is not None and self.current_field is not None:
            raise ValueError("give either current (uniform) or current_field (a field file), not both")
        if self.start_time is not None:
            if self.current_field is None:
                raise ValueError("start_time needs a current_field")
            from shipsim.environment.current_field import parse_time

            times = self.start_time if isinstance(self.start_time, list) else [self.start_time]
            parsed = [parse_time(t, "start_time") for t in times]
            if len(parsed) == 2 and parsed[0] > parsed[1]:
                raise ValueError(f"start_time [{times[0]}, {times[1]}] has first > last")
        return self

    def label(self, index: int) -> str:
        """The condition's name, or a name made from its index and what it holds."""
        if self.name:
            return self.name
        if self.environment is not None:
            return f"{index}: {Path(self.environment).stem}"
        parts = [k for k in ("current", "current_field", "wind", "waves") if getattr(self, k) is not None]
        return f"{index}: " + ("+".join(parts) if parts else "calm")


class Channel(StrictModel):
    """The channel: its centreline (the autopilot's track), width, depth and the speed along it; the centreline
    and widths typed in metres or read from a GIS file (:mod:`shipsim.studies.gis`)."""

    file: str | None = Field(default=None, description="a GIS vector file (GeoPackage, GeoJSON, Shapefile, KML, "
                                                       "...) holding the centreline and the channel polygon")
    layer: str | None = Field(default=None, description="the file's layer holding the centreline (default: first)")
    centreline_where: str | None = Field(default=None, description="OGR SQL WHERE selecting the centreline")
    polygon_layer: str | None = Field(default=None, description="the layer holding the channel polygon")
    polygon_where: str | None = Field(default=None, description="OGR SQL WHERE selecting the channel polygon")
    crs: str | None = Field(default=None, description="the projected CRS sailed in (EPSG:...); default with a "
                                                      "file: the file's when projected, else the centroid's UTM zone")
    centreline: list[Pair] = Field(description="vertices [x east, y north], m; the track sailed, first to last")
    width: Finite | None = Field(default=None, gt=0.0, description="the whole channel's width, m")
    widths: list[Annotated[float, Field(gt=0.0, allow_inf_nan=False)]] | None = Field(
        default=None, description="one width per leg, m")
    depth: Finite | None = Field(default=None, gt=0.0, description=(
        "water depth, m: every run sails in it (shallow-water terms, squat, under-keel clearance); with a "
        "bathymetry the nominal (maintained) depth, default the raster's shallowest along the centreline"))
    bathymetry: str | None = Field(default=None, description=(
        "a depth raster (GeoTIFF, NetCDF or any raster rasterio reads, or an S-57 cell), m positive down to its "
        "datum, in the sailing CRS or its own: the runs sail in the local depth plus the condition's tide_m"))
    chart: str | None = Field(default=None, description=(
        "an ENC cell (S-57 .000): its dredged area is the channel polygon (the leg widths) and its DRVAL1 the "
        "depth, and the cell the bathymetry, each unless given (shipsim.environment.chart)"))
    dredged_area: str | None = Field(default=None, description="the chart's dredged area: its OBJNAM, LNAM or "
                                                               "FIDN (default: the only one)")
    banks: Literal["vertical", "sloped"] | None = Field(
        default=None, description="model the channel's edges as banks (bank suction and blockage): vertical walls "
                                  "or sloped banks; None (the default): open water of the channel's depth")
    bank_slope: Finite | None = Field(default=None, gt=0.0, description="sloped banks: horizontal run per unit rise")
    speed: Finite | None = Field(default=None, gt=0.0, le=12.0, description="desired surge speed, m/s")
    speeds: list[Annotated[float, Field(gt=0.0, le=12.0, allow_inf_nan=False)]] | None = Field(
        default=None, description="one desired surge speed per leg, m/s")

    @model_validator(mode="before")
    @classmethod
    def _from_files(cls, data: Any) -> Any:
        """With ``file``: the centreline (and, unless given, the widths) read from it, in the sailing CRS; with
        ``bathymetry``: the depth, unless given, from it."""
        if isinstance(data, dict) and data.get("crs") is not None:
            _check_projected(str(data["crs"]))  # before the files are read in it
        data = cls._from_file(data)
        if isinstance(data, dict) and data.get("chart") is not None:
            data = _from_chart(data)
        if isinstance(data, dict) and data.get("bathymetry") is not None:
            data = _bathymetry_depth(data)
        elif isinstance(data, dict) and data.get("depth") is None:
            raise ValueError("give depth (m) or a bathymetry raster")
        return data

    @classmethod
    def _from_file(cls, data: Any) -> Any:
        if not isinstance(data, dict) or data.get("file") is None:
            return data
        import numpy as np

        from shipsim.studies.gis import read_channel_file

        pts, widths, crs = read_channel_file(str(data["file"]), data.get("layer"), data.get("centreline_where"),
                                             data.get("polygon_layer"), data.get("polygon_where"), data.get("crs"))
        out = dict(data)
        given = out.get("centreline")
        if given is not None and not (np.shape(given) == np.shape(pts) and np.allclose(given, pts, rtol=0.0,
                                                                                     atol=1e-6)):
            raise ValueError("give either file (the centreline read from it) or centreline, not both")
        out["centreline"] = pts
        out["crs"] = crs
        if out.get("width") is None and out.get("widths") is None:
            if widths is None:
                raise ValueError(f"{data['file']} has no channel polygon to take the widths from: give width or "
                                 "widths, or polygon_layer / polygon_where")
            out["widths"] = widths
        return out

    @field_validator("crs")
    @classmethod
    def _projected(cls, crs: str | None) -> str | None:
        return _check_projected(crs)

    @field_validator("centreline")
    @classmethod
    def _legs(cls, pts: list[list[float]]) -> list[list[float]]:
        if len(pts) < 2:
            raise ValueError(f"needs at least two points, got {len(pts)}")
        for i in range(1, len(pts)):
            if math.hypot(pts[i][0] - pts[i - 1][0], pts[i][1] - pts[i - 1][1]) < 1e-6:
                raise ValueError(f"points {i - 1} and {i} coincide: a leg of zero length")
        return pts

    @model_validator(mode="after")
    def _per_leg(self) -> Channel:
        legs = len(self.centreline) - 1
        for one, many in (("width", "widths"), ("speed", "speeds")):
            a, b = getattr(self, one), getattr(self, many)
            if (a is None) == (b is None):
                raise ValueError(f"give exactly one of {one} (the whole channel) and {many} (one per leg)")
            if b is not None and len(b) != legs:
                raise ValueError(f"{many} has {len(b)} values for {legs} legs")
        if self.banks is not None and self.widths is not None:
            raise ValueError("banks: modelled banks need one width for the whole channel (width, not widths)")
        if (self.banks == "sloped") != (self.bank_slope is not None):
            raise ValueError("give bank_slope exactly when banks = 'sloped'")
        if self.banks is not None:  # the banks each run will build, checked once before any run
            from shipsim.environment.config import bank_geometry_problem

            problem = bank_geometry_problem(self.centreline, float(self.width or 0.0))
            if problem:
                raise ValueError(f"channel.centreline with channel.width = {self.width:g} m cannot have banks: "
                                 f"{problem}")
        return self

    @property
    def nominal_depth(self) -> float:
        """The channel's (nominal) water depth, m."""
        return float(self.depth or 0.0)

    def environment_banks(self) -> dict[str, Any] | None:
        """The environment's ``banks`` table for this channel (None when its banks are not modelled)."""
        if self.banks is None:
            return None
        out: dict[str, Any] = {"centreline": self.centreline, "width": self.width, "bank": self.banks}
        if self.bank_slope is not None:
            out["slope"] = self.bank_slope
        return out

    @property
    def legs(self) -> int:
        """Number of legs."""
        return len(self.centreline) - 1

    def leg_widths(self) -> list[float]:
        """The width of each leg, m."""
        return list(self.widths) if self.widths is not None else [float(self.width or 0.0)] * self.legs

    def leg_speeds(self) -> list[float]:
        """The desired speed of each leg, m/s."""
        return list(self.speeds) if self.speeds is not None else [float(self.speed or 0.0)] * self.legs


def _check_projected(crs: str | None) -> str | None:
    """``crs`` when pyproj knows it and it is projected; ValueError otherwise."""
    if crs is None:
        return None
    import pyproj

    try:
        c = pyproj.CRS.from_user_input(crs)
    except pyproj.exceptions.CRSError as exc:
        raise ValueError(f"{crs!r} is not a CRS pyproj knows: {exc}") from exc
    if not c.is_projected:
        raise ValueError(f"{crs!r} is not projected: a channel is sailed in metres (a UTM zone, a national grid)")
    return crs


def _from_chart(data: dict[str, Any]) -> dict[str, Any]:
    """The channel mapping with, unless given, its widths from the chart's dredged area, its depth from that
    area's DRVAL1 and its bathymetry the chart."""
    import numpy as np

    from shipsim.environment.chart import dredged_area
    from shipsim.studies.gis import leg_widths

    if data.get("crs") is None:
        raise ValueError("chart: give crs, the projected CRS the centreline is in (or a channel file, whose CRS "
                         "or UTM zone is then sailed in)")
    pts = np.asarray(data.get("centreline") or [], dtype=float)
    poly, depth = dredged_area(str(data["chart"]), data.get("dredged_area"), str(data["crs"]), "channel.chart")
    out = dict(data)
    if out.get("width") is None and out.get("widths") is None and pts.ndim == 2 and pts.shape[0] >= 2:
        out["widths"] = leg_widths(pts, poly, "channel.chart")
    if out.get("depth") is None:
        out["depth"] = depth
    if out.get("bathymetry") is None:
        out["bathymetry"] = out["chart"]
    return out


def _bathymetry_depth(data: dict[str, Any]) -> dict[str, Any]:
    """The channel mapping checked against its bathymetry (it covers the centreline, and has depths everywhere
    inside the channel: the centreline and its edges every 25 m), with its depth, unless given, the raster's
    shallowest along the centreline (m below the datum)."""
    import numpy as np

    from shipsim.environment.bathymetry import depth_along, raster_extent

    path = str(data["bathymetry"])
    crs = data.get("crs")
    pts = np.asarray(data.get("centreline") or [], dtype=float)
    if pts.ndim != 2 or pts.shape[0] < 2:
        return data
    x0, y0, x1, y1 = raster_extent(path, crs, "channel.bathymetry")
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    if lo[0] < x0 or hi[0] > x1 or lo[1] < y0 or hi[1] > y1:
        raise ValueError(f"the bathymetry's grid (x {x0:.1f} to {x1:.1f}, y {y0:.1f} to {y1:.1f} m) does not cover "
                         f"the channel's centreline (x {lo[0]:.1f} to {hi[0]:.1f}, y {lo[1]:.1f} to {hi[1]:.1f} m)")
    widths = data.get("widths") or [data.get("width") or 0.0] * (pts.shape[0] - 1)
    if len(widths) != pts.shape[0] - 1:  # the per-leg check reports it
        return data
    centre, inside = [], []
    for k in range(pts.shape[0] - 1):
        a, b = pts[k], pts[k + 1]
        length = float(np.hypot(*(b - a)))
        t = (b - a) / length
        nrm = np.array([-t[1], t[0]])
        for f in np.linspace(0.0, 1.0, max(2, int(length / 25.0) + 1)):
            p = a + f * (b - a)
            centre.append(p)
            inside += [p + 0.45 * float(widths[k]) * nrm, p - 0.45 * float(widths[k]) * nrm]
    c = depth_along(path, crs, np.asarray(centre), "channel.bathymetry")
    e = depth_along(path, crs, np.asarray(inside), "channel.bathymetry")
    bad = np.flatnonzero(~np.isfinite(np.concatenate([c, e])))
    if bad.size:
        p = np.concatenate([np.asarray(centre), np.asarray(inside)])[bad[0]]
        raise ValueError(f"the bathymetry has no depth (NaN, no data) inside the channel at x {p[0]:.1f}, "
                         f"y {p[1]:.1f} m ({bad.size} of the points checked every 25 m)")
    out = dict(data)
    if out.get("depth") is None:
        out["depth"] = float(np.min(c))
    return out


class Start(StrictModel):
    """The spread of the start around the first centreline point, heading along leg 1."""

    lateral_sd_m: Finite = Field(default=0.0, ge=0.0, le=1000.0, description="standard deviation across leg 1, m")
    heading_sd_deg: Finite = Field(default=0.0, ge=0.0, le=45.0, description="standard deviation of the heading, deg")
    u: Finite | None = Field(default=None, gt=0.0, le=12.0, description="initial surge, m/s (default: leg 1's speed)")
    propeller: Finite | None = Field(
        default=None, ge=-10.0, le=10.0,
        description="initial propeller rate, rev/s (default: the self-propulsion rate at the initial surge in the "
        "channel's depth, a ship underway; 0: the propeller spins up from rest)")


class PiancInputs(StrictModel):
    """Design inputs of the PIANC (2014) concept width that a simulation does not give."""

    manoeuvrability: Literal["good", "moderate", "poor"] = Field(
        default="moderate", description="the ship's manoeuvrability class at this depth (W_BM 1.3B / 1.5B / 1.8B)")
    aids_to_navigation: Literal["excellent", "good", "moderate"] = "good"
    bottom: Literal["smooth_soft", "rough_hard"] = "smooth_soft"
    cargo_hazard: Literal["low", "medium", "high"] = "low"
    bank: Literal["sloping", "steep_hard"] = Field(default="sloping", description="the channel's edges")


class Study(StrictModel):
    """A fast-time channel study."""

    name: str = Field(pattern=r"^[A-Za-z0-9_.-]{1,64}$")
    description: str = ""
    vessel: str = "tanker_l186"
    autopilot: Literal["monograph", "robust"] = Field(
        default="monograph", description="the autopilot profile: monograph (faithful) or robust (docs/gnc.md)")
    runs: int = Field(default=200, ge=1, le=100_000, description="total runs, split over the conditions by weight")
    seed: int = Field(default=1, ge=0, lt=2**63)
    bin_m: Finite = Field(default=100.0, gt=0.0, le=10_000.0, description="chainage bin of the statistics, m")
    sensor_noise: bool = Field(default=True, description="GPS/IMU noise on the autopilot's inputs")
    time_limit_s: Finite | None = Field(
        default=None, gt=0.0, le=86_400.0,
        description="per run, s (default: twice the passage time at the legs' speeds, plus 600 s)")
    R_w: Finite = Field(default=50.0, ge=0.0, description="waypoint acceptance radius, m")
    channel: Channel
    start: Start = Start()
    conditions: list[Condition] = Field(min_length=1)
    pianc: PiancInputs = PiancInputs()

    @model_validator(mode="after")
    def _weights(self) -> Study:
        total = sum(c.weight for c in self.conditions)
        if not total > 0.0:
            raise ValueError(f"conditions: the weights sum to {total}; they must sum to a positive number")
        for i, c in enumerate(self.conditions):
            if c.current_field is not None:
                _check_field_covers(self, i, c)
            if c.tide_m is not None and self.channel.bathymetry is None:
                raise ValueError(f"conditions.{i}.tide_m needs the channel's bathymetry")
        return self

    def with_runs(self, runs: int | None) -> Study:
        """The same study with another number of runs (validated)."""
        if runs is None:
            return self
        return study_from_dict({**self.model_dump(mode="json"), "runs": runs}, f"study {self.name!r} with --runs")

    def with_autopilot(self, autopilot: str | None) -> Study:
        """The same study sailed by another autopilot profile (validated: a bad name is a ConfigError naming the
        allowed ones)."""
        if autopilot is None:
            return self
        return study_from_dict({**self.model_dump(mode="json"), "autopilot": autopilot},
                               f"study {self.name!r} with --autopilot")


def _check_field_covers(study: Study, index: int, c: Condition) -> None:
    """A condition's current field must read, hold its start times and cover the channel (ConfigError naming the
    key otherwise)."""
    from shipsim.environment.current_field import load_current_field
    from shipsim.vessel import load_vessel

    key = f"conditions.{index}.current_field"
    times = c.start_time if isinstance(c.start_time, list) else [c.start_time]
    draft = load_vessel(study.vessel).draft
    for t in times:
        _, info = load_current_field(str(c.current_field), sail_crs=study.channel.crs, draft=draft, start_time=t,
                                     key=key)
    pts = study.channel.centreline
    xs, ys = [p[0] for p in pts], [p[1] for p in pts]
    x0, y0, x1, y1 = info.extent
    if min(xs) < x0 or max(xs) > x1 or min(ys) < y0 or max(ys) > y1:
        raise ValueError(f"{key}: the field's grid (x {x0:.1f} to {x1:.1f}, y {y0:.1f} to {y1:.1f} m) does not cover "
                         f"the channel's centreline (x {min(xs):.1f} to {max(xs):.1f}, y {min(ys):.1f} to "
                         f"{max(ys):.1f} m)")


def _absolute_paths(data: dict[str, Any], base: Path) -> dict[str, Any]:
    """The study mapping with its file paths (the channel's file, the conditions' fields and environments that
    are files) made absolute from the study file's folder ``base``."""
    def fix(value: Any) -> Any:
        if isinstance(value, str) and not os.path.isabs(value) and (base / value).exists():
            return str((base / value).resolve())
        return value

    out = dict(data)
    if isinstance(out.get("channel"), dict):
        out["channel"] = dict(out["channel"])
        for k in ("file", "bathymetry", "chart"):
            if k in out["channel"]:
                out["channel"][k] = fix(out["channel"][k])
    if isinstance(out.get("conditions"), list):
        conds = []
        for c in out["conditions"]:
            if isinstance(c, dict):
                c = dict(c)
                for k in ("current_field", "environment"):
                    if k in c:
                        c[k] = fix(c[k])
            conds.append(c)
        out["conditions"] = conds
    return out


def study_from_dict(data: dict[str, Any], source: str = "<dict>") -> Study:
    """Validate a mapping into a :class:`Study`; :class:`~shipsim.errors.ConfigError` names each bad field."""
    return resources.validate(Study, data, "study", source)


def load_study(name_or_path: str | os.PathLike[str]) -> Study:
    """A built-in study by name (``demo_channel``, ``shallow_sbend``) or a study TOML file by path."""
    path = resources.resolve("studies", name_or_path)
    data = _absolute_paths(resources.read_toml(Path(path), "study"), Path(path).parent)
    return study_from_dict(data, str(path))


def builtin_studies() -> list[str]:
    """Names of the built-in studies."""
    return resources.builtin_names("studies")


__all__ = ["Channel", "Condition", "PiancInputs", "SampledCurrent", "SampledWaves", "SampledWind", "Start", "Study",
           "builtin_studies", "load_study", "study_from_dict"]
