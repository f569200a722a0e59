"""Bathymetry: a surveyed depth raster under the run, sampled by the kernels (the local depth at every step).

A raster (GeoTIFF or anything else rasterio/GDAL reads, NetCDF grids included; or an S-57 chart cell, ``.000``,
gridded by :func:`shipsim.environment.chart.chart_grid`) holds the depth **positive down** to its datum, m; the
water level above that datum (``tide_m``) is added, so the kernels see the water depth h(x, y) = depth + tide.
Cells at or above the water (h <= 0) and no-data cells outside the channel are dry: a hull over them grounds.  The
raster is read once per (file, sailing CRS, tide) into a :class:`Bathymetry` record: a north-up regular grid of
cell centres in the sailing CRS (reprojected bilinearly by rasterio when the file is in another CRS, at its own
resolution).  :func:`depth_at` is bilinear inside the grid and takes the edge value outside it.

What the kernels do with it (docs/vessel-model.md, "Bathymetry"): the hull, propeller and rudder coefficients
and Romisch's squat at the local h/T at midship (:mod:`shipsim.vessel.depth_table`), and ``grounded`` when the
under-keel clearance reaches 0 at any of :data:`N_OUTLINE` points of the hull's waterline outline (the sinkage
there from the bow's and the stern's), so a bank shoaling under the bilge stops a run.
"""

from __future__ import annotations

import functools
import math
from pathlib import Path
from typing import NamedTuple

import numba
import numpy as np

from shipsim.environment.current_field import _cell
from shipsim.errors import ConfigError


class Bathymetry(NamedTuple):
    """The water depth on a regular grid for the kernels (no rows: no bathymetry)."""

    x0: float
    """x (east) of the first grid column's centres, m."""
    y0: float
    """y (north) of the first grid row's centres, m."""
    dx: float
    """Grid spacing in x, m (> 0)."""
    dy: float
    """Grid spacing in y, m (> 0)."""
    depth: np.ndarray
    """Water depth h (depth below the datum plus the water level), m, float64[n_y, n_x]; <= 0: dry."""
    outline: np.ndarray
    """Body points (forward m, port m) where the clearance is checked, float64[N_OUTLINE, 2]."""
    shallowest: np.ndarray
    """At each node, the smallest depth within half the hull's length plus 1.5 cells, m, float64[n_y, n_x]: its
    bilinear value at midship bounds the depth under every outline point from below, so the kernels check the
    outline only where it is within the squat of the draught."""


NO_BATHYMETRY = Bathymetry(0.0, 0.0, 1.0, 1.0, np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((0, 0)))
"""No bathymetry (the environment's uniform water depth holds)."""

N_OUTLINE = 10
"""Outline points checked for grounding: the bow and stern on the centreline and four each side along the
parallel body and the bilges."""


def hull_check_points(length: float, beam: float) -> np.ndarray:
    """The :data:`N_OUTLINE` body points (forward, port) m of the grounding check for a hull of ``length`` and
    ``beam`` m: bow, stern, and at -0.45, -0.15, 0.15, 0.4 L both sides at the half beam."""
    pts = [(0.5 * length, 0.0), (-0.5 * length, 0.0)]
    for f in (-0.45, -0.15, 0.15, 0.4):
        pts += [(f * length, 0.5 * beam), (f * length, -0.5 * beam)]
    return np.asarray(pts, dtype=np.float64)


@numba.njit(cache=True, inline="always")
def depth_at(b: Bathymetry, x: float, y: float) -> float:
    """The water depth h (m) at (x, y): bilinear, the edge value outside the grid."""
    return grid_at(b, b.depth, x, y)


@numba.njit(cache=True, inline="always")
def grid_at(b: Bathymetry, d: np.ndarray, x: float, y: float) -> float:
    """Bilinear value of the grid ``d`` (on the bathymetry's nodes) at (x, y), the edge value outside it."""
    i, fx, _ = _cell((x - b.x0) / b.dx, d.shape[1])
    j, fy, _ = _cell((y - b.y0) / b.dy, d.shape[0])
    lo = d[j, i] + fx * (d[j, i + 1] - d[j, i])
    hi = d[j + 1, i] + fx * (d[j + 1, i + 1] - d[j + 1, i])
    return lo + fy * (hi - lo)


