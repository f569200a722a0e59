"""Recording: rosbag2 bags (MCAP or sqlite3) of a run or of the live node graph, and their CSV export.

Only :mod:`shipsim.interfaces` (definitions, hashes, flat codecs, topic maps) is used to write a bag, so this
package never loads the DDS binding.
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable
from typing import TYPE_CHECKING

from shipsim.errors import InputError
from shipsim.interfaces.cdr import flat_codec
from shipsim.interfaces.topics import DATA_TOPICS, TOPIC_TYPES, field_columns
from shipsim.record.bag import BagSummary, BagWriter, Distro, Storage, bag_info, export_csv, read_messages

if TYPE_CHECKING:
    import pandas as pd

    from shipsim.results import RunResult
    from shipsim.scenario import Scenario

__all__ = ["RUN_TOPICS", "BagSummary", "BagWriter", "Distro", "Storage", "bag_info", "export_csv", "read_messages",
           "write_bag", "write_timeseries_bag"]

RUN_TOPICS: tuple[str, ...] = DATA_TOPICS
"""The topics a run's bag can hold (the node graph's per-step topics)."""


def write_bag(result: RunResult, path: str | os.PathLike[str], topics: Iterable[str] | None = None,
              storage: str = "mcap", distro: str = "jazzy") -> BagSummary:
    """Write a run's time series as the node graph would have published it: a rosbag2 bag at ``path``.

    Topics default to all of :data:`RUN_TOPICS`; message time stamps are the simulation time (ns from 0).
    """
    return write_timeseries_bag(result.timeseries, result.scenario, path, topics, storage=storage, distro=distro)


def write_timeseries_bag(timeseries: pd.DataFrame, scenario: Scenario, path: str | os.PathLike[str],
                         topics: Iterable[str] | None = None, storage: str = "mcap",
                         distro: str = "jazzy") -> BagSummary:
    """:func:`write_bag` of a time series (columns of :data:`shipsim.signals.COLUMNS`) that ``scenario`` ran.

    Each message's values are the row's columns its fields carry (:func:`~shipsim.interfaces.topics.field_columns`);
    a Control message's ``distance_waypoints`` is the length (m) of the leg that ends at the row's waypoint.  A
    message with a NaN value (a column the run did not fill) is not written.
    """
    chosen = [t if t.startswith("/") else "/" + t for t in (topics or RUN_TOPICS)]
    unknown = [t for t in chosen if t not in RUN_TOPICS]
    if unknown:
        raise InputError(f"unknown bag topic(s) {unknown}; allowed: {', '.join(RUN_TOPICS)}")
    ts = timeseries
    wps = scenario.waypoint_array()
    with BagWriter(path, storage=storage, distro=distro) as bag:
        for t in chosen:
            bag.add_topic(t, TOPIC_TYPES[t])
        cols = {c: ts[c].to_numpy(dtype=float) for c in ts.columns}
        codecs = {t: flat_codec(TOPIC_TYPES[t]) for t in chosen}
        fields = {t: field_columns(t) for t in chosen}
        for i in range(len(ts)):
            time = float(cols["time"][i])
            t_ns = round(time * 1e9)
            wp = int(cols["waypoint"][i]) if "waypoint" in cols else 1
            j = min(max(wp, 1), len(wps) - 1)
            leg = math.hypot(wps[j][0] - wps[j - 1][0], wps[j][1] - wps[j - 1][1])
            for t in chosen:
                values = tuple(leg if c is None else wp if c == "waypoint" else float(cols[c][i]) for c in fields[t])
                if any(isinstance(v, float) and math.isnan(v) for v in values):
                    continue
                bag.write(t, t_ns, codecs[t].pack(values))
    return bag_info(path)
