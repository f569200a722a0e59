"""The speed anchor ``benchmarks/bare_mmg.py`` (issue 21) computes what the simulator computes.

The bare loop is the MMG model, RK4 and the actuators written again as one function over scalar locals; it is an
anchor for a speed ratio only if it does the same arithmetic.  So it must agree with ``Simulator.run`` to 1e-9
(relative to each state's largest magnitude, every step) on manoeuvres that use every branch it has: a hard-over
turn, a zigzag of the rudder against its rate limit, and a propeller run down to astern and back (the
astern-rotation branches, the rate limit of the shaft).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))

from bare_mmg import bare_run, coefficients, simulator_run, turn_inputs
from shipsim.vessel import load_vessel

STATES = ("x", "y", "theta", "u", "v", "r")


def _commands(kind: str, vessel_name: str, steps: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    v = load_vessel(vessel_name)
    x0, rudder, prop = turn_inputs(v, steps)
    t = np.arange(steps) * 0.1
    if kind == "zigzag":
        rudder = np.radians(20.0) * np.sign(np.sin(2.0 * math.pi * t / 120.0))
    elif kind == "astern":
        n_sp = prop[0]
        prop = np.where(t < 900.0, -0.8 * n_sp, n_sp)  # crash stop until going astern, then ahead again
        rudder = np.radians(10.0) * np.sin(2.0 * math.pi * t / 400.0)
    return x0, rudder, prop


@pytest.mark.parametrize("vessel_name", ["kvlcc2", "tanker_l186"])
@pytest.mark.parametrize("kind", ["turn", "zigzag", "astern"])
def test_bare_loop_agrees_with_simulator_run(vessel_name: str, kind: str) -> None:
    x0, rudder, prop = _commands(kind, vessel_name, 12_000)
    vessel = load_vessel(vessel_name)
    out = np.empty((rudder.size + 1, 6))
    assert bare_run(coefficients(vessel), x0, 0.1, rudder, prop, out) == rudder.size
    lf, _ = simulator_run(vessel, x0, rudder, prop)
    for j, name in enumerate(STATES):
        ref = lf[name]
        if name == "theta":  # both wrap to [0, 2 pi): compare on the circle
            err = np.abs(np.angle(np.exp(1j * (out[:, j] - ref))))
            assert err.max() <= 1e-9, (name, err.max())
        else:
            err = np.abs(out[:, j] - ref).max() / np.abs(ref).max()
            assert err <= 1e-9, (name, err)
    # the manoeuvre did what it is meant to exercise
    if kind == "astern":
        assert lf["propeller"].min() < 0.0 and lf["u"].min() < -0.1  # the third quadrant: astern, going astern
    else:
        assert abs(lf["r"]).max() > 1e-3
