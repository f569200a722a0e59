"""Benchmark: one simulated hour of KVLCC2 at dt 0.1 s (RK4) in the ``main`` environment, open loop.

Each step is one :func:`shipsim.simulator.advance` (RK4, 4 MMG right-hand sides with current, wind and wave
drift) plus one :func:`shipsim.simulator.observe` (first-order wave motion of every component), as in the closed
loop.  The commands are a slow rudder sine so the ship manoeuvres.  Compilation is excluded (a warm-up run first);
the figure is the best of several repeats on one core.  The scalar baseline (benchmarks/baseline.py) is measured in
the same run, and ``ratio_to_baseline`` is the simulator's steps/s over the baseline's: the figure to compare
between runs and machines.  The last line printed is a JSON object.

    .venv/bin/python benchmarks/simulator.py
    .venv/bin/python benchmarks/simulator.py --depth 12.75

With ``--depth M`` the same hour is simulated twice in the same run, in deep water and in water ``M`` m deep
inside a straight 400 m wide channel with sloped banks (shallow-water coefficients, Romisch squat and the UKC
check of every step), and both rates are printed with their ratio (``shallow_over_deep``).  The vessel is then
``tanker_l186`` (12.75 m is h/T 1.5 for its 8.5 m draught) unless ``--vessel`` says otherwise.

With ``--field`` the same hour is simulated in the main environment in a uniform depth (1.5 draughts) with its
uniform current, and over a bathymetry (a 25 m GeoTIFF over 60 km, 1.35-1.65 draughts deep) with the same current
given as a CF NetCDF field (a 121 x 121 grid, hourly frames, a 10 % tidal and spatial variation about the uniform
value), so that every step interpolates the depth table, the depth and the current in space and time and checks
the clearance under the hull's outline; interleaved, and ``field_over_uniform`` (steps/s over the field and
bathymetry over steps/s without) is printed (issue 22 asks >= 0.7).
"""

from __future__ import annotations

import argparse
import json
import math
import time

import numpy as np

from baseline import scalar_baseline
from shipsim.environment import Environment, environment_from_dict, load_environment
from shipsim.simulator import Simulator, simulate
from shipsim.state import NMOTION, STATE_DTYPE, ShipState
from shipsim.status import CODES
from shipsim.vessel import Vessel, load_vessel
from shipsim.vessel.shallow import shallow_water_vessel


def channel_environment(env: Environment, depth: float) -> Environment:
    """``env`` in water ``depth`` m deep, in a straight channel (east, 400 m wide at the bottom, banks 1:3)."""
    banks = {"centreline": [[-50_000.0, 0.0], [50_000.0, 0.0]], "width": 400.0, "bank": "sloped", "slope": 3.0}
    return environment_from_dict({**env.model_dump(mode="json"), "water_depth": depth, "banks": banks},
                                 "benchmark channel")


def rate(vessel: Vessel, env: Environment, repeats: int) -> tuple[float, float]:
    """(best wall time s, steps/s) of one simulated hour at dt 0.1 s (run 0 compiles or loads the cache and is not
    counted)."""
    dt = 0.1
    n_steps = round(3600.0 / dt)
    sim = Simulator(vessel, env, dt=dt, seed=1, record=False)
    n_sp = shallow_water_vessel(vessel, env.water_depth).self_propulsion_rev_s(vessel.service_speed)
    t = np.arange(n_steps) * dt
    rudder = np.radians(10.0) * np.sin(2.0 * math.pi * t / 600.0)
    prop = np.full(n_steps, n_sp)
    vp, ep = sim.params
    lf = np.empty(n_steps + 1, STATE_DTYPE)
    obs = np.empty((n_steps + 1, NMOTION))
    x0 = ShipState(u=vessel.service_speed, propeller=n_sp).to_record()
    best = math.inf
    for i in range(repeats + 1):
        x = x0.copy()
        t0 = time.perf_counter()
        done, code = simulate(x[0], 0.0, dt, rudder, prop, vp, ep, lf, obs)
        el = time.perf_counter() - t0
        if code != CODES.running or done != n_steps:
            raise SystemExit(f"benchmark run stopped: code {code} after {done} steps")
        if i > 0:
            best = min(best, el)
    return best, n_steps / best


def field_environment(env: Environment, folder: str) -> Environment:
    """``env`` with its uniform current replaced by a field file (written into ``folder``) about the same value."""
    import pandas as pd
    import xarray as xr

    c = env.current
    ce, cn = c.speed * math.cos(c.direction), c.speed * math.sin(c.direction)
    x = np.linspace(-30_000.0, 30_000.0, 121)
    gx, gy = np.meshgrid(x, x)
    frames = np.arange(3)
    var = 1.0 + 0.1 * np.sin(gx / 7000.0)[None] * np.cos(gy / 9000.0)[None] * (1.0 + 0.5 * frames[:, None, None])
    axes = {"standard_name": "projection_x_coordinate"}, {"standard_name": "projection_y_coordinate"}
    ds = xr.Dataset({"u": (("time", "y", "x"), ce * var, {"standard_name": "eastward_sea_water_velocity"}),
                     "v": (("time", "y", "x"), cn * var, {"standard_name": "northward_sea_water_velocity"})},
                    coords={"time": ("time", pd.date_range("2026-01-01", periods=3, freq="h").values),
                            "x": ("x", x, axes[0]), "y": ("y", x, axes[1])})
    path = f"{folder}/field.nc"
    ds.to_netcdf(path)
    import rasterio
    from rasterio.transform import Affine

    n = 2400
    cx = -30_000.0 + 25.0 * (np.arange(n) + 0.5)
    bx, by = np.meshgrid(cx, cx[::-1])
    depth = env.water_depth * (1.0 + 0.1 * np.sin(bx / 3000.0) * np.cos(by / 4000.0))
    tif = f"{folder}/survey.tif"
    with rasterio.open(tif, "w", driver="GTiff", height=n, width=n, count=1, dtype="float64",
                       transform=Affine(25.0, 0.0, -30_000.0, 0.0, -25.0, 30_000.0)) as f:
        f.write(depth, 1)
    data = env.model_dump(mode="json")
    data.pop("current")
    return environment_from_dict({**data, "current_field": path, "bathymetry": tif}, "benchmark field")


