"""Environment configuration: uniform current, steady wind, a long-crested JONSWAP sea, the water depth and the
channel's banks (TOML, validated).  A finite ``water_depth`` (m) is shallow water (docs/vessel-model.md section 7).

Directions: each sub-model with a non-zero speed or height takes exactly one of ``toward_deg`` (direction of
travel, degrees from east counterclockwise, the monograph's "acting at") or ``from_deg`` (nautical: where it
comes from, degrees clockwise from north).  Internally, :attr:`direction` is always "toward", radians from east
counterclockwise.
"""

from __future__ import annotations

import math
import os
from typing import Annotated, Literal

from pydantic import Field, field_validator, model_validator

from shipsim.conventions import G, from_deg_to_toward_rad, toward_deg_to_rad
from shipsim.models import StrictModel
from shipsim.resources import builtin_names, read_toml, resolve, validate


class _Directional(StrictModel):
    toward_deg: float | None = Field(default=None, description="direction of travel, deg from east CCW")
    from_deg: float | None = Field(default=None, description="direction it comes from, deg clockwise from north")

    @model_validator(mode="after")
    def _one_direction(self) -> _Directional:
        if self.toward_deg is not None and self.from_deg is not None:
            raise ValueError("give either toward_deg (from east CCW, toward) or from_deg (nautical, from), not both")
        for key in ("toward_deg", "from_deg"):
            val = getattr(self, key)
            if val is not None and not math.isfinite(val):
                raise ValueError(f"{key} must be finite, got {val}")
        if self._magnitude() > 0.0 and self.toward_deg is None and self.from_deg is None:
            raise ValueError(
                "a direction is required: give toward_deg (deg from east CCW, toward) or from_deg "
                "(nautical, deg clockwise from north, from)"
            )
        return self

    def _magnitude(self) -> float:
        """Speed (m/s) or height (m): a direction is required when it is > 0."""
        return 0.0

    @property
    def direction(self) -> float:
        """Direction of travel, rad from east counterclockwise, in [0, 2 pi)."""
        if self.from_deg is not None:
            return from_deg_to_toward_rad(self.from_deg)
        return toward_deg_to_rad(self.toward_deg or 0.0)


class Current(_Directional):
    """Uniform, steady current (flows toward :attr:`direction`)."""

    speed: float = Field(default=0.0, ge=0.0, le=10.0, description="m/s")

    def _magnitude(self) -> float:
        return self.speed


class Wind(_Directional):
    """Steady uniform wind at 10 m (blows toward :attr:`direction`)."""

    speed: float = Field(default=0.0, ge=0.0, le=60.0, description="m/s")
    air_density: float = Field(default=1.224, gt=0.0, description="kg/m^3")

    def _magnitude(self) -> float:
        return self.speed


class Waves(_Directional):
    """Long-crested JONSWAP sea travelling toward :attr:`direction`."""

    height: float = Field(default=0.0, ge=0.0, le=20.0, description="significant wave height H_s, m")
    period: float = Field(default=10.0, gt=1.0, le=30.0, description="peak period T_p, s")
    gamma: float = Field(default=3.3, ge=1.0, le=10.0, description="JONSWAP peak enhancement factor")
    components: int = Field(default=24, ge=1, le=400, description="number of harmonic components")
    omega_min_ratio: float = Field(default=0.55, gt=0.0, lt=1.0, description="lowest frequency / peak frequency")
    omega_max_ratio: float = Field(default=2.6, gt=1.0, le=10.0, description="highest frequency / peak frequency")

    def _magnitude(self) -> float:
        return self.height


Point = Annotated[list[Annotated[float, Field(allow_inf_nan=False)]], Field(min_length=2, max_length=2)]


