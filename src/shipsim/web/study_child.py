"""The process that runs one channel study for the web server: ``python -m shipsim.web.study_child``.

The server (:mod:`shipsim.web.study_runner`) starts it in a session of its own and writes the job to its stdin as
one JSON object: ``{"study": {...the validated study...}, "folder": "/abs/path", "workers": 2, "parent_pid": 123}``.
It runs :func:`shipsim.studies.execute.run_study` into the folder (each run stored as it ends, then the summary,
tables, figures and ``report.html``), writes :data:`GEOMETRY_FILE` (the map of the study,
:func:`shipsim.studies.report.geometry`, coordinates rounded to the centimetre), and prints its result as the
last line on stdout: ``{"status": "finished", "completed": n, "failed": k}`` or
``{"status": "error", "error": "..."}``.  It exits on its own when the server process goes away (so a crashed
server leaves no study computing); its pool workers do the same when it goes.

It imports only the study code (not the web application), so that it starts quickly.
"""

from __future__ import annotations

import json
import os
import sys
import threading
import time
import traceback
from pathlib import Path
from typing import Any

GEOMETRY_FILE = "geometry.json"
"""The map of a finished study in its folder (``GET /studies/{id}/geometry``)."""

LOG_FILE = "job.log"
"""The study process's stderr, in the study folder."""

_PARENT_POLL_S = 0.5


def rounded(value: Any, digits: int = 2) -> Any:
    """``value`` with every float rounded to ``digits`` decimals (lists and dicts copied through)."""
    if isinstance(value, float):
        return round(value, digits)
    if isinstance(value, list):
        return [rounded(v, digits) for v in value]
    if isinstance(value, dict):
        return {k: rounded(v, digits) for k, v in value.items()}
    return value


def _watch_parent(parent_pid: int) -> None:
    """End this process once the server (``parent_pid``) is no longer its parent."""
    while True:
        time.sleep(_PARENT_POLL_S)
        if os.getppid() != parent_pid:
            os._exit(1)


def run_job(job: dict[str, Any]) -> dict[str, Any]:
    """Run the study of ``job`` into its folder; the result object (see the module docstring)."""
    from shipsim.studies.config import Study
    from shipsim.studies.execute import run_study
    from shipsim.studies.report import geometry
    from shipsim.studies.store import write_atomic

    folder = Path(job["folder"])
    study = Study.model_validate(job["study"])
    summary = run_study(study, workers=int(job["workers"]), out=folder, progress=False)
    write_atomic(folder / GEOMETRY_FILE, json.dumps(rounded(geometry(summary))))
    return {"status": "finished", "completed": len(summary.outcomes), "failed": len(summary.failed)}


def main() -> int:
    """Read the job from stdin, run it, print the result line; 0 when the study finished."""
    try:
        job = json.loads(sys.stdin.read())
        threading.Thread(target=_watch_parent, args=(int(job["parent_pid"]),), name="server-watch",
                         daemon=True).start()
        result = run_job(job)
    except Exception as exc:
        traceback.print_exc()
        result = {"status": "error", "error": f"{type(exc).__name__}: {exc}"}
    print(json.dumps(result), flush=True)
    return 0 if result["status"] == "finished" else 1


if __name__ == "__main__":
    sys.exit(main())
