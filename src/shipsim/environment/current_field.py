"""Current fields: a hydrodynamic model's currents (CF-convention NetCDF) on a regular grid, sampled by the kernels.

A field is read once per run (:func:`load_current_field`, cached per file, sailing CRS and start time) into a
:class:`CurrentField` record: the east and north components (m/s, the sailing frame's x east and y north) on a
regular grid of the run's coordinates, at equally spaced times.  The kernels sample it with :func:`sample`:

* **space**: bilinear in the grid cell holding (x, y); outside the grid the nearest edge value (the gradient
  across that edge is then 0);
* **time**: linear between the two frames around the run time (the first or last frame before or after them).

The sample returns the current and its derivatives, which the right-hand side uses (docs/vessel-model.md,
"Current fields"): the hull forces act on the velocity relative to the water at midship, with the current's
gradient along the hull entering as the water's yaw rate r_c = d v_c / d xi (the equations hold in (u - u_c,
v - v_c, r - r_c), quasi-steady: the rate of change of r_c is neglected), and the ground-frame accelerations add
the current's material derivative along the ship's track, d/dt (u_c, v_c) = (r v_c, -r u_c) +
R^T (dV/dt + grad(V) dp/dt).  A field whose values are all equal gives the same floats as today's uniform current.

Reading (xarray): u and v are found by their CF standard names (``eastward_sea_water_velocity`` and
``northward_sea_water_velocity``, their ``surface_``, ``barotropic_`` and ``depth_averaged_`` forms, or
``sea_water_x_velocity`` / ``sea_water_y_velocity`` on a projected grid), the horizontal coordinates by theirs
(``longitude`` / ``latitude``, or ``projection_x_coordinate`` / ``projection_y_coordinate`` with the CRS of the
variable's ``grid_mapping``), the time by ``time`` (optional), the vertical by ``depth`` (positive down; the
layers above the ship's draught are averaged, or the shallowest layer).  A geographic grid is resampled
(bilinearly, at its own resolution) onto a regular grid of the sailing CRS, and its components are turned from
true east/north to the grid's axes (the meridian convergence, from pyproj's own transform).  Dry cells (NaN)
carry no current.
"""

from __future__ import annotations

import datetime as _dt
import functools
import math
from pathlib import Path
from typing import Any, NamedTuple

import numba
import numpy as np

from shipsim.errors import ConfigError


class CurrentField(NamedTuple):
    """A current field as the kernels take it (an empty one, :data:`NO_FIELD`, is no field)."""

    x0: float
    """x (east) of the first grid column, m."""
    y0: float
    """y (north) of the first grid row, m."""
    dx: float
    """Grid spacing in x, m (> 0)."""
    dy: float
    """Grid spacing in y, m (> 0)."""
    t0: float
    """Run time of the first frame, s (the run starts at 0)."""
    dt: float
    """Time between frames, s (> 0; 1.0 with one frame)."""
    u: np.ndarray
    """East component, m/s, float64[n_t, n_y, n_x] (n_x, n_y >= 2; n_t >= 1; shape (0, 0, 0): no field)."""
    v: np.ndarray
    """North component, m/s, same shape."""


NO_FIELD = CurrentField(0.0, 0.0, 1.0, 1.0, 0.0, 1.0, np.zeros((0, 0, 0)), np.zeros((0, 0, 0)))
"""No current field (the environment's uniform current holds)."""


@numba.njit(cache=True, inline="always")
def _cell(q: float, n: int) -> tuple[int, float, float]:
    """(index of the cell's first node, fraction inside it, 1.0 inside the grid or 0.0 clamped at its edge)
    of the grid coordinate ``q`` (in spacings from the first node) on ``n`` nodes."""
    inside = 1.0
    if not q >= 0.0:  # below the grid, or NaN (a diverging stage): the first node
        q = 0.0
        inside = 0.0
    elif q > n - 1.0:
        q = n - 1.0
        inside = 0.0
    i = int(q)
    if i > n - 2:
        i = n - 2
    return i, q - i, inside


