"""The one JSON cleaner (shipsim.jsonsafe): what the CLI prints and the web server sends is strict JSON.

Oracle: ``json.dumps(..., allow_nan=False)`` accepts the result, and the values are the Python ones expected.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from shipsim.jsonsafe import json_safe
from shipsim.status import RunStatus


def test_numpy_enums_and_non_finite_numbers_nested():
    value = {
        "status": RunStatus.TIME_LIMIT, "n": np.int64(7), "x": np.float32(0.5), "ok": np.bool_(True),
        "bad": [math.nan, np.float64(np.inf), -math.inf], 3: ({"deep": (np.nan, 1)},), "none": None,
        "path": Path("a/b"), "flag": False, "name": "case03",
    }
    out = json_safe(value)
    assert out == {
        "status": "time_limit", "n": 7, "x": 0.5, "ok": True, "bad": [None, None, None],
        "3": [{"deep": [None, 1]}], "none": None, "path": "a/b", "flag": False, "name": "case03",
    }
    assert type(out["n"]) is int and type(out["ok"]) is bool and type(out["x"]) is float
    json.dumps(out, allow_nan=False)
