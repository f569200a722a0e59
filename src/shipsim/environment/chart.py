"""Nautical charts: an ENC cell (IHO S-57, ``.000``) read through GDAL's S57 driver (pyogrio) as a channel's
dredged area and as a bathymetry.

* **Dredged area**: a ``DRGARE`` feature (chosen by its ``OBJNAM``, ``LNAM`` or feature id ``FIDN``; the only
  one when the cell has one) gives the channel polygon and its maintained depth ``DRVAL1`` (m below chart
  datum).
* **Bathymetry** (:func:`chart_grid`, what :func:`shipsim.environment.bathymetry.read_raster` returns for a
  ``.000`` file): a grid of :data:`CELL_M` in the sailing CRS over the cell's depth and dredged areas, rasterized
  by rasterio: inside a dredged area its ``DRVAL1``; inside a depth area (``DEPARE``) the soundings (``SOUNDG``)
  interpolated linearly (the nearest sounding outside their hull) and held between the area's ``DRVAL1`` and
  ``DRVAL2``, or its ``DRVAL1`` (the charted least depth, the conservative value) without soundings; outside
  every area (land, unsurveyed) no data, which the kernels treat as dry.
"""

from __future__ import annotations

import functools
import math
from pathlib import Path
from typing import Any

import numpy as np

from shipsim.errors import ConfigError

CELL_M = 10.0
"""The chart's bathymetry grid spacing, m."""


def _layer(path: str, layer: str, key: str, **options: str) -> tuple[list[Any], dict[str, np.ndarray], str | None]:
    import pyogrio
    import pyogrio.raw
    import shapely

    if layer not in {name for name, _ in pyogrio.list_layers(path)}:
        return [], {}, None
    try:
        meta, _, geom, data = pyogrio.raw.read(path, layer=layer, **options)
    except Exception as exc:
        raise ConfigError(f"{key}: cannot read layer {layer} of the chart {path}: {exc}") from exc
    fields = {str(n): np.asarray(v) for n, v in zip(meta["fields"], data, strict=True)}
    return list(shapely.from_wkb(geom)), fields, meta.get("crs")


def _check(path: str, key: str) -> None:
    if not Path(path).is_file():
        raise ConfigError(f"{key}: no such file: {path}")
    if not path.lower().endswith(".000"):
        raise ConfigError(f"{key}: {path} is not an S-57 base cell (.000)")


def _transformer(crs_text: str | None, sail_crs: str | None, path: str, key: str) -> Any:
    import pyproj

    if sail_crs is None:
        raise ConfigError(f"{key}: the chart {path} is in {crs_text or 'WGS 84'}, but the run has no CRS to sail "
                          "in: give channel.crs (or a channel file)")
    return pyproj.Transformer.from_crs(crs_text or "EPSG:4326", sail_crs, always_xy=True)


def _project(g: Any, tf: Any) -> Any:
    import shapely

    return shapely.transform(g, lambda xy: np.column_stack(tf.transform(xy[:, 0], xy[:, 1])))


@functools.lru_cache(maxsize=8)
def dredged_area(path: str, name: str | None, sail_crs: str | None, key: str = "channel.chart"
                 ) -> tuple[Any, float]:
    """(the dredged area's polygon in the sailing CRS, its maintained depth DRVAL1 m) of the chart ``path``."""
    _check(path, key)
    geoms, fields, crs = _layer(path, "DRGARE", key)
    if not geoms:
        raise ConfigError(f"{key}: the chart {path} has no dredged area (DRGARE)")
    n = len(geoms)
    objnam = fields.get("OBJNAM", np.array([None] * n, dtype=object))
    lnam = fields.get("LNAM", np.array([None] * n, dtype=object))
    fidn = fields.get("FIDN", np.array([None] * n, dtype=object))
    if name is None:
        if n > 1:
            raise ConfigError(f"{key}: the chart {path} has {n} dredged areas: give channel.dredged_area (one of "
                              f"{', '.join(str(o) for o in objnam if o)} or a LNAM / FIDN)")
        pick = 0
    else:
        hits = [i for i in range(n) if name in (str(objnam[i]), str(lnam[i]), str(fidn[i]))]
        if not hits:
            raise ConfigError(f"{key}: no dredged area {name!r} in {path}; its dredged areas: "
                              + ", ".join(f"{objnam[i] or '-'} (LNAM {lnam[i]}, FIDN {fidn[i]})" for i in range(n)))
        pick = hits[0]
    depth = float(fields["DRVAL1"][pick]) if "DRVAL1" in fields else math.nan
    if not math.isfinite(depth):
        raise ConfigError(f"{key}: the dredged area {name or pick} of {path} has no DRVAL1 (maintained depth)")
    return _project(geoms[pick], _transformer(crs, sail_crs, path, key)), depth