@numba.njit(cache=True, inline="always")
def _bilinear(a: np.ndarray, k: int, i: int, j: int, fx: float, fy: float) -> tuple[float, float, float]:
    """(value, d/d(column), d/d(row)) of frame ``k`` of ``a`` in cell (row j, column i) at fractions (fx, fy)."""
    a00 = a[k, j, i]
    a10 = a[k, j, i + 1]
    a01 = a[k, j + 1, i]
    a11 = a[k, j + 1, i + 1]
    lo = a00 + fx * (a10 - a00)  # a + f (b - a): exactly a when b == a (a uniform field is today's current)
    hi = a01 + fx * (a11 - a01)
    return lo + fy * (hi - lo), (a10 - a00) + fy * ((a11 - a01) - (a10 - a00)), hi - lo


@numba.njit(cache=True, inline="always")
def sample(f: CurrentField, x: float, y: float, t: float
           ) -> tuple[float, float, float, float, float, float, float, float]:
    """The current at (x, y) m and run time ``t`` s and its derivatives: (c_e, c_n, dc_e/dx, dc_e/dy, dc_n/dx,
    dc_n/dy, dc_e/dt, dc_n/dt), m/s, 1/s and m/s^2."""
    nt = f.u.shape[0]
    i, fx, inx = _cell((x - f.x0) / f.dx, f.u.shape[2])
    j, fy, iny = _cell((y - f.y0) / f.dy, f.u.shape[1])
    gx = inx / f.dx
    gy = iny / f.dy
    ue, uex, uey = _bilinear(f.u, 0, i, j, fx, fy)
    vn, vnx, vny = _bilinear(f.v, 0, i, j, fx, fy)
    if nt == 1:
        return ue, vn, uex * gx, uey * gy, vnx * gx, vny * gy, 0.0, 0.0
    k, ft, int_ = _cell((t - f.t0) / f.dt, nt)
    if k > 0 or ft > 0.0 or int_ == 0.0:
        ue, uex, uey = _bilinear(f.u, k, i, j, fx, fy)
        vn, vnx, vny = _bilinear(f.v, k, i, j, fx, fy)
    ue1, uex1, uey1 = _bilinear(f.u, k + 1, i, j, fx, fy)
    vn1, vnx1, vny1 = _bilinear(f.v, k + 1, i, j, fx, fy)
    gt = int_ / f.dt
    return (ue + ft * (ue1 - ue), vn + ft * (vn1 - vn),
            (uex + ft * (uex1 - uex)) * gx, (uey + ft * (uey1 - uey)) * gy,
            (vnx + ft * (vnx1 - vnx)) * gx, (vny + ft * (vny1 - vny)) * gy,
            (ue1 - ue) * gt, (vn1 - vn) * gt)


# ---- reading a CF NetCDF ------------------------------------------------------------------------------------------

U_NAMES = ("eastward_sea_water_velocity", "surface_eastward_sea_water_velocity",
           "barotropic_eastward_sea_water_velocity", "depth_averaged_eastward_sea_water_velocity",
           "sea_water_x_velocity", "barotropic_sea_water_x_velocity")
"""CF standard names taken for the east (or grid-x) component."""
V_NAMES = ("northward_sea_water_velocity", "surface_northward_sea_water_velocity",
           "barotropic_northward_sea_water_velocity", "depth_averaged_northward_sea_water_velocity",
           "sea_water_y_velocity", "barotropic_sea_water_y_velocity")
"""CF standard names taken for the north (or grid-y) component."""
_UNITS = {"m s-1": 1.0, "m/s": 1.0, "m s**-1": 1.0, "meter second-1": 1.0, "meters/second": 1.0,
          "cm s-1": 0.01, "cm/s": 0.01, "knots": 1852.0 / 3600.0, "kt": 1852.0 / 3600.0}


