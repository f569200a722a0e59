"""Benchmark: one simulated hour of KVLCC2 at dt 0.1 s (RK4) in the ``main`` environment, open loop.

Each step is one :func:`shipsim.simulator.advance` (RK4, 4 MMG right-hand sides with current, wind and wave
drift) plus one :func:`shipsim.simulator.observe` (first-order wave motion of every component), as in the closed
loop.  The commands are a slow rudder sine so the ship manoeuvres.  Compilation is excluded (a warm-up run first);
the figure is the best of several repeats on one core.  The scalar baseline (benchmarks/baseline.py) is measured in
the same run, and ``ratio_to_baseline`` is the simulator's steps/s over the baseline's: the figure to compare
between runs and machines.  The last line printed is a JSON object.

    .venv/bin/python benchmarks/simulator.py
"""

from __future__ import annotations

import json
import math
import time

import numpy as np

from baseline import scalar_baseline
from shipsim.environment import load_environment
from shipsim.simulator import Simulator, simulate
from shipsim.state import NMOTION, STATE_DTYPE, ShipState
from shipsim.status import CODES
from shipsim.vessel import load_vessel


def main(repeats: int = 7) -> dict[str, float]:
    vessel = load_vessel("kvlcc2")
    env = load_environment("main")
    dt = 0.1
    n_steps = round(3600.0 / dt)
    sim = Simulator(vessel, env, dt=dt, seed=1, record=False)
    n_sp = vessel.self_propulsion_rev_s(vessel.service_speed)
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
            raise SystemExit(f"benchmark run diverged: code {code} after {done} steps")
        if i > 0:  # run 0 compiles / loads the cache
            best = min(best, el)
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
    main()
