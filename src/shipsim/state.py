"""The ship state at the interface: names, the record the compiled kernels use, units.

All quantities are in the interface frame of :mod:`shipsim.conventions`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

Record = Any
"""The type of a numpy structured record (one element of a structured array) as kernels take it: numba reads and
writes its fields as attributes (``s.theta``), which numpy's own ``np.void`` type does not declare."""

STATE_FIELDS: tuple[str, ...] = ("x", "y", "theta", "u", "v", "r", "rudder", "propeller")
"""The simulator's manoeuvring (low-frequency) state: x, y (m), theta (rad), u, v (m/s), r (rad/s), achieved
rudder (rad, positive turns to port) and propeller (rev/s)."""

STATE_DTYPE = np.dtype([(name, np.float64) for name in STATE_FIELDS])
"""The compiled kernels' record of a ship state (one float64 field per :data:`STATE_FIELDS` name)."""

MOTION_FIELDS: tuple[str, ...] = ("x", "y", "theta", "u", "v", "r")
"""The six motion values a sensor reports and a filter filters, in the order of a motion vector."""


class MotionIndex(NamedTuple):
    """Position of each value in a motion vector float64[6] (``vec[MOTION.theta]``), from :data:`MOTION_FIELDS`."""

    x: int
    y: int
    theta: int
    u: int
    v: int
    r: int


MOTION = MotionIndex(*range(len(MOTION_FIELDS)))
"""The positions of x, y, theta, u, v, r in a motion vector (numba reads them as constants)."""
assert MotionIndex._fields == MOTION_FIELDS
NMOTION = len(MOTION_FIELDS)
"""Length of a motion vector."""

MOTION_DTYPE = np.dtype([(name, np.float64) for name in MOTION_FIELDS])
"""A motion vector as a record (what :meth:`shipsim.simulator.Simulator.run` returns per step)."""


@dataclass(frozen=True, slots=True)
class ShipState:
    """A ship state at one instant (interface frame, SI units, radians)."""

    x: float = 0.0
    """East position, m."""
    y: float = 0.0
    """North position, m."""
    theta: float = 0.0
    """Yaw from east counterclockwise, rad."""
    u: float = 0.0
    """Surge velocity, m/s."""
    v: float = 0.0
    """Sway velocity, positive to port, m/s."""
    r: float = 0.0
    """Yaw rate, positive counterclockwise, rad/s."""
    rudder: float = 0.0
    """Achieved rudder angle, rad (positive turns the ship to port)."""
    propeller: float = 0.0
    """Achieved propeller rotation, rev/s."""
    time: float = 0.0
    """Simulation time, s."""

    def to_record(self) -> np.ndarray:
        """This state as a one-element array of :data:`STATE_DTYPE` (time excluded); ``[0]`` is the record."""
        rec = np.zeros(1, STATE_DTYPE)
        for name in STATE_FIELDS:
            rec[name] = getattr(self, name)
        return rec

    @classmethod
    def from_record(cls, rec: Record | np.ndarray, time: float = 0.0) -> ShipState:
        """Build from a :data:`STATE_DTYPE` record (or a one-element array of them)."""
        r = rec[0] if isinstance(rec, np.ndarray) else rec
        return cls(time=float(time), **{name: float(r[name]) for name in STATE_FIELDS})

    @classmethod
    def from_values(cls, values: tuple[float, ...], time: float) -> ShipState:
        """Build from the values of a :data:`STATE_DTYPE` record in field order (``record.tolist()``), fast."""
        return cls(*values, time)  # type: ignore[arg-type,call-arg]

    @property
    def speed(self) -> float:
        """Speed over ground through the water frame, sqrt(u^2 + v^2), m/s."""
        return float(np.hypot(self.u, self.v))

assert tuple(ShipState.__dataclass_fields__) == (*STATE_FIELDS, "time"), "ShipState is STATE_FIELDS, then time"