class FieldInfo(NamedTuple):
    """What the loader found in a field file (for messages, reports and the viewer)."""

    path: str
    crs: str | None
    """The file's CRS as text (None: the run's own coordinates)."""
    times: tuple[str, ...]
    """The frames' times, ISO 8601 (empty: a steady field)."""
    extent: tuple[float, float, float, float]
    """The resampled grid's (x min, y min, x max, y max), m, in the sailing frame."""


def _by_standard_name(ds: Any, names: tuple[str, ...]) -> Any | None:
    for want in names:
        for var in ds.data_vars.values():
            if var.attrs.get("standard_name") == want:
                return var
    return None


def _coord(da: Any, standard: tuple[str, ...], axis: str) -> str | None:
    """The name of ``da``'s coordinate with one of the standard names (or the CF axis attribute)."""
    for name in da.coords:
        c = da.coords[name]
        if c.attrs.get("standard_name") in standard or (c.attrs.get("axis") == axis and c.ndim == 1):
            return str(name)
    if axis == "T":  # a decoded CF time (units "... since ...") without a standard_name
        for name in da.coords:
            c = da.coords[name]
            if c.ndim == 1 and np.issubdtype(c.dtype, np.datetime64):
                return str(name)
    return None


def _seconds(times: np.ndarray) -> np.ndarray:
    return (times.astype("datetime64[ns]").astype("int64") - times.astype("datetime64[ns]")[0].astype("int64")) / 1e9


def parse_time(value: str, key: str) -> np.datetime64:
    """An ISO 8601 time (a trailing Z or offset is taken as UTC) as numpy datetime64[ns]; ConfigError naming
    ``key`` otherwise."""
    try:
        t = _dt.datetime.fromisoformat(str(value).replace("Z", "+00:00"))
    except ValueError as exc:
        raise ConfigError(f"{key}: {value!r} is not an ISO 8601 time (for example 2026-06-01T12:00:00Z)") from exc
    if t.tzinfo is not None:
        t = t.astimezone(_dt.UTC).replace(tzinfo=None)
    return np.datetime64(t, "ns")


def _regular(axis: np.ndarray, name: str, key: str) -> tuple[float, float]:
    """(first value, spacing) of a regular ascending axis; ConfigError otherwise."""
    if axis.size < 2:
        raise ConfigError(f"{key}: the field's {name} axis has {axis.size} value(s); a grid needs at least 2")
    d = np.diff(axis)
    if not np.all(d > 0.0):
        raise ConfigError(f"{key}: the field's {name} axis is not strictly ascending")
    if np.max(np.abs(d - d.mean())) > 1e-6 * max(abs(d.mean()), 1e-12) + 1e-9:
        raise ConfigError(f"{key}: the field's {name} axis is not regular (spacings {d.min():g} to {d.max():g})")
    return float(axis[0]), float(d.mean())


def _open(path: str, key: str) -> Any:
    import xarray as xr

    p = Path(path)
    if not p.is_file():
        raise ConfigError(f"{key}: no such file: {path}")
    try:
        return xr.open_dataset(p)
    except Exception as exc:
        raise ConfigError(f"{key}: cannot read {path} as NetCDF: {exc}") from exc


