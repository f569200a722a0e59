"""Compare the speed of two shipsim source trees (for example before and after a refactoring), as ratios to the
scalar baseline measured in the same process (benchmarks/baseline.py): the machines here change speed from day
to day, so only a ratio measured in one run says whether a change made the code slower.

Each repeat runs, for each tree in turn, ``benchmarks/simulator.py`` and ``benchmarks/closed_loop.py`` of THIS
tree's benchmarks folder with the other tree's ``src`` on ``PYTHONPATH`` (both trees need the same kernel API for
that; for an older tree, give ``--old-benchmarks`` its own benchmarks folder), and prints the medians.

    git worktree add ../old 74ef5b9 && .venv/bin/python benchmarks/compare_trees.py --old ../old --repeats 3
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent

CODE = r'''
import contextlib, io, json, runpy, sys
sys.path.insert(0, sys.argv[1])
from baseline import scalar_baseline
script, args = sys.argv[2], sys.argv[3:]
b0 = scalar_baseline()
buf = io.StringIO()
sys.argv = [script, *args]
with contextlib.redirect_stdout(buf):
    runpy.run_path(script, run_name="__main__")
b1 = scalar_baseline()
print(json.dumps({"result": json.loads(buf.getvalue().strip().splitlines()[-1]), "baseline": (b0 + b1) / 2}))
'''


def measure(src: Path, bench: Path, script: str, *args: str) -> dict[str, float]:
    env = {"PATH": "/usr/bin:/bin", "HOME": str(Path.home()), "PYTHONPATH": str(src), "MPLBACKEND": "Agg"}
    out = subprocess.run([sys.executable, "-c", CODE, str(HERE), str(bench / script), *args], capture_output=True,
                         text=True, env=env, check=True)
    doc = json.loads(out.stdout.strip().splitlines()[-1])
    return {k: v / doc["baseline"] for k, v in doc["result"].items()
            if k in ("steps_per_s", "python_step_per_s", "loop_steps_per_s")}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--old", type=Path, required=True, help="the other tree (its src/ is used)")
    ap.add_argument("--old-benchmarks", type=Path, default=None, help="benchmarks folder for the old tree")
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    trees = {"old": (a.old / "src", a.old_benchmarks or a.old / "benchmarks"), "new": (HERE.parent / "src", HERE)}
    rows: dict[tuple[str, str], list[float]] = {}
    for _ in range(a.repeats):
        for name, (src, bench) in trees.items():
            sim = measure(src, bench, "simulator.py")
            loop = measure(src, bench, "closed_loop.py", "--repeats", "10")
            for key, val in (("simulator", sim["steps_per_s"]), ("simulator_python_step", sim["python_step_per_s"]),
                             ("closed_loop", loop["steps_per_s"]), ("closed_loop_alone", loop["loop_steps_per_s"])):
                rows.setdefault((key, name), []).append(val)
    result = {}
    for key in ("simulator", "simulator_python_step", "closed_loop", "closed_loop_alone"):
        old, new = statistics.median(rows[(key, "old")]), statistics.median(rows[(key, "new")])
        result[key] = round(new / old, 3)
        print(f"{key:22s} old {old:.5f}  new {new:.5f}  (ratios to the baseline)  new/old {new / old:.3f}")
    print(json.dumps({"benchmark": "compare_trees", "repeats": a.repeats, "new_over_old": result}))


if __name__ == "__main__":
    main()
