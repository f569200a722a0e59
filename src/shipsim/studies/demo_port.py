"""The built-in ``demo_port`` study's files: a channel in latitude and longitude (GeoPackage) and a tidal current
field (CF NetCDF), made here from stated formulas (``python scripts/make_demo_port.py`` writes them into
``shipsim/data/studies/demo_port/``; ``tests/test_gis.py`` checks that the committed files are what this makes).

The place is invented (on the WGS 84 / UTM 31N grid, near 52.0 N 4.0 E), the physics is not:

* **Channel** (``approach.gpkg``, EPSG:4326): a 9.3 km approach from the west with two opposite bends of 19 and
  25 deg, layer ``centreline`` (one line) and layer ``channel`` (the dredged polygon: 280 m wide in the outer
  leg, 230 m in the two inner ones; the union of flat-capped buffers of each leg).
* **Tidal current** (``flow.nc``): a semi-diurnal (M2, period 12.42 h) coastal tidal stream along a coast running
  toward 20 deg east of north that passes through the channel's inner bend: the flood sets toward 20 deg, the ebb
  back; its amplitude is 1.1 m/s offshore, falling off toward the coast as 1 - exp(-d / 1.5 km) with d the
  distance offshore (0.15 m/s at the coast), and 0.15 exp(d / 0.5 km) inside it; its phase travels up the coast
  at the speed of a shallow-water tidal wave in 20 m of water (sqrt(g h), 14 m/s).  Hourly frames for 14 hours
  from 2026-06-01T00:00Z on a regular 0.005 deg by 0.003 deg grid, ``eastward_sea_water_velocity`` and
  ``northward_sea_water_velocity`` in m s-1.  The cross-current at the entrance is what the study sizes.
* **Survey** (``survey.tif``, EPSG:32631, 25 m cells, depth positive down to chart datum): a natural seabed
  deepening from 2 m at the coast to 20 m 3 km offshore (linearly), dry land (no data) behind the coast; the
  dredged channel and a turning basin (350 m radius) at its end 16 m deep inside their outline, with side slopes
  of 1:7 down from the seabed (or up from the land)
  to it, so that inside the coast the channel is a cut between solid banks.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

UTM = "EPSG:32631"
"""The grid the geometry is drawn on (and the study sails in: the UTM zone of the channel's centroid)."""
ORIGIN = (570_000.0, 5_758_000.0)
"""The channel's first point, UTM 31N easting and northing, m."""
CENTRELINE_M = [(0.0, 0.0), (4000.0, 0.0), (6500.0, 850.0), (9000.0, -300.0)]
"""Centreline vertices relative to :data:`ORIGIN`, m: legs of 4.0, 2.64 and 2.75 km."""
LEG_HALF_WIDTHS = (140.0, 115.0, 115.0)
"""Half the dredged width of each leg, m."""
COAST_POINT = (6500.0, 850.0)
"""A point of the coastline (the inner bend), relative to :data:`ORIGIN`, m."""
COAST_TOWARD_DEG = 20.0
"""The coast's direction and the flood's, deg east of north."""
AMPLITUDE = 1.1
"""The tidal stream's amplitude offshore, m/s."""
M2_PERIOD_S = 12.4206 * 3600.0
START = "2026-06-01T00:00:00"
FRAMES = 15
"""Hourly frames: 0 to 14 h (the last run starts at 12:25 and sails for about 40 min)."""
DREDGED_M = 16.0
"""The channel's dredged depth below chart datum, m."""
SIDE_SLOPE = 7.0
"""The dredged channel's side slopes, horizontal per vertical."""
BASIN_RADIUS_M = 350.0
"""The turning basin at the channel's end (dredged like the channel), m."""
CELL_M = 25.0
"""The survey's cell size, m."""


def _channel_polygon() -> object:
    import shapely

    pts = [(ORIGIN[0] + x, ORIGIN[1] + y) for x, y in CENTRELINE_M]
    parts = [shapely.LineString([pts[k], pts[k + 1]]).buffer(h, cap_style="flat", join_style="mitre")
             for k, h in enumerate(LEG_HALF_WIDTHS)]
    # the bends: the wedge between two flat caps filled by a disc of the smaller half-width at the vertex
    joints = [shapely.Point(pts[k + 1]).buffer(min(LEG_HALF_WIDTHS[k], LEG_HALF_WIDTHS[k + 1]), 32)
              for k in range(len(LEG_HALF_WIDTHS) - 1)]
    return shapely.union_all(parts + joints)


def tidal_current(x: np.ndarray, y: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
    """The tidal stream (east, north m/s, true) at UTM 31N points (x, y) m and time t s from :data:`START`."""
    a = math.radians(COAST_TOWARD_DEG)
    along = np.array([math.sin(a), math.cos(a)])  # the coast's direction, east and north
    off = np.array([-math.cos(a), math.sin(a)])  # offshore: to the coast's left (west-north-west)
    rx, ry = x - (ORIGIN[0] + COAST_POINT[0]), y - (ORIGIN[1] + COAST_POINT[1])
    d = rx * off[0] + ry * off[1]  # distance offshore, m
    s = rx * along[0] + ry * along[1]  # distance up the coast, m
    amp = np.where(d >= 0.0, 0.15 + (AMPLITUDE - 0.15) * (1.0 - np.exp(-d / 1500.0)), 0.15 * np.exp(d / 500.0))
    c = math.sqrt(9.81 * 20.0)
    w = 2.0 * math.pi / M2_PERIOD_S
    speed = amp * np.cos(w * (t - s / c))
    return speed * along[0], speed * along[1]


def _offshore(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Distance offshore of the coastline (negative behind it), m, of UTM 31N points."""
    a = math.radians(COAST_TOWARD_DEG)
    rx, ry = x - (ORIGIN[0] + COAST_POINT[0]), y - (ORIGIN[1] + COAST_POINT[1])
    return -rx * math.cos(a) + ry * math.sin(a)


def survey_depth(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """The survey's depth below chart datum (m, NaN on land) at UTM 31N points (x, y)."""
    import shapely

    d = _offshore(x, y)
    natural = np.where(d >= 0.0, 2.0 + 18.0 * np.clip(d / 3000.0, 0.0, 1.0), np.nan)
    end = CENTRELINE_M[-1]
    basin = shapely.Point(ORIGIN[0] + end[0], ORIGIN[1] + end[1]).buffer(BASIN_RADIUS_M, 32)
    poly = shapely.union(_channel_polygon(), basin)
    dist = shapely.distance(poly, shapely.points(x.ravel(), y.ravel())).reshape(x.shape)  # 0 inside
    cut = DREDGED_M - dist / SIDE_SLOPE  # the channel's bottom and its side slopes
    return np.where(dist == 0.0, DREDGED_M,
                    np.where(np.isnan(natural), np.where(cut > 0.0, cut, np.nan), np.fmax(natural, cut)))


def build(folder: str | Path) -> tuple[Path, Path, Path]:
    """Write ``approach.gpkg``, ``flow.nc`` and ``survey.tif`` into ``folder``; returns their paths."""
    import pandas as pd
    import pyogrio.raw
    import pyproj
    import shapely
    import xarray as xr

    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    to_geo = pyproj.Transformer.from_crs(UTM, "EPSG:4326", always_xy=True)
    to_utm = pyproj.Transformer.from_crs("EPSG:4326", UTM, always_xy=True)

    def geo(g: object) -> object:
        return shapely.transform(g, lambda xy: np.column_stack(to_geo.transform(xy[:, 0], xy[:, 1])))

    line = geo(shapely.LineString([(ORIGIN[0] + x, ORIGIN[1] + y) for x, y in CENTRELINE_M]))
    poly = geo(_channel_polygon())
    gpkg = out / "approach.gpkg"
    if gpkg.exists():
        gpkg.unlink()
    for name, g, kind in (("centreline", line, "LineString"), ("channel", poly, "Polygon")):
        pyogrio.raw.write(str(gpkg), shapely.to_wkb(np.array([g], dtype=object)), [np.array([name])], ["name"],
                          layer=name, driver="GPKG", geometry_type=kind, crs="EPSG:4326", append=gpkg.exists())
    lon = np.round(np.arange(3.96, 4.2 + 1e-9, 0.005), 6)
    lat = np.round(np.arange(51.93, 52.02 + 1e-9, 0.003), 6)
    glon, glat = np.meshgrid(lon, lat)
    gx, gy = to_utm.transform(glon, glat)
    times = pd.date_range(START, periods=FRAMES, freq="h")
    u = np.empty((FRAMES, lat.size, lon.size))
    v = np.empty_like(u)
    for k in range(FRAMES):
        u[k], v[k] = tidal_current(gx, gy, 3600.0 * k)
    ds = xr.Dataset(
        {"u": (("time", "lat", "lon"), u.astype(np.float32), {"standard_name": "eastward_sea_water_velocity",
                                                                "units": "m s-1", "long_name": "M2 tidal stream"}),
         "v": (("time", "lat", "lon"), v.astype(np.float32), {"standard_name": "northward_sea_water_velocity",
                                                                "units": "m s-1", "long_name": "M2 tidal stream"})},
        coords={"time": ("time", times.values, {"standard_name": "time"}),
                "lat": ("lat", lat, {"standard_name": "latitude", "units": "degrees_north"}),
                "lon": ("lon", lon, {"standard_name": "longitude", "units": "degrees_east"})},
        attrs={"Conventions": "CF-1.8", "title": "demo_port: an M2 coastal tidal stream (shipsim.studies.demo_port)"},
    )
    nc = out / "flow.nc"
    ds.to_netcdf(nc, encoding={"time": {"units": "hours since 2026-06-01 00:00:00", "dtype": "float64"}})
    import rasterio
    from rasterio.transform import Affine

    west, east = ORIGIN[0] - 1500.0, ORIGIN[0] + 10_500.0
    south, north = ORIGIN[1] - 2500.0, ORIGIN[1] + 3000.0
    nx, ny = int((east - west) / CELL_M), int((north - south) / CELL_M)
    cx = west + CELL_M * (np.arange(nx) + 0.5)
    cy = north - CELL_M * (np.arange(ny) + 0.5)  # rows from north to south
    depth = survey_depth(*np.meshgrid(cx, cy)).astype(np.float32)
    tif = out / "survey.tif"
    with rasterio.open(tif, "w", driver="GTiff", height=ny, width=nx, count=1, dtype="float32", crs=UTM,
                       transform=Affine(CELL_M, 0.0, west, 0.0, -CELL_M, north), nodata=np.nan,
                       compress="deflate") as f:
        f.write(depth, 1)
        f.update_tags(1, units="m", positive="down", datum="chart datum (demo)")
    return gpkg, nc, tif


__all__ = ["build", "survey_depth", "tidal_current"]