@functools.lru_cache(maxsize=16)
def _read(path: str, sail_crs: str | None, draft: float, key: str
          ) -> tuple[np.ndarray, np.ndarray, np.ndarray, tuple[float, float, float, float], str | None]:
    """(u, v float64[n_t, n_y, n_x], the frames' datetime64 times (or empty), the grid (x0, y0, dx, dy) and the
    file's CRS as text) of a field file in the sailing frame (read once per file, CRS and draught)."""
    import pyproj

    with _open(path, key) as ds:
        u = _by_standard_name(ds, U_NAMES)
        v = _by_standard_name(ds, V_NAMES)
        if u is None or v is None:
            found = sorted(f"{n} ({ds[n].attrs.get('standard_name', 'no standard_name')})" for n in ds.data_vars)
            raise ConfigError(f"{key}: {path} has no current components recognisable by their CF standard names "
                              f"(east: {U_NAMES[0]} or its forms, north: {V_NAMES[0]}); its variables: "
                              f"{', '.join(found) or 'none'}")
        scale = []
        for comp in (u, v):
            units = str(comp.attrs.get("units", "m s-1")).strip()
            if units not in _UNITS:
                raise ConfigError(f"{key}: {comp.name} has units {units!r}; allowed: {', '.join(sorted(_UNITS))}")
            scale.append(_UNITS[units])
        lon = _coord(u, ("longitude", "grid_longitude"), "X")
        lat = _coord(u, ("latitude", "grid_latitude"), "Y")
        px = _coord(u, ("projection_x_coordinate",), "X")
        py = _coord(u, ("projection_y_coordinate",), "Y")
        tname = _coord(u, ("time",), "T")
        zname = _coord(u, ("depth",), "Z")
        geographic = lon is not None and lat is not None and u.coords[lon].attrs.get("standard_name") == "longitude"
        xn, yn = (lon, lat) if geographic else (px, py)
        if xn is None or yn is None:
            raise ConfigError(f"{key}: {path}: the components' horizontal coordinates are not recognisable (CF "
                              "standard names longitude/latitude or projection_x_coordinate/projection_y_coordinate)")
        file_crs: pyproj.CRS | None
        if geographic:
            file_crs = pyproj.CRS.from_epsg(4326)
        else:
            gm = u.attrs.get("grid_mapping")
            file_crs = None
            if gm is not None and gm in ds.variables:
                attrs = ds[gm].attrs
                try:
                    file_crs = pyproj.CRS.from_wkt(attrs["crs_wkt"]) if "crs_wkt" in attrs else \
                        pyproj.CRS.from_cf(attrs)
                except Exception as exc:
                    raise ConfigError(f"{key}: {path}: grid_mapping {gm!r} is not a CRS pyproj reads: {exc}") from exc
        if file_crs is not None and sail_crs is None:
            raise ConfigError(f"{key}: {path} is in {file_crs.name}, but the run has no CRS to sail in: give the "
                              "environment's crs (or sail a study whose channel has one)")
        if file_crs is None and sail_crs is not None and not geographic:
            raise ConfigError(f"{key}: {path} has projected x/y without a grid_mapping (missing CRS), and the run "
                              f"sails in {sail_crs}: add the grid_mapping variable (CF) to the file")

        def grid(comp: Any, s: float) -> np.ndarray:
            a = comp
            if zname is not None and zname in a.dims:
                z = np.asarray(a.coords[zname].values, dtype=float)
                keep = z <= draft
                a = a.isel({zname: np.flatnonzero(keep)}).mean(zname) if keep.any() else \
                    a.isel({zname: int(np.argmin(z))})
            dims = [d for d in (tname, yn, xn) if d is not None and d in a.dims]
            extra = [d for d in a.dims if d not in dims]
            if extra:
                raise ConfigError(f"{key}: {comp.name} has dimensions {extra} beside time, y and x")
            a = a.transpose(*dims)
            out = np.asarray(a.values, dtype=np.float64) * s
            return out if tname is not None and tname in a.dims else out[None, :, :]

        ua, va = grid(u, scale[0]), grid(v, scale[1])
        xs = np.asarray(u.coords[xn].values, dtype=np.float64)
        ys = np.asarray(u.coords[yn].values, dtype=np.float64)
        times = np.asarray(u.coords[tname].values) if tname is not None and tname in u.dims else np.array([])
    if xs.size > 1 and xs[1] < xs[0]:
        xs, ua, va = xs[::-1], ua[:, :, ::-1], va[:, :, ::-1]
    if ys.size > 1 and ys[1] < ys[0]:
        ys, ua, va = ys[::-1], ua[:, ::-1, :], va[:, ::-1, :]
    _regular(xs, xn, key)
    _regular(ys, yn, key)
    if times.size > 1:
        if not np.issubdtype(times.dtype, np.datetime64):
            raise ConfigError(f"{key}: {path}: the time coordinate does not decode to dates (CF units 'seconds since "
                              "...')")
        sec = _seconds(times)
        _regular(sec, "time", key)
    ua = np.nan_to_num(ua, nan=0.0)
    va = np.nan_to_num(va, nan=0.0)
    crs_text = file_crs.to_string() if file_crs is not None else None
    if file_crs is None or pyproj.CRS.from_user_input(sail_crs) == file_crs:
        x0, dx = _regular(xs, xn, key)
        y0, dy = _regular(ys, yn, key)
        return ua, va, times, (x0, y0, dx, dy), crs_text
    ua, va, grid_xy = _resample(ua, va, xs, ys, file_crs, pyproj.CRS.from_user_input(sail_crs))
    return ua, va, times, grid_xy, crs_text


