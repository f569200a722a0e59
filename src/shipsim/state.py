"""The ship state at the interface: names, the packed array layout used by the compiled kernels, units.

All quantities are in the interface frame of :mod:`shipsim.conventions`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# Index of each quantity in a packed state vector (float64[NSTATE]).
X = 0  #: east position, m
Y = 1  #: north position, m
THETA = 2  #: yaw from east counterclockwise, rad
U = 3  #: surge velocity, m/s
V = 4  #: sway velocity, positive to port, m/s
R = 5  #: yaw rate, positive counterclockwise, rad/s
RUDDER = 6  #: achieved rudder angle, rad (positive turns to port)
PROPELLER = 7  #: achieved propeller rotation, rev/s
NSTATE = 8

STATE_NAMES = ("x", "y", "theta", "u", "v", "r", "rudder", "propeller")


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
    time: float = 0.0
    """Simulation time, s."""
    rudder: float = 0.0
    """Achieved rudder angle, rad (positive turns the ship to port)."""
    propeller: float = 0.0
    """Achieved propeller rotation, rev/s."""

    def as_array(self) -> np.ndarray:
        """Packed float64[NSTATE] vector in the layout of the index constants (time excluded)."""
        return np.array(
            [self.x, self.y, self.theta, self.u, self.v, self.r, self.rudder, self.propeller], dtype=np.float64
        )

    @classmethod
    def from_array(cls, a: np.ndarray, time: float = 0.0) -> ShipState:
        """Build from a packed vector (see :data:`STATE_NAMES`)."""
        return cls(
            x=float(a[X]), y=float(a[Y]), theta=float(a[THETA]), u=float(a[U]), v=float(a[V]),
            r=float(a[R]), time=float(time), rudder=float(a[RUDDER]), propeller=float(a[PROPELLER]),
        )

    @property
    def speed(self) -> float:
        """Speed over ground through the water frame, sqrt(u^2 + v^2), m/s."""
        return float(np.hypot(self.u, self.v))
