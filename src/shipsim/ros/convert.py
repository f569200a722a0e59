"""Conversions between shipsim values (SI, radians, interface frame) and the ROS messages of the graph."""

from __future__ import annotations

from typing import Any

from shipsim.ros import rostypes

STATE = "path_following_interfaces/msg/State"
CONTROL = "path_following_interfaces/msg/Control"
WAYPOINTS = "path_following_interfaces/msg/Waypoints"
INIT_VALUES = "path_following_interfaces/srv/InitValues"
FLOAT32 = "std_msgs/msg/Float32"
BOOL = "std_msgs/msg/Bool"

TOPIC_TYPES: dict[str, str] = {
    "/state": STATE,
    "/simulated_state": STATE,
    "/filtered_state": STATE,
    "/desired_yaw_angle": CONTROL,
    "/desired_surge_velocity": CONTROL,
    "/rudder_angle": FLOAT32,
    "/propeller_thrust": FLOAT32,
    "/propeller_rotation": FLOAT32,
    "/waypoints": WAYPOINTS,
    "/end": BOOL,
    "/shutdown": BOOL,
}
"""The topics of the monograph's graph (appendix E) and their ROS types."""


def state_msg(x: float, y: float, theta: float, u: float, v: float, r: float, time: float,
              precise: bool = False) -> Any:
    """A State message (m, rad, m/s, rad/s, s)."""
    f = rostypes.factory(precise)
    pos = f.msg("path_following_interfaces/msg/Position")(x=float(x), y=float(y), theta=float(theta))
    vel = f.msg("path_following_interfaces/msg/Velocity")(u=float(u), v=float(v), r=float(r))
    return f.msg(STATE)(position=pos, velocity=vel, time=float(time))


def state_tuple(m: Any) -> tuple[float, float, float, float, float, float, float]:
    """A State message -> (x, y, theta, u, v, r, time)."""
    p, v = m.position, m.velocity
    return (p.x, p.y, p.theta, v.u, v.v, v.r, m.time)


def control_msg(desired: float, distance: float, waypoint: int, precise: bool = False) -> Any:
    """A Control message: set point (rad or m/s), leg length (m), index of the next waypoint."""
    return rostypes.factory(precise).msg(CONTROL)(
        desired_value=float(desired), distance_waypoints=float(distance), current_waypoint=int(waypoint))


def float32_msg(value: float, precise: bool = False) -> Any:
    """A std_msgs/Float32 (its float64 twin when ``precise``)."""
    return rostypes.factory(precise).msg(FLOAT32)(data=float(value))


def bool_msg(value: bool = True) -> Any:
    """A std_msgs/Bool."""
    return rostypes.msg_type(BOOL)(data=bool(value))