def _resample(ua: np.ndarray, va: np.ndarray, xs: np.ndarray, ys: np.ndarray, src: Any, dst: Any
              ) -> tuple[np.ndarray, np.ndarray, tuple[float, float, float, float]]:
    """The components resampled (bilinearly) onto a regular grid of the sailing CRS ``dst`` inside the file's
    (curved) outline, at the file's resolution, and turned from the file's axes (true east and north) to the
    grid's; with that grid's (x0, y0, dx, dy)."""
    import pyproj
    from scipy.interpolate import RegularGridInterpolator

    fwd = pyproj.Transformer.from_crs(src, dst, always_xy=True)
    inv = pyproj.Transformer.from_crs(dst, src, always_xy=True)
    gx, gy = np.meshgrid(xs, ys)
    ex, ey = fwd.transform(gx, gy)
    step = float(min(np.mean(np.hypot(np.diff(ex, axis=1), np.diff(ey, axis=1))),
                     np.mean(np.hypot(np.diff(ex, axis=0), np.diff(ey, axis=0)))))
    x_lo, x_hi = float(np.max(ex[:, 0])), float(np.min(ex[:, -1]))
    y_lo, y_hi = float(np.max(ey[0, :])), float(np.min(ey[-1, :]))
    nx = max(2, math.floor((x_hi - x_lo) / step) + 1)
    ny = max(2, math.floor((y_hi - y_lo) / step) + 1)
    dx = (x_hi - x_lo) / (nx - 1)
    dy = (y_hi - y_lo) / (ny - 1)
    tx, ty = np.meshgrid(x_lo + dx * np.arange(nx), y_lo + dy * np.arange(ny))
    lon, lat = inv.transform(tx, ty)
    if src.is_geographic and xs.max() > 180.0:  # a grid in 0-360 degrees east (global models)
        lon = np.mod(lon, 360.0)
    # the direction of true north at each node: a small step north in the file's coordinates, in the sailing frame
    eps = 1e-3 * float(ys[1] - ys[0])
    nx2, ny2 = fwd.transform(lon, lat + eps)
    alpha = np.arctan2(ny2 - ty, nx2 - tx)  # true north, rad from the grid's x axis counterclockwise
    east_x, east_y = np.cos(alpha - 0.5 * math.pi), np.sin(alpha - 0.5 * math.pi)
    north_x, north_y = np.cos(alpha), np.sin(alpha)
    pts = np.column_stack([lat.ravel(), lon.ravel()])
    out_u = np.empty((ua.shape[0], ny, nx))
    out_v = np.empty_like(out_u)
    for k in range(ua.shape[0]):
        fe = RegularGridInterpolator((ys, xs), ua[k], bounds_error=False, fill_value=0.0)(pts).reshape(tx.shape)
        fn = RegularGridInterpolator((ys, xs), va[k], bounds_error=False, fill_value=0.0)(pts).reshape(tx.shape)
        out_u[k] = fe * east_x + fn * north_x
        out_v[k] = fe * east_y + fn * north_y
    return out_u, out_v, (x_lo, y_lo, dx, dy)


