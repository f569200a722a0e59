"""The blocks one scenario runs (simulator and GNC), built as the in-process loop builds them.

The node graph must reproduce ``shipsim run``, so the nodes take their blocks from here, and this module takes
them from :mod:`shipsim.run` when it offers a builder (``build_blocks``); otherwise it builds them the same way
from the scenario (vessel-derived parameters, the autopilot overrides, the seed).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from shipsim.scenario import Scenario


@dataclass
class Blocks:
    """The blocks of one run."""

    simulator: Any
    sensor: Any
    filter: Any
    guidance: Any
    yaw: Any
    surge: Any
    allocation: Any
    vessel: Any
    waypoints: Any


def build_blocks(scenario: Scenario, seed: int | None = None) -> Blocks:
    """Vessel, environment, simulator and the six GNC blocks of ``scenario`` (seed: the scenario's by default)."""
    import importlib

    try:
        builder = getattr(importlib.import_module("shipsim.run"), "build_blocks", None)
    except ImportError:
        builder = None
    if builder is not None:
        b = builder(scenario, seed)
        return Blocks(**{k: getattr(b, k) for k in Blocks.__dataclass_fields__})
    return _own_blocks(scenario, scenario.seed if seed is None else int(seed))


def _own_blocks(sc: Scenario, seed: int) -> Blocks:
    from shipsim import gnc
    from shipsim.environment import load_environment
    from shipsim.simulator import Simulator
    from shipsim.vessel import load_vessel

    vessel = load_vessel(sc.vessel)
    env = load_environment(sc.environment)
    ap = sc.autopilot
    sim = Simulator(vessel, env, dt=sc.dt, seed=seed, record=False)
    g_kw: dict[str, object] = {"R_w": sc.R_w, "R_w_final": sc.R_w_final}
    if ap.R_los is not None:
        g_kw["R_los"] = ap.R_los
    y_kw: dict[str, object] = {"dt": sc.dt}
    for src, dst in (("yaw_Kp", "Kp"), ("yaw_Kd", "Kd"), ("yaw_Ki", "Ki")):
        if getattr(ap, src) is not None:
            y_kw[dst] = getattr(ap, src)
    s_kw: dict[str, object] = {}
    if ap.surge_phi is not None:
        s_kw["phi"] = ap.surge_phi
    if ap.surge_F is not None:
        s_kw["F"] = ap.surge_F
    waypoints = sc.waypoint_array()
    return Blocks(
        simulator=sim,
        sensor=gnc.GpsImuSensor(gnc.SensorParams(enabled=sc.sensor_noise), seed=seed),
        filter=gnc.StateFilter(gnc.FilterParams(notch=ap.wave_filter, lowpass=ap.lowpass_filter, dt=sc.dt)),
        guidance=gnc.LosGuidance(waypoints, gnc.GuidanceParams.from_vessel(vessel, **g_kw)),
        yaw=gnc.YawController(gnc.YawParams.from_vessel(vessel, **y_kw)),
        surge=gnc.SurgeController(gnc.SurgeParams.from_vessel(vessel, **s_kw)),
        allocation=gnc.ThrustAllocation(gnc.AllocationParams.from_vessel(vessel)),
        vessel=vessel,
        waypoints=waypoints,
    )