@functools.lru_cache(maxsize=8)
def chart_grid(path: str, sail_crs: str | None, key: str = "bathymetry"
               ) -> tuple[np.ndarray, tuple[float, float, float, float], str | None]:
    """(depth below chart datum float64[n_y, n_x] ascending in y, NaN where no area; (x0, y0, dx, dy) of the cell
    centres in the sailing CRS; the chart's CRS as text) of the chart's depth and dredged areas and soundings."""
    from rasterio.features import rasterize
    from rasterio.transform import Affine
    from scipy.interpolate import LinearNDInterpolator, NearestNDInterpolator

    _check(path, key)
    dep, dep_f, crs = _layer(path, "DEPARE", key)
    drg, drg_f, crs2 = _layer(path, "DRGARE", key)
    snd, snd_f, _ = _layer(path, "SOUNDG", key, SPLIT_MULTIPOINT="ON", ADD_SOUNDG_DEPTH="ON")
    if not dep and not drg:
        raise ConfigError(f"{key}: the chart {path} has neither depth areas (DEPARE) nor dredged areas (DRGARE)")
    tf = _transformer(crs or crs2, sail_crs, path, key)
    dep = [_project(g, tf) for g in dep]
    drg = [_project(g, tf) for g in drg]
    areas = [g for g in dep + drg if g is not None and g.geom_type in ("Polygon", "MultiPolygon")]
    bounds = np.array([g.bounds for g in areas])
    x_lo, y_lo = bounds[:, 0].min(), bounds[:, 1].min()
    x_hi, y_hi = bounds[:, 2].max(), bounds[:, 3].max()
    nx = max(2, math.ceil((x_hi - x_lo) / CELL_M))
    ny = max(2, math.ceil((y_hi - y_lo) / CELL_M))
    transform = Affine(CELL_M, 0.0, x_lo, 0.0, CELL_M, y_lo)  # rows ascending in y (south first)
    cx = x_lo + CELL_M * (np.arange(nx) + 0.5)
    cy = y_lo + CELL_M * (np.arange(ny) + 0.5)
    gx, gy = np.meshgrid(cx, cy)
    depth = np.full((ny, nx), np.nan)
    if snd:
        pts = np.array([[p.x, p.y] for p in (_project(s, tf) for s in snd)])
        z = np.asarray(snd_f.get("DEPTH", np.array([p.z for p in snd])), dtype=float)
        interp = (LinearNDInterpolator(pts, z) if len(pts) >= 3 else None)
        near = NearestNDInterpolator(pts, z)
    for g, lo, hi in zip(dep, dep_f.get("DRVAL1", np.full(len(dep), np.nan)),
                         dep_f.get("DRVAL2", np.full(len(dep), np.nan)), strict=True):
        mask = rasterize([(g, 1)], out_shape=(ny, nx), transform=transform, fill=0, dtype="uint8").astype(bool)
        lo = float(lo) if np.isfinite(lo) else 0.0
        if snd:
            val = interp(gx[mask], gy[mask]) if interp is not None else np.full(mask.sum(), np.nan)
            val = np.where(np.isfinite(val), val, near(gx[mask], gy[mask]))
            val = np.clip(val, lo, float(hi) if np.isfinite(hi) else np.inf)
        else:
            val = np.full(mask.sum(), lo)
        depth[mask] = val
    for g, d in zip(drg, drg_f.get("DRVAL1", np.full(len(drg), np.nan)), strict=True):
        if np.isfinite(d):
            mask = rasterize([(g, 1)], out_shape=(ny, nx), transform=transform, fill=0, dtype="uint8").astype(bool)
            depth[mask] = float(d)
    return depth, (float(cx[0]), float(cy[0]), CELL_M, CELL_M), crs or crs2


__all__ = ["CELL_M", "chart_grid", "dredged_area"]
