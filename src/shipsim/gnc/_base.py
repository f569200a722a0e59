"""Shared helpers of the GNC blocks: the params base model and array checks."""

from __future__ import annotations

import math

import numpy as np
from pydantic import BaseModel, ConfigDict

from shipsim.errors import ConfigError, InputError


class GncParams(BaseModel):
    """Base of every GNC parameter model: frozen, unknown keys rejected, SI units and radians."""

    model_config = ConfigDict(extra="forbid", frozen=True)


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


def check_finite(name: str, *values: float) -> None:
    """Raise InputError naming ``name`` if any value is not finite."""
    for v in values:
        if not math.isfinite(v):
            raise InputError(f"{name}: inputs must be finite, got {values}")
