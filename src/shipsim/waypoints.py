"""Waypoint tables: the float64[n, 3] array (x east m, y north m, desired surge m/s) that guidance and metrics share.

Row 0 is the start point; every leg (row i-1 -> row i) must have a length > 0 m.
"""

from __future__ import annotations

import math

import numpy as np

from shipsim.errors import ConfigError


def check_waypoints(waypoints: object) -> np.ndarray:
    """Validate and copy a waypoint table: float64[n, 3] (x east m, y north m, desired surge m/s), n >= 2.

    Row 0 is the start point; each leg must have a length > 0 m.
    """
    wp = np.array(waypoints, dtype=np.float64)
    if wp.ndim != 2 or wp.shape[1] != 3 or wp.shape[0] < 2:
        raise ConfigError(
            f"waypoints: expected an array of shape (n, 3) with n >= 2 (start point first), got shape {wp.shape}"
        )
    if not np.all(np.isfinite(wp)):
        raise ConfigError("waypoints: every x, y and speed must be finite")
    for i in range(1, wp.shape[0]):
        if math.hypot(wp[i, 0] - wp[i - 1, 0], wp[i, 1] - wp[i - 1, 1]) < 1e-6:
            raise ConfigError(f"waypoints[{i}] repeats waypoints[{i - 1}]: legs must have a length > 0 m")
    return np.ascontiguousarray(wp)


__all__ = ["check_waypoints"]