def bank_geometry_problem(centreline: list[list[float]], width: float) -> str | None:
    """Why a channel of ``width`` (m) along ``centreline`` (vertices [x, y], m) cannot have banks, or None.

    Each bank line is the centreline offset by half the width (mitred joins).  GEOS may return it as several parts
    that touch end to end (two of its pieces collinear, as where a bypass returns to the line of an earlier leg);
    they are merged first.  The channel is refused when the centreline crosses itself, when a merged bank line is
    still in parts (GEOS cuts out what comes within half the width of the centreline: another stretch of the
    channel overlaps it) or is not one simple line (a bend too sharp for the width).  (GEOS builds an offset curve
    from the buffer's boundary, so what is left of a bank line is never nearer the centreline than half the
    width: a cut is how an overlap shows.)"""
    import shapely

    line = shapely.LineString(centreline)
    if not line.is_simple:
        return "centreline: the line crosses itself"
    half = 0.5 * float(width)
    for side, sign in (("port", 1.0), ("starboard", -1.0)):
        edge = shapely.offset_curve(line, sign * half, join_style="mitre")
        if edge.geom_type == "MultiLineString":
            edge = shapely.line_merge(edge)
        if edge.geom_type == "MultiLineString":  # a gap: GEOS cut what came within width/2 of the centreline
            a, b = shapely.get_coordinates(edge.geoms[0])[-1], shapely.get_coordinates(edge.geoms[1])[0]
            return (f"the {side} bank line (centreline offset by width/2 = {half:g} m) is cut between ({a[0]:.0f}, "
                    f"{a[1]:.0f}) and ({b[0]:.0f}, {b[1]:.0f}): another stretch of the channel comes within width/2 "
                    "of it there (the channel overlaps itself, or a bend is too sharp for this width)")
        if edge.is_empty or edge.geom_type != "LineString" or not edge.is_simple:
            return (f"the {side} bank line (centreline offset by width/2 = {half:g} m) crosses itself: a bend is too "
                    "sharp for this width")
    return None


class Banks(StrictModel):
    """A straight-sided channel: its centreline (earth frame, m), its bottom width and its bank type.

    The two banks are the centreline offset by half the width to port and to starboard (the bank lines).  A
    ``vertical`` bank is a wall from the bottom to the surface (a canal: cross-section ``width * h``); a ``sloped``
    bank rises at 1 : ``slope`` (horizontal over vertical) from the bottom edge, so the surface width is
    ``width + 2 slope h`` and the cross-section ``(width + slope h) h``.  The distance to a sloped bank is measured
    to its toe (the bottom edge), the conservative choice.
    """

    centreline: list[Point] = Field(min_length=2, description="vertices [x east, y north], m")
    width: float = Field(gt=0.0, allow_inf_nan=False, description="bottom width between the bank toes, m")
    bank: Literal["vertical", "sloped"] = Field(default="vertical", description="vertical wall or sloped bank")
    slope: float | None = Field(default=None, gt=0.0, allow_inf_nan=False,
                                description="sloped bank: horizontal run per unit rise (1:slope)")

    @field_validator("centreline")
    @classmethod
    def _legs(cls, pts: list[list[float]]) -> list[list[float]]:
        for i in range(1, len(pts)):
            if math.hypot(pts[i][0] - pts[i - 1][0], pts[i][1] - pts[i - 1][1]) < 1e-6:
                raise ValueError(f"points {i - 1} and {i} coincide: a leg of zero length")
        return pts

    @model_validator(mode="after")
    def _geometry(self) -> Banks:

        if (self.bank == "sloped") != (self.slope is not None):
            raise ValueError("give slope (1:slope) exactly when bank = 'sloped'")
        problem = bank_geometry_problem(self.centreline, self.width)
        if problem:
            raise ValueError(problem)
        return self

    def surface_width(self, depth: float) -> float:
        """Width at the water surface, m, for water depth ``depth`` (m)."""
        return self.width + (2.0 * (self.slope or 0.0) * depth if self.bank == "sloped" else 0.0)

    def cross_section(self, depth: float) -> float:
        """Wetted cross-section of the channel, m^2, for water depth ``depth`` (m)."""
        return 0.5 * (self.width + self.surface_width(depth)) * depth


