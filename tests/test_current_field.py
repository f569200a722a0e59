"""Current fields from CF NetCDF files (shipsim.environment.current_field): the files are written here with xarray,
and the runs checked against today's uniform current (bit for bit), closed-form drifts and pyproj's own
meridian convergence."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import xarray as xr

from shipsim.environment import environment_from_dict
from shipsim.environment.current_field import load_current_field, sample
from shipsim.errors import ConfigError
from shipsim.simulator import Simulator
from shipsim.state import ShipState
from shipsim.vessel import load_vessel


def write_field(path: Path, x: np.ndarray, y: np.ndarray, u: np.ndarray, v: np.ndarray, *,
                times: list[str] | None = None, geographic: bool = False, crs_wkt: str | None = None,
                names: tuple[str, str] = ("eastward_sea_water_velocity", "northward_sea_water_velocity")) -> Path:
    """A CF NetCDF current field: u, v float[n_t, n_y, n_x] (or [n_y, n_x] without times) on axes x, y."""
    xn, yn = ("lon", "lat") if geographic else ("x", "y")
    dims = ("time", yn, xn) if times is not None else (yn, xn)
    coords: dict[str, object] = {
        xn: (xn, x, {"standard_name": "longitude" if geographic else "projection_x_coordinate",
                     "units": "degrees_east" if geographic else "m"}),
        yn: (yn, y, {"standard_name": "latitude" if geographic else "projection_y_coordinate",
                     "units": "degrees_north" if geographic else "m"}),
    }
    if times is not None:
        coords["time"] = ("time", pd.to_datetime(times).values, {"standard_name": "time"})
    attrs_u = {"standard_name": names[0], "units": "m s-1"}
    attrs_v = {"standard_name": names[1], "units": "m s-1"}
    data = {"u": (dims, u, dict(attrs_u)), "v": (dims, v, dict(attrs_v))}
    ds = xr.Dataset(data, coords=coords)
    if crs_wkt is not None:
        ds["crs"] = xr.DataArray(0, attrs={"crs_wkt": crs_wkt})
        ds["u"].attrs["grid_mapping"] = "crs"
        ds["v"].attrs["grid_mapping"] = "crs"
    ds.to_netcdf(path)
    return path


def _turn(env: dict, n: int = 1500) -> np.ndarray:
    """A 20 deg turn of the tanker at 6 m/s in ``env``: the open-loop LF states."""
    sim = Simulator(load_vessel("tanker_l186"), environment_from_dict(env), seed=3)
    sim.reset(ShipState(x=1000.0, y=2000.0, theta=0.3, u=6.0, propeller=1.4))
    lf, _ = sim.run(np.full(n, math.radians(20.0)), np.full(n, 1.4))
    return np.column_stack([lf[k] for k in ("x", "y", "theta", "u", "v", "r")])


def test_a_uniform_field_gives_todays_uniform_current_bit_for_bit(tmp_path: Path) -> None:
    speed, toward = 0.8, math.radians(130.0)
    ce, cn = speed * math.cos(toward), speed * math.sin(toward)
    x = np.linspace(-5000.0, 15000.0, 21)
    y = np.linspace(-5000.0, 15000.0, 11)
    shape = (3, y.size, x.size)
    f = write_field(tmp_path / "uniform.nc", x, y, np.full(shape, ce), np.full(shape, cn),
                    times=["2026-06-01T00:00", "2026-06-01T01:00", "2026-06-01T02:00"])
    uniform = _turn({"current": {"speed": speed, "toward_deg": 130.0}, "waves": {"height": 1.5, "period": 8.0,
                                                                                  "toward_deg": 40.0}})
    field = _turn({"current_field": str(f), "start_time": "2026-06-01T00:30:00Z",
                   "waves": {"height": 1.5, "period": 8.0, "toward_deg": 40.0}})
    assert np.array_equal(uniform, field)
    calm = _turn({"waves": {"height": 1.5, "period": 8.0, "toward_deg": 40.0}})
    assert not np.array_equal(uniform, calm)  # the current does move the ship


def _drift(env: dict, x0: float, u0: float, t_end: float) -> np.ndarray:
    """A ship at rest in the water (relative velocity 0, propeller stopped), heading east from (x0, 0)."""
    sim = Simulator(load_vessel("tanker_l186"), environment_from_dict(env), seed=0)
    sim.reset(ShipState(x=x0, y=0.0, theta=0.0, u=u0, propeller=0.0))
    n = round(t_end / sim.dt)
    lf, _ = sim.run(np.zeros(n), np.zeros(n))
    return np.column_stack([lf[k] for k in ("x", "y", "theta", "u", "v")])


def test_a_linear_field_drifts_the_ship_as_the_closed_form(tmp_path: Path) -> None:
    # c_e = c0 + a x (steady, no north component): a ship at rest in the water drifts as dx/dt = c0 + a x,
    # x(t) = (x0 + c0/a) e^(a t) - c0/a; its velocity through the water stays 0, so no hull force acts
    c0, a = 0.3, 2e-4
    x = np.linspace(-1000.0, 9000.0, 11)
    y = np.linspace(-3000.0, 3000.0, 4)
    u = np.broadcast_to(c0 + a * x, (y.size, x.size)).copy()
    f = write_field(tmp_path / "linear.nc", x, y, u, np.zeros_like(u))
    x0, t_end = 500.0, 1200.0
    out = _drift({"current_field": str(f)}, x0, c0 + a * x0, t_end)
    exact = (x0 + c0 / a) * math.exp(a * t_end) - c0 / a
    assert out[-1, 0] == pytest.approx(exact, abs=1e-6)  # RK4 at 0.1 s: error ~ (a dt)^4, far below 1 um
    assert out[-1, 3] == pytest.approx(c0 + a * exact, abs=1e-9)
    assert np.max(np.abs(out[:, 1])) < 1e-9 and np.max(np.abs(out[:, 2])) < 1e-12


def test_a_field_changing_in_time_drifts_as_its_integral(tmp_path: Path) -> None:
    # uniform in space, c_e = b t from the start time: x(t) = x0 + b t^2 / 2 (frames an hour apart, linear)
    b = 1.0 / 3600.0
    x = np.array([-1e5, 1e5])
    y = np.array([-1e5, 1e5])
    frames = np.array([0.0, 1.0, 2.0])[:, None, None] * np.ones((1, 2, 2))  # 0, 1, 2 m/s an hour apart
    f = write_field(tmp_path / "tide.nc", x, y, frames, np.zeros_like(frames),
                    times=["2026-03-01T00:00", "2026-03-01T01:00", "2026-03-01T02:00"])
    t_end = 1800.0
    out = _drift({"current_field": str(f), "start_time": "2026-03-01T00:30:00"}, 0.0, 0.5, t_end)
    assert out[-1, 0] == pytest.approx(0.5 * t_end + 0.5 * b * t_end**2, abs=1e-6)
    # sampled directly: at the run's t = 1800 s the field is at 01:00, 1 m/s, rising at b
    cf, _ = load_current_field(str(f), sail_crs=None, draft=11.0, start_time="2026-03-01T00:30:00")
    got = sample(cf, 0.0, 0.0, 1800.0)
    assert got[0] == pytest.approx(1.0, abs=1e-12) and got[6] == pytest.approx(b, rel=1e-12)


def test_a_geographic_field_is_turned_to_the_grid_by_the_meridian_convergence(tmp_path: Path) -> None:
    import pyproj

    lon = np.linspace(4.0, 5.0, 21)  # UTM 31N (central meridian 3 E): grid north differs from true north
    lat = np.linspace(51.5, 52.5, 21)
    f = write_field(tmp_path / "geo.nc", lon, lat, np.ones((lat.size, lon.size)), np.zeros((lat.size, lon.size)),
                    geographic=True)
    cf, info = load_current_field(str(f), sail_crs="EPSG:32631", draft=11.0, start_time=None)
    assert info.crs is not None and "4326" in info.crs
    tf = pyproj.Transformer.from_crs("EPSG:4326", "EPSG:32631", always_xy=True)
    px, py = tf.transform(4.5, 52.0)
    ce, cn = sample(cf, px, py, 0.0)[:2]
    assert math.hypot(ce, cn) == pytest.approx(1.0, abs=1e-6)
    gamma = pyproj.Proj("EPSG:32631").get_factors(4.5, 52.0).meridian_convergence  # deg, pyproj's own
    # a true-east current, seen on a grid whose north is turned by the convergence
    assert abs(math.degrees(math.atan2(cn, ce))) == pytest.approx(abs(gamma), abs=1e-3)
    # east of the central meridian grid north lies west of true north: true east points above grid east
    assert cn > 0.0


def test_bad_field_files_are_clear_errors(tmp_path: Path) -> None:
    x = np.linspace(0.0, 1000.0, 3)
    with pytest.raises(ConfigError, match="no such file"):
        load_current_field(str(tmp_path / "none.nc"), sail_crs=None, draft=10.0, start_time=None)
    bad = write_field(tmp_path / "names.nc", x, x, np.zeros((3, 3)), np.zeros((3, 3)),
                      names=("speed_of_something", "other"))
    with pytest.raises(ConfigError, match=r"standard names.*u \(speed_of_something\)"):
        load_current_field(str(bad), sail_crs=None, draft=10.0, start_time=None)
    timed = write_field(tmp_path / "t.nc", x, x, np.zeros((2, 3, 3)), np.zeros((2, 3, 3)),
                        times=["2026-01-01T00:00", "2026-01-01T01:00"])
    with pytest.raises(ConfigError, match=r"outside the field's times 2026-01-01T00:00:00Z to 2026-01-01T01:00:00Z"):
        load_current_field(str(timed), sail_crs=None, draft=10.0, start_time="2026-01-02T00:00:00Z")
    with pytest.raises(ConfigError, match="missing CRS"):
        load_current_field(str(timed), sail_crs="EPSG:32631", draft=10.0, start_time=None)
    geo = write_field(tmp_path / "g.nc", np.array([3.0, 3.1]), np.array([52.0, 52.1]), np.zeros((2, 2)),
                      np.zeros((2, 2)), geographic=True)
    with pytest.raises(ConfigError, match="no CRS to sail in"):
        load_current_field(str(geo), sail_crs=None, draft=10.0, start_time=None)
    with pytest.raises(ConfigError, match="current_field"):
        environment_from_dict({"current": {"speed": 1.0, "toward_deg": 0.0}, "current_field": str(timed)})
