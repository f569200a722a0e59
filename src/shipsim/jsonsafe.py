"""The one JSON cleaner: results, snapshots and records as strict JSON values (what the CLI prints and the web
server sends)."""

from __future__ import annotations

import math
from enum import Enum
from typing import Any

import numpy as np


def json_safe(value: Any) -> Any:
    """A JSON-safe copy of ``value``: dicts (keys as strings), lists and tuples (as lists) copied through;
    numpy scalars become Python numbers, enums their value, NaN and infinities None (strict JSON has none); any
    other object that is not a number becomes its ``str``."""
    if isinstance(value, Enum):
        return json_safe(value.value)
    if isinstance(value, dict):
        return {str(k): json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_safe(v) for v in value]
    if value is None or isinstance(value, bool | str):
        return value
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, bool | int):
        return value
    try:
        f = float(value)
    except (TypeError, ValueError):
        return str(value)
    return f if math.isfinite(f) else None


__all__ = ["json_safe"]
