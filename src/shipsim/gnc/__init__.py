"""The monograph's GNC stack as blocks: guidance (waypoints + LOS), navigation (sensors + filters) and control
(yaw PID, surge sliding mode, thrust allocation).  Each block is a Python class with ``reset``/``step`` and
no I/O, built from a validated params model whose defaults are the monograph's; its math is one
``@numba.njit(cache=True)`` kernel that takes ``params`` and ``state`` float64 arrays (exposed on the object
as ``params_array`` and ``state_array``) plus floats/arrays, so a compiled closed loop can call the same kernel.

Order of the blocks in one 0.1 s step (the fast loop and the node graph run the same order)::

    1. observe     true state (x, y, theta, u, v, r) from the simulator, interface frame
    2. sensor      navigation.sensor_step(params, state, true6, z6, sensed6)      z6 = rng.standard_normal(6)
    3. filter      navigation.filter_step(params, state, sensed6, filtered6)
    4. guidance    guidance.guidance_step(params, state, waypoints, x, y, theta, u, v, gout)   (filtered)
                   -> theta_d = gout[GO_THETA_D], u_d = gout[GO_U_D], waypoint index, leg length and angle
    5. yaw         control.yaw_step(params, state, theta_f, r_f, theta_d) -> delta (rad, + turns to port)
    6. surge       control.surge_step(params, state, u_f, v_f, theta_f, u_d, idx, leg_length, leg_angle) -> tau (N)
    7. allocation  control.allocation_step(params, state, tau, u_f) -> n (rev/s)
    8. simulator   step the ship with (delta, n) for dt
    (metrics)      metrics.metric_step(params, waypoints, hull, x, y, theta, idx, mout) -> cte, width error

The monograph's asynchronous graph (chapter 2.2) publishes each controller's previous command when a new
filtered state arrives and then computes the next one, i.e. the actuators see commands one step late; a loop
that wants that delay holds (delta, n) for one step.  See docs/gnc.md.

Steps 2-7 as one kernel: :func:`shipsim.gnc.autopilot.autopilot_step`, owned by :class:`Autopilot`.
"""

from shipsim.gnc.autopilot import Autopilot, AutopilotOutput, autopilot_step
from shipsim.gnc.control import (
    AllocationParams,
    SurgeController,
    SurgeParams,
    ThrustAllocation,
    YawController,
    YawParams,
    allocation_step,
    surge_step,
    yaw_step,
)
from shipsim.gnc.guidance import GuidanceOutput, GuidanceParams, LosGuidance, guidance_step
from shipsim.gnc.navigation import (
    FilterParams,
    GpsImuSensor,
    SensorParams,
    StateFilter,
    filter_step,
    sensor_step,
)

__all__ = [
    "AllocationParams",
    "Autopilot",
    "AutopilotOutput",
    "FilterParams",
    "GpsImuSensor",
    "GuidanceOutput",
    "GuidanceParams",
    "LosGuidance",
    "SensorParams",
    "StateFilter",
    "SurgeController",
    "SurgeParams",
    "ThrustAllocation",
    "YawController",
    "YawParams",
    "allocation_step",
    "autopilot_step",
    "filter_step",
    "guidance_step",
    "sensor_step",
    "surge_step",
    "yaw_step",
]
