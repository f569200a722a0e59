"""Bathymetry rasters (shipsim.environment.bathymetry, shipsim.vessel.depth_table): GeoTIFFs written here with
rasterio; the runs over them checked against the single-depth runs (the exact coefficients at that depth), the
depth table against shallow_water_vessel itself, and the grounding point against the hull's geometry."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import rasterio
from rasterio.transform import Affine

from shipsim.environment import environment_from_dict
from shipsim.errors import ConfigError
from shipsim.simulator import Simulator
from shipsim.state import ShipState
from shipsim.status import RunStatus
from shipsim.studies.config import study_from_dict
from shipsim.vessel import load_vessel
from shipsim.vessel.depth_table import depth_table, local_vessel
from shipsim.vessel.params import vessel_params
from shipsim.vessel.shallow import shallow_water_vessel, squat_params

SHIP = "tanker_l186"


def write_tif(path: Path, depth: np.ndarray, *, west: float = -5000.0, north: float = 15000.0, cell: float = 50.0,
              crs: str | None = None) -> Path:
    """A north-up GeoTIFF of ``depth`` (rows from north to south), cells of ``cell`` m, NaN as no data."""
    with rasterio.open(path, "w", driver="GTiff", height=depth.shape[0], width=depth.shape[1], count=1,
                       dtype="float64", crs=crs, transform=Affine(cell, 0.0, west, 0.0, -cell, north),
                       nodata=np.nan) as f:
        f.write(depth, 1)
    return path


def _sim(env: dict, state: ShipState) -> Simulator:
    with pytest.warns(Warning):  # the tanker's range warnings in shallow water
        sim = Simulator(load_vessel(SHIP), environment_from_dict(env), seed=3)
    sim.reset(state)
    return sim


def _turn(env: dict, x: float = 1000.0, y: float = 2000.0, n: int = 1500) -> tuple[np.ndarray, Simulator]:
    sim = _sim(env, ShipState(x=x, y=y, theta=0.3, u=4.0, propeller=1.0))
    lf, _ = sim.run(np.full(n, math.radians(20.0)), np.full(n, 1.0))
    return lf, sim


def test_the_depth_table_interpolates_the_exact_coefficients() -> None:
    for name in ("tanker_l186", "kvlcc2"):
        v = load_vessel(name)
        table = depth_table(v)
        base = vessel_params(v)._replace(depth_table=table)
        for h_over_t in (1.05, 1.1, 1.3, 1.76, 2.0, 3.0, 6.0):
            h = h_over_t * v.draft
            exact = vessel_params(shallow_water_vessel(v, h))
            got = local_vessel(base, table, h)
            for f in exact.hull._fields:
                # linear in s = -ln(1 - T/h) on 161 nodes: within 0.31 % (a piecewise correction's kink near h/T 2)
                assert getattr(got.hull, f) == pytest.approx(getattr(exact.hull, f), rel=3.5e-3, abs=1e-9), (h, f)
            for f in ("t_P", "w_P0"):
                assert getattr(got.propeller, f) == pytest.approx(getattr(exact.propeller, f), rel=3.5e-3)
            for f in ("gamma_plus", "gamma_minus", "epsilon", "a_H", "x_H"):
                assert getattr(got.rudder, f) == pytest.approx(getattr(exact.rudder, f), rel=3.5e-3)
            sq = squat_params(v, h)
            assert got.squat.clearance == pytest.approx(h - v.draft, abs=1e-12)
            assert got.squat.bow == pytest.approx(sq.bow, rel=3.5e-3)
            assert got.squat.inv_v_crit == pytest.approx(sq.inv_v_crit, rel=3.5e-3)


def test_a_flat_raster_sails_as_the_single_depth(tmp_path: Path) -> None:
    f = write_tif(tmp_path / "flat.tif", np.full((400, 400), 12.75))
    a, sa = _turn({"water_depth": 12.75})
    b, sb = _turn({"bathymetry": str(f)})
    assert sb.environment.water_depth == 12.75  # the nominal depth: the raster's median
    # the table's interpolation error (< 0.5 % on a coefficient) moves the 150 s turn by centimetres
    assert np.max(np.hypot(a["x"] - b["x"], a["y"] - b["y"])) < 0.5
    assert sa.squat()[2] == pytest.approx(sb.squat()[2], abs=5e-3)


def test_a_depth_step_turns_and_squats_as_the_single_depth_runs(tmp_path: Path) -> None:
    # west of x = 5000 m the water is 30 m deep, east of it 10.5 m (h/T 1.24): a turn made wholly on one side
    # turns as the single-depth run of that depth; the squat changes across the step
    depth = np.full((400, 400), 30.0)
    depth[:, 200:] = 10.5  # columns from x = 5000 m
    f = write_tif(tmp_path / "step.tif", depth)
    deep, _ = _turn({"water_depth": 30.0}, x=-2500.0)
    shallow, _ = _turn({"water_depth": 10.5}, x=8000.0)
    over_deep, _ = _turn({"bathymetry": str(f)}, x=-2500.0)
    over_shallow, s = _turn({"bathymetry": str(f)}, x=8000.0)
    assert np.max(np.hypot(deep["x"] - over_deep["x"], deep["y"] - over_deep["y"])) < 0.5
    assert np.max(np.hypot(shallow["x"] - over_shallow["x"], shallow["y"] - over_shallow["y"])) < 0.5
    # and the two single-depth turns differ by far more than that (the shallow water widens the turn)
    assert np.hypot(deep["x"][-1] - 10500.0 - shallow["x"][-1], deep["y"][-1] - shallow["y"][-1]) > 20.0
    ukc_shallow = s.squat()[2]
    assert ukc_shallow == pytest.approx(_turn({"water_depth": 10.5}, x=8000.0)[1].squat()[2], abs=5e-3)
    assert ukc_shallow < 2.0


def test_a_ship_grounds_where_its_bow_meets_a_shoal(tmp_path: Path) -> None:
    # 15 m of water, shoaling to 5 m (above the 8.5 m draught) north of y = 3000 m: a ship sailing north stops
    # grounded when its bow (L/2 = 93 m ahead of midship) reaches the shoal, not its midship
    depth = np.full((400, 400), 15.0)
    rows_north = int((15000.0 - 3000.0) / 50.0)  # rows from the north edge down to y = 3000 m
    depth[: rows_north, :] = 5.0
    f = write_tif(tmp_path / "shoal.tif", depth)
    sim = _sim({"bathymetry": str(f), "water_depth": 15.0}, ShipState(x=0.0, y=2000.0, theta=0.5 * math.pi, u=3.0,
                                                                        propeller=0.8))
    n = 6000
    lf, _ = sim.run(np.zeros(n), np.full(n, 0.8))
    assert sim.status is RunStatus.GROUNDED
    y_stop = float(np.nanmax(lf["y"]))
    L = load_vessel(SHIP).L_pp
    # the bilinear depth crosses the 8.5 m draught plus the squat within a cell (50 m) south of y = 3000 m + 25 m
    assert 3000.0 - 50.0 - 0.5 * L < y_stop < 3000.0 + 25.0 - 0.5 * L + 5.0


def test_a_study_over_a_bathymetry_validates_its_raster(tmp_path: Path) -> None:
    depth = np.full((100, 200), 14.0)
    f = write_tif(tmp_path / "survey.tif", depth, west=-1000.0, north=2500.0, cell=50.0)
    base = {"name": "bathy", "runs": 2, "channel": {"centreline": [[0.0, 0.0], [6000.0, 0.0]], "width": 200.0,
                                                     "speed": 4.0, "bathymetry": str(f)},
            "conditions": [{"tide_m": [0.5, 2.0]}]}
    s = study_from_dict(base)
    assert s.channel.depth == 14.0  # the shallowest along the centreline, below the datum
    from shipsim.studies.plan import run_scenario

    sc, _ = run_scenario(s, 0)
    assert 0.5 <= sc.environment.tide_m <= 2.0
    assert sc.environment.water_depth == pytest.approx(14.0 + sc.environment.tide_m)
    holed = depth.copy()
    holed[50, 40] = np.nan  # inside the channel: x = 1025, y = 0
    g = write_tif(tmp_path / "holed.tif", holed, west=-1000.0, north=2500.0, cell=50.0)
    with pytest.raises(ConfigError, match=r"no depth .* inside the channel"):
        study_from_dict({**base, "channel": {**base["channel"], "bathymetry": str(g)}})
    short = write_tif(tmp_path / "short.tif", depth[:, :100], west=-1000.0, north=2500.0, cell=50.0)
    with pytest.raises(ConfigError, match="does not cover the channel's centreline"):
        study_from_dict({**base, "channel": {**base["channel"], "bathymetry": str(short)}})
    with pytest.raises(ConfigError, match="tide_m needs the channel's bathymetry"):
        study_from_dict({**base, "channel": {**base["channel"], "bathymetry": None, "depth": 14.0}})
    with pytest.raises(ConfigError, match="no such file"):
        environment_from_dict({"bathymetry": str(tmp_path / "none.tif")})
    with pytest.raises(ConfigError, match=r"tide_m .* needs a bathymetry"):
        environment_from_dict({"tide_m": 1.0})
    with pytest.raises(ConfigError, match="not both"):  # a fixed environment takes no sampled tide
        study_from_dict({**base, "conditions": [{"environment": "calm", "tide_m": 1.0}]})
    # the model itself (what scenario files and the Python API validate) gives a bathymetry its nominal depth
    from shipsim.environment import Environment

    env = Environment.model_validate({"bathymetry": str(f), "tide_m": 1.0})
    assert env.water_depth == 15.0 and env.is_shallow


def test_a_raster_in_lonlat_is_reprojected_to_the_sailing_crs(tmp_path: Path) -> None:
    """A GeoTIFF in EPSG:4326 whose depth grows linearly with latitude, sailed in UTM 31N: the depth at a UTM point
    is the formula at that point's latitude by pyproj.  GDAL's bilinear warp onto the 46 m UTM grid lands about a
    metre off (0.02 m of depth on this 0.018 m/m slope, a fortieth of a cell): held to 0.05 m, 2.5 m of position."""
    import pyproj

    from shipsim.environment.bathymetry import depth_along, raster_extent

    lon0, lat0, step, n = 3.9, 52.05, 0.0005, 200  # north-west corner, cell, cells a side
    lats = lat0 - step * (np.arange(n) + 0.5)
    depth = np.repeat((10.0 + 2000.0 * (lat0 - lats))[:, None], n, axis=1)  # 10 m at the top, 1 m per 0.0005 deg
    f = tmp_path / "geo.tif"
    with rasterio.open(f, "w", driver="GTiff", height=n, width=n, count=1, dtype="float64", crs="EPSG:4326",
                       transform=Affine(step, 0.0, lon0, 0.0, -step, lat0), nodata=np.nan) as r:
        r.write(depth, 1)
    x0, y0, x1, y1 = raster_extent(str(f), "EPSG:32631")
    to_utm = pyproj.Transformer.from_crs("EPSG:4326", "EPSG:32631", always_xy=True)
    to_geo = pyproj.Transformer.from_crs("EPSG:32631", "EPSG:4326", always_xy=True)
    cx, cy = to_utm.transform(lon0 + 0.05, lat0 - 0.05)
    assert x0 < cx < x1 and y0 < cy < y1
    pts = np.array([[cx + dx, cy + dy] for dx in (-1500.0, 0.0, 1500.0) for dy in (-1500.0, 0.0, 1500.0)])
    got = depth_along(str(f), "EPSG:32631", pts)
    want = [10.0 + 2000.0 * (lat0 - to_geo.transform(x, y)[1]) for x, y in pts]
    assert np.allclose(got, want, atol=0.05)
    with pytest.raises(ConfigError, match="no CRS to sail in"):
        depth_along(str(f), None, pts)