@numba.njit(cache=True)
def sample_series(f: CurrentField, x: np.ndarray, y: np.ndarray, t: np.ndarray, east: np.ndarray,
                  north: np.ndarray) -> None:
    """The field's current (m/s) at every (x, y, t) of a track into ``east`` and ``north``."""
    for i in range(x.shape[0]):
        ce, cn = sample(f, x[i], y[i], t[i])[:2]
        east[i] = ce
        north[i] = cn


def environment_current(env: Any, draft: float, x: np.ndarray, y: np.ndarray, t: np.ndarray
                        ) -> tuple[np.ndarray, np.ndarray]:
    """The current (east, north m/s) of an :class:`~shipsim.environment.config.Environment` along a track: its
    field's there and then, or its uniform current."""
    x = np.ascontiguousarray(x, dtype=np.float64)
    if env.current_field is None:
        c = env.current
        return np.full(x.shape, c.speed * math.cos(c.direction)), np.full(x.shape, c.speed * math.sin(c.direction))
    cf, _ = load_current_field(str(env.current_field), sail_crs=env.crs, draft=draft, start_time=env.start_time)
    east, north = np.empty(x.shape), np.empty(x.shape)
    sample_series(cf, x, np.ascontiguousarray(y, dtype=np.float64), np.ascontiguousarray(t, dtype=np.float64),
                  east, north)
    return east, north


def load_current_field(path: str, *, sail_crs: str | None, draft: float, start_time: str | None,
                       key: str = "current_field") -> tuple[CurrentField, FieldInfo]:
    """The kernels' record of the field in ``path`` for a run in ``sail_crs`` (None: the run's own metres, the
    file then must be in them too) by a ship of ``draft`` m, starting at ``start_time`` (ISO 8601; default the
    field's first time; outside the field's times an error).  Errors name ``key``."""
    ua, va, times, (x0, y0, dx, dy), crs_text = _read(str(path), sail_crs, float(draft), key)
    t0 = 0.0
    step = 1.0
    iso: tuple[str, ...] = ()
    if times.size > 0:
        iso = tuple(str(np.datetime_as_string(t, unit="s")) + "Z" for t in times.astype("datetime64[s]"))
        first = times.astype("datetime64[ns]")[0]
        last = times.astype("datetime64[ns]")[-1]
        start = first if start_time is None else parse_time(start_time, f"{key} start_time")
        if not first <= start <= last:
            raise ConfigError(f"{key}: start_time {start_time} is outside the field's times {iso[0]} to {iso[-1]}")
        t0 = -float((start - first).astype("int64")) / 1e9
        if times.size > 1:
            step = float(_seconds(times)[1])
    elif start_time is not None:
        raise ConfigError(f"{key}: start_time {start_time} given, but {path} has no time axis (a steady field)")
    nx, ny = ua.shape[2], ua.shape[1]
    info = FieldInfo(str(path), crs_text, iso, (x0, y0, x0 + dx * (nx - 1), y0 + dy * (ny - 1)))
    return CurrentField(x0, y0, dx, dy, t0, step, np.ascontiguousarray(ua), np.ascontiguousarray(va)), info


def field_time_range(path: str, key: str = "current_field") -> tuple[np.datetime64, np.datetime64] | None:
    """The first and last time of a field file (None: a steady field)."""
    with _open(path, key) as ds:
        u = _by_standard_name(ds, U_NAMES)
        if u is None:
            return None
        tname = _coord(u, ("time",), "T")
        if tname is None or tname not in u.dims:
            return None
        t = np.asarray(u.coords[tname].values).astype("datetime64[ns]")
        return t[0], t[-1]


__all__ = ["NO_FIELD", "CurrentField", "FieldInfo", "environment_current", "field_time_range", "load_current_field",
           "parse_time", "sample", "sample_series"]
