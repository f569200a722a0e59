"""The environment as the compiled kernels take it: a named record built once from the validated
:class:`~shipsim.environment.config.Environment` for one ship (its draught and length) and one wave seed.

Directions are "toward", radians from east counterclockwise; velocities are earth-frame components (m/s).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from shipsim.environment.bathymetry import NO_BATHYMETRY, Bathymetry, load_bathymetry
from shipsim.environment.config import Environment
from shipsim.environment.current_field import NO_FIELD, CurrentField, load_current_field
from shipsim.environment.waves import WaveField, drift_sum, wave_components, wave_field

NO_SEGMENTS = np.zeros((0, 5))
"""The centreline segments of an environment without banks."""


def centreline_segments(centreline: list[list[float]]) -> np.ndarray:
    """The segments of a centreline polyline (earth frame, m) as rows (x0, y0, unit x, unit y, length)."""
    pts = np.asarray(centreline, dtype=np.float64)
    d = pts[1:] - pts[:-1]
    length = np.hypot(d[:, 0], d[:, 1])
    return np.column_stack([pts[:-1, 0], pts[:-1, 1], d[:, 0] / length, d[:, 1] / length, length])

class EnvironmentParams(NamedTuple):
    """Current, wind and waves for the kernels (SI, interface frame)."""

    current_east: float
    """Current velocity, east component, m/s."""
    current_north: float
    """Current velocity, north component, m/s."""
    wind_east: float
    """Wind velocity (toward), east component, m/s."""
    wind_north: float
    """Wind velocity (toward), north component, m/s."""
    air_density: float
    """kg/m^3."""
    wave_direction: float
    """Wave travel direction mu, rad from east CCW."""
    wave_cos: float
    """cos(mu)."""
    wave_sin: float
    """sin(mu)."""
    drift_weight: float
    """Mean-drift weight S = sum A_k^2 (1 - exp(-2 k d)) for this ship's draught, m^2 (0: no drift)."""
    waves: WaveField
    """The wave components and their hull transfer tables for this ship's length."""
    bank_segments: np.ndarray = NO_SEGMENTS
    """The channel's centreline as segment rows (x0, y0, unit x, unit y, length), m (none without banks)."""
    bank_half_width: float = 0.0
    """Half the channel's bottom width (centreline to each bank line, at the toe), m (0 without banks)."""
    field: CurrentField = NO_FIELD
    """A current field in space and time (:mod:`shipsim.environment.current_field`; none: the uniform current)."""
    bathymetry: Bathymetry = NO_BATHYMETRY
    """The water depth under the run (:mod:`shipsim.environment.bathymetry`; none: the uniform water depth)."""


def environment_params(environment: Environment, *, draft: float, length: float, seed: int,
                       beam: float = 0.0) -> EnvironmentParams:
    """The kernels' record of ``environment`` for a ship of ``draft``, ``length`` and ``beam`` (m), waves from
    ``seed``."""
    env = environment
    c, w = env.current, env.wind
    comps = wave_components(env.waves, seed)
    return EnvironmentParams(
        current_east=c.speed * math.cos(c.direction),
        current_north=c.speed * math.sin(c.direction),
        wind_east=w.speed * math.cos(w.direction),
        wind_north=w.speed * math.sin(w.direction),
        air_density=w.air_density,
        wave_direction=env.waves.direction,
        wave_cos=math.cos(env.waves.direction),
        wave_sin=math.sin(env.waves.direction),
        drift_weight=drift_sum(comps, draft),
        waves=wave_field(comps, length),
        bank_segments=centreline_segments(env.banks.centreline) if env.banks is not None else NO_SEGMENTS,
        bank_half_width=0.5 * env.banks.width if env.banks is not None else 0.0,
        field=NO_FIELD if env.current_field is None else load_current_field(
            env.current_field, sail_crs=env.crs, draft=draft, start_time=env.start_time,
            key="environment.current_field")[0],
        bathymetry=NO_BATHYMETRY if env.bathymetry is None else load_bathymetry(
            env.bathymetry, sail_crs=env.crs, tide_m=env.tide_m, length=length, beam=beam,
            key="environment.bathymetry"),
    )


__all__ = ["EnvironmentParams", "environment_params"]
