"""Processes as the kernel lists them (Linux ``/proc``), for the tests that kill studies: which are left."""

from __future__ import annotations

from pathlib import Path


def session_members(sid: int) -> list[int]:
    """Pids of live (not zombie) processes of session ``sid``: a study process, its pool or its Dask cluster (a
    process started with ``start_new_session=True`` leads a session of its own, and its children stay in it)."""
    out = []
    for proc in Path("/proc").iterdir():
        if not proc.name.isdigit():
            continue
        try:
            fields = (proc / "stat").read_text().rsplit(")", 1)[1].split()
        except (OSError, IndexError):
            continue
        if fields[0] != "Z" and int(fields[3]) == sid:  # state, ppid, pgrp, session
            out.append(int(proc.name))
    return out
