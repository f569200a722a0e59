"""Imports flow one way: the pure interface package under everything, recording without DDS.

Oracle: ``sys.modules`` of a fresh interpreter after the import (a subprocess, so nothing this test process
imported before counts).
"""

from __future__ import annotations

import json
import subprocess
import sys


def _modules_after(code: str) -> set[str]:
    """The modules loaded in a fresh interpreter after running ``code``."""
    out = subprocess.run([sys.executable, "-c", f"{code}\nimport sys, json; print(json.dumps(sorted(sys.modules)))"],
                         capture_output=True, text=True, check=True, timeout=120)
    return set(json.loads(out.stdout.strip().splitlines()[-1]))


def test_recording_a_bag_does_not_load_the_dds_binding(tmp_path):
    code = (
        "import numpy as np, pandas as pd\n"
        "import shipsim.record\n"
        "from shipsim.scenario import case_scenario\n"
        "from shipsim.signals import COLUMNS\n"
        "ts = pd.DataFrame({c: np.zeros(3) for c in COLUMNS})\n"
        "ts['time'] = [0.0, 0.1, 0.2]\n"
        "ts['waypoint'] = 1\n"
        f"shipsim.record.write_timeseries_bag(ts, case_scenario(3), {str(tmp_path / 'bag')!r})\n"
    )
    mods = _modules_after(code)
    assert "shipsim.record" in mods and (tmp_path / "bag" / "metadata.yaml").is_file()
    assert "cyclonedds" not in mods
    assert not {m for m in mods if m.startswith("shipsim.ros")}


def test_the_interfaces_package_imports_nothing_above_it():
    code = "import shipsim.interfaces.topics, shipsim.interfaces.hashes, shipsim.interfaces.cdr\n"
    mods = _modules_after(code)
    ours = {m for m in mods if m == "shipsim" or m.startswith("shipsim.")}
    allowed = {"shipsim", "shipsim.errors", "shipsim.signals", "shipsim.interfaces"}
    assert {m for m in ours if m not in allowed and not m.startswith("shipsim.interfaces.")} == set()
    assert "cyclonedds" not in mods and "rosbags" not in mods
