"""Channels from GIS files and the study's GeoPackage (shipsim.studies.gis): files written here with pyogrio in a
geographic CRS, checked against pyproj's own transform, a buffer of known widths, and the same study in metres."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyogrio
import pyogrio.raw
import pyproj
import pytest
import shapely
import xarray as xr

from shipsim.errors import ConfigError
from shipsim.studies.config import load_study, study_from_dict
from shipsim.studies.execute import run_study
from shipsim.studies.outcome import compute_run

UTM = "EPSG:32631"
LONLAT = [(3.90, 51.95), (3.925, 51.95), (3.945, 51.957)]


def _utm(points: list[tuple[float, float]]) -> list[list[float]]:
    tf = pyproj.Transformer.from_crs("EPSG:4326", UTM, always_xy=True)
    return [list(tf.transform(lon, lat)) for lon, lat in points]


def write_channel(path: Path, half_widths: tuple[float, ...] = (120.0, 100.0), crs: str | None = "EPSG:4326"
                  ) -> Path:
    """A GeoPackage (or other format by suffix) with layer 'centreline' and layer 'channel' (flat-capped buffers
    of each leg of the given half widths, drawn in UTM 31N and written in lon/lat)."""
    to_geo = pyproj.Transformer.from_crs(UTM, "EPSG:4326", always_xy=True)
    pts = _utm(LONLAT)
    parts = [shapely.LineString([pts[k], pts[k + 1]]).buffer(h, cap_style="flat") for k, h in enumerate(half_widths)]
    poly_m = shapely.union_all([*parts, shapely.Point(pts[1]).buffer(min(half_widths), 32)])
    poly = shapely.transform(poly_m, lambda xy: np.column_stack(to_geo.transform(xy[:, 0], xy[:, 1])))
    line = shapely.LineString(LONLAT)
    if path.suffix == ".geojson":  # one layer: the features told apart by their name (centreline_where)
        pyogrio.raw.write(str(path), shapely.to_wkb(np.array([line, poly], dtype=object)),
                          [np.array(["centreline", "channel"])], ["name"], geometry_type="Unknown", crs=crs)
        return path
    driver = "GPKG" if path.suffix == ".gpkg" else None
    for name, g, kind in (("centreline", line, "LineString"), ("channel", poly, "Polygon")):
        pyogrio.raw.write(str(path), shapely.to_wkb(np.array([g], dtype=object)), [np.array([name])], ["name"],
                          layer=name, driver=driver, geometry_type=kind, crs=crs, append=path.exists())
    return path


def _study(channel: dict, runs: int = 2, conditions: list | None = None) -> dict:
    return {"name": "gis", "runs": runs, "seed": 3, "bin_m": 100.0, "autopilot": "robust",
            "channel": {"depth": 20.0, "speed": 4.0, **channel},
            "start": {"lateral_sd_m": 10.0, "heading_sd_deg": 1.0, "u": 4.0},
            "conditions": conditions or [{"name": "wind", "wind": {"speed": [4.0, 9.0], "from_deg": 300.0}}]}


def test_a_channel_in_lonlat_is_sailed_in_its_utm_zone_at_pyprojs_coordinates(tmp_path: Path) -> None:
    f = write_channel(tmp_path / "approach.gpkg")
    s = study_from_dict(_study({"file": str(f), "layer": "centreline", "polygon_layer": "channel"}))
    assert s.channel.crs == UTM  # the UTM zone of the centroid (3.9 E: zone 31)
    assert np.allclose(s.channel.centreline, _utm(LONLAT), atol=1e-6, rtol=0.0)
    assert s.channel.widths == pytest.approx([240.0, 200.0], abs=1e-3)  # the polygon's narrowest across each leg
    given = study_from_dict(_study({"file": str(f), "layer": "centreline", "crs": "EPSG:25831", "width": 150.0}))
    tf = pyproj.Transformer.from_crs("EPSG:4326", "EPSG:25831", always_xy=True)
    assert np.allclose(given.channel.centreline, [tf.transform(*p) for p in LONLAT], atol=1e-6, rtol=0.0)
    assert given.channel.width == 150.0


def test_a_study_in_lonlat_equals_the_same_study_in_metres(tmp_path: Path) -> None:
    f = write_channel(tmp_path / "approach.geojson")
    geo = study_from_dict(_study({"file": str(f), "centreline_where": "name = 'centreline'",
                                  "polygon_where": "name = 'channel'"}))
    metres = study_from_dict(_study({"centreline": _utm(LONLAT), "widths": geo.channel.widths, "crs": UTM}))
    for i in range(2):
        a, b = compute_run(geo, i), compute_run(metres, i)
        assert a.status == b.status
        assert np.allclose(a.bins[["port_m", "stbd_m"]].to_numpy(), b.bins[["port_m", "stbd_m"]].to_numpy(),
                           atol=1e-6, equal_nan=True)
        assert a.metrics["cte_path_mean"] == pytest.approx(b.metrics["cte_path_mean"], abs=1e-6)


def test_a_study_writes_its_geopackage_in_the_channels_crs(tmp_path: Path) -> None:
    f = write_channel(tmp_path / "approach.gpkg")
    s = study_from_dict(_study({"file": str(f), "layer": "centreline", "polygon_layer": "channel"}, runs=2))
    summary = run_study(s, out=tmp_path / "out", workers=1, progress=False)
    gpkg = tmp_path / "out" / "study.gpkg"
    assert gpkg.is_file() and len(summary.outcomes) == 2
    layers = {name for name, _ in pyogrio.list_layers(gpkg)}
    assert {"centreline", "edges", "tracks", "envelopes"} <= layers
    info = pyogrio.read_info(gpkg, layer="tracks")
    assert pyproj.CRS.from_user_input(info["crs"]) == pyproj.CRS.from_user_input(UTM)
    assert info["features"] == 2
    _, _, geom, _ = pyogrio.raw.read(gpkg, layer="centreline")
    assert np.allclose(np.asarray(shapely.from_wkb(geom)[0].coords), s.channel.centreline, atol=1e-9)
    _, _, geom, fields = pyogrio.raw.read(gpkg, layer="envelopes")
    assert sorted(zip(fields[0], fields[1], strict=True)) == [("port", 95), ("port", 99), ("stbd", 95), ("stbd", 99)]


def test_the_committed_demo_port_files_are_what_the_script_makes(tmp_path: Path) -> None:
    from shipsim.studies.demo_port import build

    here = Path(load_study("demo_port").channel.file or "").parent
    gpkg, nc, tif = build(tmp_path)
    for layer in ("centreline", "channel"):
        a = shapely.from_wkb(pyogrio.raw.read(gpkg, layer=layer)[2])[0]
        b = shapely.from_wkb(pyogrio.raw.read(here / "approach.gpkg", layer=layer)[2])[0]
        assert a.equals_exact(b, 1e-12)
    with xr.open_dataset(nc) as x, xr.open_dataset(here / "flow.nc") as y:
        assert np.array_equal(x["u"].values, y["u"].values) and np.array_equal(x["v"].values, y["v"].values)
        assert np.array_equal(x["time"].values, y["time"].values)
    import rasterio

    with rasterio.open(tif) as a, rasterio.open(here / "survey.tif") as b:
        assert a.crs == b.crs and a.transform == b.transform
        assert np.array_equal(a.read(1), b.read(1), equal_nan=True)


def test_demo_port_starts_each_run_at_its_own_phase_of_the_tide() -> None:
    from shipsim.studies.plan import run_scenario

    s = load_study("demo_port")
    starts = [run_scenario(s, i)[0].environment.start_time for i in range(4)]
    assert len(set(starts)) == 4 and all(t is not None and t.startswith("2026-06-01T") for t in starts)
    assert starts == [run_scenario(s, i)[0].environment.start_time for i in range(4)]  # seeded


def test_bad_gis_inputs_are_clear_errors(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=r"channel\.file: no such file"):
        study_from_dict(_study({"file": str(tmp_path / "none.gpkg")}))
    with pytest.warns(UserWarning, match="'crs' was not provided"):
        nocrs = write_channel(tmp_path / "nocrs.shp", crs=None)
    with pytest.raises(ConfigError, match="missing CRS"):
        study_from_dict(_study({"file": str(nocrs), "width": 200.0}))
    f = write_channel(tmp_path / "a.gpkg")
    with pytest.raises(ConfigError, match="no channel polygon"):
        study_from_dict(_study({"file": str(f), "layer": "centreline"}))
    with pytest.raises(ConfigError, match="not both"):
        study_from_dict(_study({"file": str(f), "layer": "centreline", "width": 200.0,
                                "centreline": [[0.0, 0.0], [1000.0, 0.0]]}))
    with pytest.raises(ConfigError, match=r"EPSG:99999.* is not a CRS pyproj knows"):
        study_from_dict(_study({"file": str(f), "layer": "centreline", "width": 200.0, "crs": "EPSG:99999"}))
    with pytest.raises(ConfigError, match="is not projected"):
        study_from_dict(_study({"file": str(f), "layer": "centreline", "width": 200.0, "crs": "EPSG:4326"}))
    # a current field that does not cover the channel: its extent and the channel's in the message
    lon, lat = np.array([3.0, 3.1]), np.array([51.0, 51.1])
    ds = xr.Dataset({"u": (("lat", "lon"), np.zeros((2, 2)), {"standard_name": "eastward_sea_water_velocity"}),
                     "v": (("lat", "lon"), np.zeros((2, 2)), {"standard_name": "northward_sea_water_velocity"})},
                    coords={"lon": ("lon", lon, {"standard_name": "longitude"}),
                            "lat": ("lat", lat, {"standard_name": "latitude"})})
    ds.to_netcdf(tmp_path / "far.nc")
    with pytest.raises(ConfigError, match=r"conditions.0.current_field: the field's grid \(x .* does not cover the "
                                          r"channel's centreline \(x 5"):
        study_from_dict(_study({"file": str(f), "layer": "centreline", "width": 200.0},
                               conditions=[{"current_field": str(tmp_path / "far.nc")}]))


def test_a_lonlat_study_over_a_raster_in_a_tidal_field_writes_its_report_and_geopackage(tmp_path: Path) -> None:
    """The issue's whole chain: a channel in lon/lat (GeoPackage), a GeoTIFF bathymetry in UTM, a time-varying CF
    NetCDF current field in lon/lat, sampled start times and tides; the report, the map's contours and arrows and
    study.gpkg are written."""
    import rasterio
    from rasterio.transform import Affine

    from shipsim.studies.report import geometry

    f = write_channel(tmp_path / "approach.gpkg")
    pts = np.asarray(_utm(LONLAT))
    west, north = pts[:, 0].min() - 2000.0, pts[:, 1].max() + 2000.0
    n = 240
    cx = west + 25.0 * (np.arange(n) + 0.5)
    cy = north - 25.0 * (np.arange(n) + 0.5)
    _, gy = np.meshgrid(cx, cy)
    depth = 14.0 + 4.0 * np.tanh((gy - pts[0, 1]) / 800.0)  # deepening to the north
    depth[gy < pts[0, 1] - 1500.0] = np.nan  # land in the south, away from the channel
    with rasterio.open(tmp_path / "survey.tif", "w", driver="GTiff", height=n, width=n, count=1, dtype="float64",
                       crs=UTM, transform=Affine(25.0, 0.0, west, 0.0, -25.0, north), nodata=np.nan) as r:
        r.write(depth, 1)
    lon, lat = np.linspace(3.85, 4.0, 16), np.linspace(51.92, 51.99, 8)
    frames = np.array([-0.6, 0.0, 0.6])[:, None, None] * np.ones((1, lat.size, lon.size))
    ds = xr.Dataset({"u": (("time", "lat", "lon"), frames, {"standard_name": "eastward_sea_water_velocity"}),
                     "v": (("time", "lat", "lon"), 0.5 * frames, {"standard_name": "northward_sea_water_velocity"})},
                    coords={"time": ("time", np.array(["2026-06-01T00:00", "2026-06-01T03:00", "2026-06-01T06:00"],
                                                      dtype="datetime64[ns]")),
                            "lon": ("lon", lon, {"standard_name": "longitude"}),
                            "lat": ("lat", lat, {"standard_name": "latitude"})})
    ds.to_netcdf(tmp_path / "flow.nc")
    s = study_from_dict(_study({"file": str(f), "layer": "centreline", "polygon_layer": "channel",
                                "bathymetry": str(tmp_path / "survey.tif"), "depth": None}, runs=2,
                               conditions=[{"current_field": str(tmp_path / "flow.nc"), "tide_m": [0.0, 1.0],
                                            "start_time": ["2026-06-01T00:00Z", "2026-06-01T06:00Z"]}]))
    assert s.channel.depth is not None and 13.9 < s.channel.depth < 14.1  # the raster's along the centreline
    summary = run_study(s, out=tmp_path / "out", workers=1, progress=False)
    assert len(summary.outcomes) == 2 and not summary.failed
    out = tmp_path / "out"
    for name in ("report.html", "tracks.png", "study.gpkg", "summary.json"):
        assert (out / name).is_file(), name
    g = geometry(summary)
    assert any(c["depth_m"] == 0.0 and c["lines"] for c in g["bathymetry"])  # the coastline
    assert len(g["currents"]["x"]) == len(g["currents"]["u"]) > 100
    ukc = [o.bins["ukc_min_m"].min() for o in summary.outcomes]
    assert all(2.0 < k < 10.0 for k in ukc), ukc  # the local depth (14 to 18 m plus the tide) less 8.5 m and squat
