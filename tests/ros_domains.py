"""DDS domains of their own for the ROS tests: each test process claims free domains with exclusive lock files,
so two test runs at the same time on this host (sessions share the machine) never share a domain.

(A domain picked from the process id modulo a range collides when two runs' ids are congruent; a collision makes
two simulator nodes answer the same ``init_simul``.)  Locks are released when the process exits.
"""

from __future__ import annotations

import fcntl
import os
import tempfile
from typing import IO

_HELD: list[IO[str]] = []


def _lock(domain: int) -> IO[str] | None:
    fh = open(os.path.join(tempfile.gettempdir(), f"shipsim-test-dds-domain-{domain}.lock"), "w")  # noqa: SIM115
    try:
        fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        fh.close()
        return None
    return fh


def claim(lo: int, hi: int, count: int = 1) -> int:
    """The first domain d in [lo, hi] such that d .. d + count - 1 are free; they stay claimed by this process."""
    for d in range(lo, hi - count + 2):
        got = []
        for k in range(count):
            fh = _lock(d + k)
            if fh is None:
                break
            got.append(fh)
        if len(got) == count:
            _HELD.extend(got)
            return d
        for fh in got:
            fh.close()
    raise RuntimeError(f"no {count} free DDS test domain(s) in [{lo}, {hi}]: too many test runs at once?")
