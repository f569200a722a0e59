"""Runs that fail on purpose, for the executor tests (tests/test_study_execute.py).

Each is ``compute_run`` with a fault at one run index, bound with ``functools.partial`` so that it pickles by
reference into the pool's worker processes (which import this module from the tests folder on ``sys.path``).
A worker "dies" by sending itself SIGKILL, as the kernel's OOM killer or an operator would.
"""

from __future__ import annotations

import os
import signal
from pathlib import Path

from shipsim.studies.config import Study
from shipsim.studies.outcome import RunOutcome, compute_run


def _tried(log: str, index: int) -> None:
    """Append ``index`` and this process's pid to ``log`` (one line per try)."""
    with open(log, "a", encoding="utf-8") as f:
        f.write(f"{index} {os.getpid()}\n")


def die_once(marker: str, kill_index: int, study: Study, index: int) -> RunOutcome:
    """Run ``index``; the first time run ``kill_index`` starts (``marker`` does not exist yet), its worker dies."""
    if index == kill_index and not os.path.exists(marker):
        _tried(marker, index)
        os.kill(os.getpid(), signal.SIGKILL)
    return compute_run(study, index)


def die_after_storing(runs_dir: str, marker: str, kill_index: int, study: Study, index: int) -> RunOutcome:
    """Run ``index``; the first time run ``kill_index`` runs, it is computed and stored in ``runs_dir`` (as the
    pool worker would store it) and then its worker dies, before its result reaches the study's process."""
    outcome = compute_run(study, index)
    if index == kill_index and not os.path.exists(marker):
        outcome.write(runs_dir, "compact")
        _tried(marker, index)
        os.kill(os.getpid(), signal.SIGKILL)
    return outcome


def die_always(log: str, kill_index: int, study: Study, index: int) -> RunOutcome:
    """Run ``index``; the worker computing run ``kill_index`` always dies (each try logged in ``log``)."""
    if index == kill_index:
        _tried(log, index)
        os.kill(os.getpid(), signal.SIGKILL)
    return compute_run(study, index)


def raise_at(log: str, error_index: int, study: Study, index: int) -> RunOutcome:
    """Run ``index``; run ``error_index`` raises (each try logged in ``log``)."""
    if index == error_index:
        _tried(log, index)
        raise RuntimeError(f"run {index} cannot be computed (a test fault)")
    return compute_run(study, index)


def tries(log: str | Path) -> list[int]:
    """The run indices logged in ``log``, one per try (empty when it does not exist)."""
    p = Path(log)
    return [int(line.split()[0]) for line in p.read_text().splitlines()] if p.exists() else []
