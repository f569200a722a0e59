"""Write the built-in demo_port study's channel (approach.gpkg) and tidal current field (flow.nc).

    python scripts/make_demo_port.py [folder]   (default: src/shipsim/data/studies/demo_port)

How they are made: shipsim.studies.demo_port (its docstring states the formulas).
"""

from __future__ import annotations

import sys
from pathlib import Path

from shipsim.studies.demo_port import build

if __name__ == "__main__":
    default = Path(__file__).resolve().parents[1] / "src/shipsim/data/studies/demo_port"
    folder = Path(sys.argv[1]) if len(sys.argv) > 1 else default
    for p in build(folder):
        print(p)