def main(repeats: int = 7, depth: float | None = None, vessel_name: str | None = None,
         field: bool = False) -> dict[str, object]:
    vessel = load_vessel(vessel_name or ("kvlcc2" if depth is None else "tanker_l186"))
    env = load_environment("main")
    if field:
        import tempfile

        env = environment_from_dict({**env.model_dump(mode="json"), "water_depth": 1.5 * vessel.draft}, "uniform")
        with tempfile.TemporaryDirectory() as tmp:
            fenv = field_environment(env, tmp)
            walls = [rate(vessel, e, max(1, repeats // 2)) for e in (env, fenv, env, fenv)]
        uni = min(walls[0][0], walls[2][0])
        fld = min(walls[1][0], walls[3][0])
        n = round(3600.0 / 0.1)
        out: dict[str, object] = {"vessel": vessel.name, "environment": env.name,
                                  "uniform_steps_per_s": n / uni, "field_steps_per_s": n / fld,
                                  "field_over_uniform": uni / fld}
        print(f"{vessel.name}, main environment, h/T 1.5: uniform current and depth {n / uni:,.0f} steps/s, current "
              f"field and bathymetry {n / fld:,.0f} steps/s, ratio {uni / fld:.3f} (required >= 0.7)")
        print(json.dumps(out))
        return out
    if depth is not None:
        shallow = channel_environment(env, depth)
        # interleaved, so that a change of the machine's speed during the run hits both alike
        walls = [rate(vessel, e, max(1, repeats // 2)) for e in (env, shallow, env, shallow)]
        deep_best = min(walls[0][0], walls[2][0])
        shallow_best = min(walls[1][0], walls[3][0])
        n = round(3600.0 / 0.1)
        res: dict[str, object] = {
            "vessel": vessel.name, "environment": env.name, "depth_m": depth,
            "h_over_T": depth / vessel.draft, "banks": "sloped 1:3, 400 m bottom width",
            "deep_steps_per_s": n / deep_best, "shallow_steps_per_s": n / shallow_best,
            "shallow_over_deep": deep_best / shallow_best,
        }
        print(f"{vessel.name}, main environment, {n} RK4 steps + observation: deep water {n / deep_best:,.0f} "
              f"steps/s, {depth:g} m (h/T {depth / vessel.draft:.2f}) with banks {n / shallow_best:,.0f} steps/s, "
              f"ratio {deep_best / shallow_best:.3f} (required >= 0.7)")
        print(json.dumps(res))
        return res
    best, _ = rate(vessel, env, repeats)
    dt = 0.1
    n_steps = round(3600.0 / dt)
    sim = Simulator(vessel, env, dt=dt, seed=1, record=False)
    n_sp = vessel.self_propulsion_rev_s(vessel.service_speed)
    rudder = np.radians(10.0) * np.sin(2.0 * math.pi * np.arange(n_steps) * dt / 600.0)
    ep = sim.params[1]
    # the Python-facing path (one Simulator.step per call, as the node layer uses it), for reference
    sim.reset(ShipState(u=vessel.service_speed, propeller=n_sp))
    sim.step(0.0, n_sp)  # untimed: binds the step's compiled entry point (as run 0 above loads the cache)
    sim.reset(ShipState(u=vessel.service_speed, propeller=n_sp))
    m = 5000
    t0 = time.perf_counter()
    for i in range(m):
        sim.step(float(rudder[i]), n_sp)
    py_rate = m / (time.perf_counter() - t0)
    baseline = scalar_baseline()
    result = {
        "vessel": vessel.name,
        "environment": env.name,
        "dt_s": dt,
        "steps": n_steps,
        "wave_components": int(ep.waves.omega.shape[0]),
        "wall_s": best,
        "steps_per_s": n_steps / best,
        "realtime_factor": 3600.0 / best,
        "python_step_per_s": py_rate,
        "baseline_steps_per_s": baseline,
        "ratio_to_baseline": n_steps / best / baseline,
    }
    print(f"KVLCC2, main environment, {n_steps} RK4 steps of {dt} s + observation: best {best * 1e3:.2f} ms")
    print(f"Simulator.step from Python: {py_rate:,.0f} steps/s")
    print(json.dumps(result))
    return result


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--depth", type=float, default=None, help="water depth, m: measure shallow beside deep")
    parser.add_argument("--vessel", default=None, help="built-in vessel (default kvlcc2; tanker_l186 with --depth)")
    parser.add_argument("--field", action="store_true", help="measure a current field beside the uniform current")
    parser.add_argument("--repeats", type=int, default=7)
    a = parser.parse_args()
    main(a.repeats, a.depth, a.vessel, a.field)
