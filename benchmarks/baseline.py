"""The scalar baseline: a fixed compiled workload that does not depend on shipsim, measured in the same run as a
benchmark so that its speed can be given as a ratio (the machines here change speed by 3x from day to day).

The workload: RK4 of a damped nonlinear pendulum with a sine forcing, 0.1 s steps, scalar float64 arithmetic
with sin and cos in every stage, the kind of arithmetic an MMG right-hand side does.  ``steps_per_s`` is the
best of several repeats.

    .venv/bin/python benchmarks/baseline.py
"""

from __future__ import annotations

import json
import math
import time

import numba


@numba.njit(cache=True)
def _pendulum(n: int, dt: float) -> float:
    th = 0.3
    om = 0.0

    def f(t: float, th: float, om: float) -> tuple[float, float]:
        return om, -0.05 * om - 9.81 * math.sin(th) + 0.3 * math.cos(0.7 * t)

    t = 0.0
    for _ in range(n):
        a1, b1 = f(t, th, om)
        a2, b2 = f(t + 0.5 * dt, th + 0.5 * dt * a1, om + 0.5 * dt * b1)
        a3, b3 = f(t + 0.5 * dt, th + 0.5 * dt * a2, om + 0.5 * dt * b2)
        a4, b4 = f(t + dt, th + dt * a3, om + dt * b3)
        th += dt / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
        om += dt / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4)
        t += dt
    return th


def scalar_baseline(steps: int = 2_000_000, repeats: int = 5) -> float:
    """Steps per second of the baseline workload on this machine now (best of ``repeats``)."""
    _pendulum(10, 0.1)  # compile or load the cache
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        _pendulum(steps, 0.1)
        best = min(best, time.perf_counter() - t0)
    return steps / best


if __name__ == "__main__":
    print(json.dumps({"benchmark": "scalar_baseline", "steps_per_s": round(scalar_baseline())}))
