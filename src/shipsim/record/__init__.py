"""Recording: rosbag2 bags (MCAP or sqlite3) of a run or of the live node graph, and their CSV export."""

from __future__ import annotations

import math
import os
from collections.abc import Iterable
from typing import TYPE_CHECKING

from shipsim.errors import InputError
from shipsim.record.bag import BagSummary, BagWriter, Distro, Storage, bag_info, export_csv, read_messages
from shipsim.ros import convert, rostypes

if TYPE_CHECKING:
    from shipsim.results import RunResult

__all__ = ["BagSummary", "BagWriter", "Distro", "Storage", "bag_info", "export_csv", "read_messages", "write_bag"]

_STATE_COLS = {
    "/state": ("x", "y", "theta", "u", "v", "r"),
    "/simulated_state": ("x_s", "y_s", "theta_s", "u_s", "v_s", "r_s"),
    "/filtered_state": ("x_f", "y_f", "theta_f", "u_f", "v_f", "r_f"),
}
_FLOAT_COLS = {"/rudder_angle": "rudder_cmd", "/propeller_thrust": "thrust_cmd", "/propeller_rotation": "propeller_cmd"}
_CONTROL_COLS = {"/desired_yaw_angle": "theta_d", "/desired_surge_velocity": "u_d"}
RUN_TOPICS: tuple[str, ...] = (*_STATE_COLS, *_CONTROL_COLS, *_FLOAT_COLS)
"""The topics a run's bag can hold (the node graph's per-step topics)."""


def write_bag(result: RunResult, path: str | os.PathLike[str], topics: Iterable[str] | None = None,
              storage: str = "mcap", distro: str = "jazzy") -> BagSummary:
    """Write a run's time series as the node graph would have published it: a rosbag2 bag at ``path``.

    Topics default to all of :data:`RUN_TOPICS`; message time stamps are the simulation time (ns from 0).
    """
    chosen = [t if t.startswith("/") else "/" + t for t in (topics or RUN_TOPICS)]
    unknown = [t for t in chosen if t not in RUN_TOPICS]
    if unknown:
        raise InputError(f"unknown bag topic(s) {unknown}; allowed: {', '.join(RUN_TOPICS)}")
    ts = result.timeseries
    wps = result.scenario.waypoint_array()
    with BagWriter(path, storage=storage, distro=distro) as bag:
        for t in chosen:
            bag.add_topic(t, convert.TOPIC_TYPES[t])
        cols = {c: ts[c].to_numpy(dtype=float) for c in ts.columns}
        codecs = {t: rostypes.flat_codec(convert.TOPIC_TYPES[t]) for t in chosen}
        for i in range(len(ts)):
            time = float(cols["time"][i])
            t_ns = round(time * 1e9)
            wp = int(cols["waypoint"][i]) if "waypoint" in cols else 1
            j = min(max(wp, 1), len(wps) - 1)
            leg = math.hypot(wps[j][0] - wps[j - 1][0], wps[j][1] - wps[j - 1][1])
            for t in chosen:
                values: tuple[float | int, ...]
                if t in _STATE_COLS:
                    values = (*(float(cols[c][i]) for c in _STATE_COLS[t]), time)
                elif t in _CONTROL_COLS:
                    values = (float(cols[_CONTROL_COLS[t]][i]), leg, wp)
                else:
                    values = (float(cols[_FLOAT_COLS[t]][i]),)
                if any(isinstance(v, float) and math.isnan(v) for v in values):
                    continue
                bag.write(t, t_ns, codecs[t].pack(values))
    return bag_info(path)