class Environment(StrictModel):
    """Current, wind, waves, the water depth and the channel's banks.  All optional: a missing section means
    none, a missing depth deep water."""

    name: str = "unnamed"
    description: str = ""
    water_depth: float = Field(default=math.inf, gt=0.0,
                               description="m; inf (the default) is deep water: no shallow-water terms, no squat")
    current: Current = Current()
    wind: Wind = Wind()
    waves: Waves = Waves()
    banks: Banks | None = Field(default=None, description="the channel's banks (needs a finite water_depth)")
    current_field: str | None = Field(
        default=None, description="a CF-convention NetCDF current field (u, v by standard name; in space and time), "
                                  "replacing the uniform current (shipsim.environment.current_field)")
    start_time: str | None = Field(
        default=None, description="ISO 8601 time of the field at the run's start (default: its first time)")
    crs: str | None = Field(
        default=None, description="the projected CRS the run's x/y are in (for example EPSG:32631); needed when a "
                                  "field file is in another CRS")
    bathymetry: str | None = Field(
        default=None, description="a depth raster (GeoTIFF or any raster rasterio reads, NetCDF grids included), "
                                  "m positive down to its datum: the run sails in the local depth "
                                  "(shipsim.environment.bathymetry); water_depth is then the nominal depth "
                                  "(default: the median wet depth of the raster)")
    tide_m: float = Field(default=0.0, ge=-30.0, le=30.0, allow_inf_nan=False,
                          description="water level above the bathymetry's datum, m")

    @model_validator(mode="before")
    @classmethod
    def _nominal_depth(cls, data: object) -> object:
        """With a ``bathymetry`` and no ``water_depth``: the raster's median wet depth plus ``tide_m``."""
        if not isinstance(data, dict):
            return data
        if data.get("tide_m") not in (None, 0.0) and data.get("bathymetry") is None:
            raise ValueError("tide_m (the water level above a bathymetry's datum) needs a bathymetry")
        if data.get("bathymetry") is not None and data.get("water_depth") in (None, math.inf, "inf"):
            import numpy as np

            from shipsim.environment.bathymetry import read_raster

            raw, _, _ = read_raster(str(data["bathymetry"]), data.get("crs"), "environment.bathymetry")
            wet = raw[np.isfinite(raw)] + float(data.get("tide_m") or 0.0)
            wet = wet[wet > 0.0]
            if not wet.size:
                raise ValueError(f"bathymetry {data['bathymetry']}: no wet cell (every depth is no data or dry)")
            data = {**data, "water_depth": float(np.median(wet))}
        return data

    @model_validator(mode="after")
    def _banks_need_depth(self) -> Environment:
        if self.banks is not None and not math.isfinite(self.water_depth):
            raise ValueError("banks: a channel needs a finite water_depth (m)")
        if self.current_field is not None and self.current.speed > 0.0:
            raise ValueError("give either current (uniform) or current_field (a field file), not both")
        if self.start_time is not None and self.current_field is None:
            raise ValueError("start_time needs a current_field")
        if self.crs is not None:
            import pyproj

            try:
                crs = pyproj.CRS.from_user_input(self.crs)
            except pyproj.exceptions.CRSError as exc:
                raise ValueError(f"crs {self.crs!r} is not a CRS pyproj knows: {exc}") from exc
            if not crs.is_projected:
                raise ValueError(f"crs {self.crs!r} is not projected: a run sails in metres (for example a UTM "
                                 "zone, EPSG:326xx)")
        return self

    @property
    def channel_area(self) -> float:
        """Wetted cross-section of the channel A_c, m^2 (inf: no banks, unrestricted width)."""
        return self.banks.cross_section(self.water_depth) if self.banks is not None else math.inf

    @property
    def channel_surface_width(self) -> float:
        """Width of the channel at the water surface, m (inf: no banks)."""
        return self.banks.surface_width(self.water_depth) if self.banks is not None else math.inf

    @property
    def is_shallow(self) -> bool:
        """True when the water depth is finite (the shallow-water terms, squat and UKC are computed)."""
        return math.isfinite(self.water_depth)

    @property
    def wave_peak_frequency(self) -> float:
        """Spectral peak frequency 2 pi / T_p, rad/s (0.0 when there are no waves)."""
        return 2.0 * math.pi / self.waves.period if self.waves.height > 0.0 else 0.0

    def encounter_frequency(self, speed: float, theta: float) -> float:
        """Encounter frequency of the spectral peak, rad/s, for a ship at ``speed`` (m/s) heading ``theta``.

        w_e = w_p - w_p^2 U cos(chi) / g with chi = wave direction - theta (deep water; 0 following seas).  The
        magnitude is returned (it is 0.0 with no waves).
        """
        wp = self.wave_peak_frequency
        chi = self.waves.direction - theta
        return abs(wp - wp * wp * speed * math.cos(chi) / G)

    @property
    def is_calm(self) -> bool:
        """True when there is no current, wind or waves (whatever the depth)."""
        return (self.current.speed == 0.0 and self.current_field is None and self.wind.speed == 0.0
                and self.waves.height == 0.0)


def environment_from_dict(data: dict[str, object], source: str = "<dict>") -> Environment:
    """Validate an environment mapping; raises :class:`ConfigError` naming every bad or unknown field."""
    return validate(Environment, data, "environment file", source)


def load_environment(name_or_path: str | os.PathLike[str]) -> Environment:
    """Load a built-in environment by name (``main``, ``case11``, ``calm``) or a TOML file by path."""
    path = resolve("environments", name_or_path)
    data = read_toml(path, "environment")
    data.setdefault("name", path.stem)
    for key in ("current_field", "bathymetry"):
        f = data.get(key)
        if isinstance(f, str) and not os.path.isabs(f):  # a file beside the environment file
            data[key] = str((path.parent / f).resolve())
    return environment_from_dict(data, str(path))


def builtin_environments() -> list[str]:
    """Names of the built-in environments."""
    return builtin_names("environments")
