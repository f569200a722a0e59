"""Shared helpers of the GNC blocks' Python shells: input checks."""

from __future__ import annotations

import math

from shipsim.errors import InputError


def check_finite(name: str, *values: float) -> None:
    """Raise InputError naming ``name`` if any value is not finite."""
    for v in values:
        if not math.isfinite(v):
            raise InputError(f"{name}: inputs must be finite, got {values}")
