"""Environment configuration: uniform current, steady wind and a long-crested JONSWAP sea (TOML, validated).

Directions: each sub-model with a non-zero speed or height takes exactly one of ``toward_deg`` (direction of
travel, degrees from east counterclockwise, the monograph's "acting at") or ``from_deg`` (nautical: where it
comes from, degrees clockwise from north).  Internally, :attr:`direction` is always "toward", radians from east
counterclockwise.
"""

from __future__ import annotations

import math
import os

from pydantic import Field, model_validator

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


class Environment(StrictModel):
    """Current, wind and waves.  All optional: a missing section means none."""

    name: str = "unnamed"
    description: str = ""
    water_depth: float = Field(default=math.inf, gt=0.0, description="m (only deep water is modelled: inf)")
    current: Current = Current()
    wind: Wind = Wind()
    waves: Waves = Waves()

    @model_validator(mode="after")
    def _deep_water_only(self) -> Environment:
        if math.isfinite(self.water_depth):
            raise ValueError(
                f"water_depth = {self.water_depth} m: only deep water is modelled (deep-water wave dispersion, no "
                "shallow-water hull terms); omit the key"
            )
        return self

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
        """True when there is no current, wind or waves."""
        return self.current.speed == 0.0 and self.wind.speed == 0.0 and self.waves.height == 0.0


def environment_from_dict(data: dict[str, object], source: str = "<dict>") -> Environment:
    """Validate an environment mapping; raises :class:`ConfigError` naming every bad or unknown field."""
    return validate(Environment, data, "environment file", source)


def load_environment(name_or_path: str | os.PathLike[str]) -> Environment:
    """Load a built-in environment by name (``main``, ``case11``, ``calm``) or a TOML file by path."""
    path = resolve("environments", name_or_path)
    data = read_toml(path, "environment")
    data.setdefault("name", path.stem)
    return environment_from_dict(data, str(path))


def builtin_environments() -> list[str]:
    """Names of the built-in environments."""
    return builtin_names("environments")
