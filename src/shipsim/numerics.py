"""Shared compiled numerics of the hot loop: sin and cos together, clipping, a small-angle rotation.

Used by the vessel model, the waves and the integrator alike (no physics here).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numba
import numpy as np

_PIO2_HI = 1.5707963267341256  # pi/2 split for Cody-Waite range reduction (hi has 33 significant bits)
_PIO2_LO = 6.077100506506192e-11
_TWO_OVER_PI = 0.6366197723675814


@numba.njit(cache=True, inline="always")
def sincos(p: float) -> tuple[float, float]:
    """(sin p, cos p) by Cody-Waite reduction to [-pi/4, pi/4] and Taylor polynomials (abs. error < 1e-11).

    About three times cheaper than two libm calls, which matters in the per-step wave sum; accurate for
    |p| < 1e7 rad (a 0.1 s step record of several days).
    """
    q = math.floor(p * _TWO_OVER_PI + 0.5)
    r = (p - q * _PIO2_HI) - q * _PIO2_LO
    r2 = r * r
    s = r * (1.0 + r2 * (-1.0 / 6.0 + r2 * (1.0 / 120.0 + r2 * (-1.0 / 5040.0 + r2 * (
        1.0 / 362880.0 + r2 * (-1.0 / 39916800.0))))))
    c = 1.0 + r2 * (-0.5 + r2 * (1.0 / 24.0 + r2 * (-1.0 / 720.0 + r2 * (1.0 / 40320.0 + r2 * (
        -1.0 / 3628800.0 + r2 * (1.0 / 479001600.0))))))
    # quadrant without branches (so loops that call this can be vectorised):
    # q mod 4 = 0: (s, c); 1: (c, -s); 2: (-s, -c); 3: (-c, s)
    qi = np.int64(q)
    odd = qi & 1
    sign_s = 1.0 - 2.0 * ((qi >> 1) & 1)
    sign_c = 1.0 - 2.0 * (((qi + 1) >> 1) & 1)
    return sign_s * (c if odd else s), sign_c * (s if odd else c)


@numba.njit(cache=True, inline="always")
def clip(a: float, lo: float, hi: float) -> float:
    """``a`` limited to [lo, hi]."""
    return lo if a < lo else (hi if a > hi else a)


@numba.njit(cache=True, inline="always")
def rotate(c0: float, s0: float, d: float) -> tuple[float, float]:
    """(cos, sin) of theta0 + d from those of theta0: Taylor for |d| <= 0.05 rad (error < 2e-13), else exact.

    Keeps the stage headings of RK4 off the transcendental critical path (|d| = |r| dt/2 is about 1e-3).
    """
    if abs(d) > 0.05:
        sd, cd = sincos(d)
    else:
        d2 = d * d
        cd = 1.0 - d2 * (0.5 - d2 * (1.0 / 24.0 - d2 / 720.0))
        sd = d * (1.0 - d2 * (1.0 / 6.0 - d2 * (1.0 / 120.0 - d2 / 5040.0)))
    return c0 * cd - s0 * sd, s0 * cd + c0 * sd


def entry_point(kernel: Any, *args: Any) -> Callable[..., Any]:
    """``kernel``'s compiled entry point for the numba types of ``args`` (compiled, or loaded from the on-disk
    cache, on first use).

    Calling it skips the dispatcher's typing of every argument at every call, which costs about 8 us for a
    NamedTuple of 80 floats (a vessel's record), more than a step's arithmetic.  The Python-facing ``step``
    methods keep one per object; call it only with arguments of the same types as ``args``.
    """
    return kernel.compile(tuple(numba.typeof(a) for a in args))  # type: ignore[no-any-return]


class FastCall:
    """A kernel called from Python through :func:`entry_point`, bound to the types of its first call's arguments.

    ``FastCall(yaw_step)(p, s, theta, r, theta_d)``: what a block's Python ``step`` uses, so a call costs about
    what the kernel's arithmetic does.  Later calls must pass arguments of the same types.
    """

    def __init__(self, kernel: Any) -> None:
        self.kernel = kernel
        self._fn: Callable[..., Any] | None = None

    def __reduce__(self) -> tuple[type[FastCall], tuple[Any]]:
        """Pickle the kernel only (the entry point is bound again on the first call after unpickling)."""
        return FastCall, (self.kernel,)

    def __call__(self, *args: Any) -> Any:
        if self._fn is None:
            self._fn = entry_point(self.kernel, *args)
        return self._fn(*args)