@functools.lru_cache(maxsize=8)
def read_raster(path: str, sail_crs: str | None, key: str = "bathymetry"
                ) -> tuple[np.ndarray, tuple[float, float, float, float], str | None]:
    """(depth below the datum float64[n_y, n_x] ascending in y, NaN where no data; (x0, y0, dx, dy) of the cell
    centres in the sailing frame; the file's CRS as text) of a raster."""
    import rasterio
    from rasterio.warp import Resampling, calculate_default_transform, reproject

    if str(path).lower().endswith(".000"):  # an ENC cell: its depth areas, soundings and dredged areas
        from shipsim.environment.chart import chart_grid

        return chart_grid(str(path), sail_crs, key)
    if not Path(path).is_file():
        raise ConfigError(f"{key}: no such file: {path}")
    try:
        src = rasterio.open(path)
    except Exception as exc:
        raise ConfigError(f"{key}: cannot read {path} as a raster: {exc}") from exc
    with src:
        if src.count < 1:
            raise ConfigError(f"{key}: {path} has no band")
        t = src.transform
        if t.b != 0.0 or t.d != 0.0:
            raise ConfigError(f"{key}: {path} is rotated (its geotransform has shear terms); give a north-up raster")
        data = src.read(1, masked=True).astype(np.float64).filled(np.nan)
        crs = src.crs
        crs_text = crs.to_string() if crs is not None else None
        if crs is None and sail_crs is not None:
            raise ConfigError(f"{key}: {path} has no CRS (missing CRS), and the run sails in {sail_crs}")
        if crs is not None and sail_crs is None:
            raise ConfigError(f"{key}: {path} is in {crs_text}, but the run has no CRS to sail in: give the "
                              "environment's crs (or sail a study whose channel has one)")
        if crs is not None and sail_crs is not None and crs != rasterio.crs.CRS.from_user_input(sail_crs):
            dst = rasterio.crs.CRS.from_user_input(sail_crs)
            tr, w, h = calculate_default_transform(crs, dst, src.width, src.height, *src.bounds)
            out = np.full((h, w), np.nan)
            reproject(data, out, src_transform=t, src_crs=crs, dst_transform=tr, dst_crs=dst,
                      resampling=Resampling.bilinear, src_nodata=np.nan, dst_nodata=np.nan)
            data, t = out, tr
    if data.shape[0] < 2 or data.shape[1] < 2:
        raise ConfigError(f"{key}: {path} has {data.shape[1]} x {data.shape[0]} cells; a grid needs at least 2 x 2")
    dx, dy = float(t.a), float(-t.e)
    x0 = float(t.c) + 0.5 * dx
    y_top = float(t.f) - 0.5 * dy
    if dy > 0.0:  # rows run south: flip them so that y ascends
        data = data[::-1]
        y0 = y_top - dy * (data.shape[0] - 1)
    else:
        dy = -dy
        y0 = y_top
    return np.ascontiguousarray(data), (x0, y0, dx, dy), crs_text


def load_bathymetry(path: str, *, sail_crs: str | None, tide_m: float, length: float, beam: float,
                    key: str = "bathymetry") -> Bathymetry:
    """The kernels' record of the raster ``path`` with the water level ``tide_m`` (m above its datum) for a hull of
    ``length`` and ``beam`` m; no-data cells are dry."""
    from scipy.ndimage import minimum_filter

    data, (x0, y0, dx, dy), _ = read_raster(str(path), sail_crs, key)
    h = np.where(np.isfinite(data), data + float(tide_m), 0.0)
    # the smallest depth within reach of the hull: half its length (the outline's farthest point) plus 1.5 cells
    reach = 0.5 * math.hypot(length, beam) + 1.5 * max(dx, dy)
    ry, rx = math.ceil(reach / dy), math.ceil(reach / dx)
    yy, xx = np.mgrid[-ry:ry + 1, -rx:rx + 1]
    disc = (xx * dx) ** 2 + (yy * dy) ** 2 <= reach * reach
    low = minimum_filter(h, footprint=disc, mode="nearest")
    return Bathymetry(x0, y0, dx, dy, np.ascontiguousarray(h), hull_check_points(length, beam),
                      np.ascontiguousarray(low))


def raster_extent(path: str, sail_crs: str | None, key: str = "bathymetry") -> tuple[float, float, float, float]:
    """(x min, y min, x max, y max) of the raster's cell centres in the sailing frame, m."""
    data, (x0, y0, dx, dy), _ = read_raster(str(path), sail_crs, key)
    return x0, y0, x0 + dx * (data.shape[1] - 1), y0 + dy * (data.shape[0] - 1)


def depth_along(path: str, sail_crs: str | None, points: np.ndarray, key: str = "bathymetry") -> np.ndarray:
    """The raster's depth below its datum (m, NaN where no data) at points float64[n, 2] (bilinear; NaN if any of
    the four cells is)."""
    data, grid, _ = read_raster(str(path), sail_crs, key)
    b = Bathymetry(*grid, data, np.zeros((0, 2)), data)
    return np.array([depth_at(b, float(p[0]), float(p[1])) for p in points])


__all__ = ["NO_BATHYMETRY", "N_OUTLINE", "Bathymetry", "depth_along", "depth_at", "grid_at", "hull_check_points",
           "load_bathymetry", "raster_extent", "read_raster"]
