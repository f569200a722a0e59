"""shipsim: an open ship manoeuvring simulator with a GNC autopilot, ROS 2-compatible nodes and a web API.

Frames, signs and units are defined once in :mod:`shipsim.conventions` (see docs/conventions.md).
"""

from __future__ import annotations

import hashlib
import os
import sys
from pathlib import Path

__version__ = "0.1.0"


def _numba_cache_dir() -> None:
    """Point numba's on-disk cache at a folder keyed by a hash of shipsim's sources.

    numba checks only the timestamp of the file that holds a cached function, not of the kernels it calls from
    other files; keying the folder by the whole package makes any source change start a fresh cache, so a
    stale compiled kernel can never run.  An explicit ``NUMBA_CACHE_DIR`` wins.
    """
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    digest = hashlib.sha1()
    for path in sorted(Path(__file__).parent.rglob("*.py")):
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    root = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "shipsim" / "numba"
    folder = str(root / digest.hexdigest()[:16])
    os.environ["NUMBA_CACHE_DIR"] = folder
    if "numba" in sys.modules:  # imported before us: numba reads the setting when each kernel is decorated
        sys.modules["numba"].config.CACHE_DIR = folder


_numba_cache_dir()
