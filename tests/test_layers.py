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


# The layers of docs/architecture.md, bottom first: a unit (a top-level module or a sub-package of shipsim) may
# import only units of lower layers; the foundation's modules may import one another (none of them imports
# anything above it).
LAYERS: tuple[frozenset[str], ...] = (
    frozenset({"errors", "conventions", "numerics", "models", "status", "signals", "jsonsafe", "resources", "state",
               "waypoints"}),
    frozenset({"vessel", "environment", "gnc", "metrics", "interfaces", "plots"}),
    frozenset({"simulator", "scenario"}),
    frozenset({"maneuvers", "pydyna", "results", "identification", "steady"}),
    frozenset({"run", "record", "generated"}),
    frozenset({"studies"}),
    frozenset({"ros", "web"}),
    frozenset({"cli"}),
)


def _unit(module: str) -> str:
    """``shipsim.vessel.mmg`` -> ``vessel``; ``shipsim.run`` -> ``run``."""
    return module.split(".")[1]


def _imported(path, package: str) -> set[str]:
    """Every shipsim module a source file imports (``from shipsim import plots`` counts as shipsim.plots), also
    inside functions."""
    import ast

    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            if node.module == "shipsim":
                out.update(f"shipsim.{a.name}" for a in node.names)
            elif node.module.startswith("shipsim."):
                out.add(node.module)
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name.startswith("shipsim."))
        elif isinstance(node, ast.ImportFrom) and node.level:
            raise AssertionError(f"{path}: relative import in {package}; shipsim uses absolute imports")
    return out


def test_imports_flow_one_way():
    """Oracle: the import statements of every source file, against the layer table above."""
    from pathlib import Path

    import shipsim

    root = Path(shipsim.__file__).parent
    layer = {u: i for i, units in enumerate(LAYERS) for u in units}
    units_found = set()
    wrong = []
    for path in sorted(root.rglob("*.py")):
        rel = path.relative_to(root)
        if rel.name == "__init__.py" and len(rel.parts) == 1:
            continue  # shipsim/__init__.py itself (the numba cache folder; it imports no shipsim module)
        here = rel.parts[0].removesuffix(".py")
        units_found.add(here)
        assert here in layer, f"{rel}: unit {here!r} is in no layer of the table (add it, and to the docs)"
        for target in _imported(path, here):
            there = _unit(target)
            if there == here:
                continue
            if layer[there] > layer[here] or (layer[there] == layer[here] and layer[here] > 0):
                wrong.append(f"{rel} imports {target} (layer {layer[there]} from layer {layer[here]})")
    assert not wrong, "imports that flow upward or sideways:\n" + "\n".join(wrong)
    assert units_found == set(layer), f"units in the table but not in the package: {set(layer) - units_found}"
