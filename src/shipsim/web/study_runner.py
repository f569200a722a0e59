"""Channel studies inside the server: one at a time, each in a process of its own, the others queued.

A background thread takes the queued studies in order and runs each in a child process
(``python -m shipsim.web.study_child``, :mod:`shipsim.web.study_child`) in a session of its own, so that neither a
Ctrl-C meant for the server nor the study's own process pool reaches the other, and the study's statistics and
figures never hold the server's interpreter.  The child stores each run in ``<data_dir>/studies/<id>/`` as it
ends.  When the server stops, the running study's process group is ended and the study is marked
``interrupted``, queued ones too; what was stored stays.
"""

from __future__ import annotations

import contextlib
import json
import logging
import os
import signal
import subprocess
import sys
import threading
import uuid
from collections import deque
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from shipsim.status import RunStatus
from shipsim.web.runner import ServerBusyError
from shipsim.web.store import RunStore
from shipsim.web.study_child import LOG_FILE

log = logging.getLogger("shipsim.web")

STOP_GRACE_S = 10.0
"""How long a study process has to end after SIGTERM before it is killed."""


@dataclass
class StudyJob:
    """A study waiting or running: its id, the validated study (JSON) and its worker processes."""

    id: str
    study: dict[str, Any]
    workers: int
    folder: Path
    proc: subprocess.Popen[bytes] | None = None
    stop_requested: bool = False


def stored_runs(folder: Path) -> int:
    """Runs stored in a study folder so far (their JSON and time series are there)."""
    from shipsim.studies.store import StudyFolder

    return len(StudyFolder(folder).stored_indices())


class StudyManager:
    """Queues studies and runs them one at a time; persists their state through a :class:`RunStore`."""

    def __init__(self, store: RunStore, *, max_queued: int = 8) -> None:
        self.store = store
        self.max_queued = max_queued
        self._queue: deque[StudyJob] = deque()
        self._current: StudyJob | None = None
        self._cond = threading.Condition()
        self._closing = False
        self._thread: threading.Thread | None = None

    # ---- queries ---------------------------------------------------------------------------------
    def queue_position(self, study_id: str) -> int | None:
        """1 for the next study to run, ...; None when it is not queued here."""
        with self._cond:
            for i, job in enumerate(self._queue):
                if job.id == study_id:
                    return i + 1
        return None

    def running(self) -> str | None:
        """The id of the study running now."""
        with self._cond:
            return self._current.id if self._current is not None else None

    # ---- control ---------------------------------------------------------------------------------
    def submit(self, study: dict[str, Any], *, source: str, workers: int) -> str:
        """Queue a validated study (its JSON dump); returns its id at once.

        Raises :class:`~shipsim.web.runner.ServerBusyError` when ``max_queued`` studies already wait, or the
        server is stopping.
        """
        study_id = uuid.uuid4().hex[:12]
        job = StudyJob(id=study_id, study=study, workers=workers, folder=self.store.study_dir(study_id).resolve())
        with self._cond:
            if self._closing:
                raise ServerBusyError("the server is stopping: no new studies")
            waiting = len(self._queue)
            if waiting >= self.max_queued:
                raise ServerBusyError(
                    f"{waiting} studies are queued behind the running one (at most {self.max_queued}): wait")
            self.store.insert_study(study_id, name=str(study["name"]), source=source, runs=int(study["runs"]),
                                    workers=workers, study=study)
            self._queue.append(job)
            if self._thread is None:
                self._thread = threading.Thread(target=self._loop, name="studies", daemon=True)
                self._thread.start()
            self._cond.notify_all()
        return study_id

    def stop(self, study_id: str) -> bool:
        """End a queued or running study at the user's request (``POST /studies/{id}/stop``): a queued one leaves
        the queue, a running one's process group gets SIGTERM (SIGKILL after :data:`STOP_GRACE_S`); either ends
        ``stopped`` with its stored runs kept (``shipsim study --resume`` on its folder continues it, as an
        interrupted one).  False when it is neither queued nor running here."""
        with self._cond:
            queued = next((j for j in self._queue if j.id == study_id), None)
            if queued is not None:
                self._queue.remove(queued)
            current = self._current if self._current is not None and self._current.id == study_id else None
            if current is not None:
                current.stop_requested = True
        if queued is not None:
            self._end(queued, RunStatus.STOPPED, "stopped before it started (POST /studies/{id}/stop)")
            return True
        if current is None:
            return False
        self._signal(current, signal.SIGTERM)

        def _kill_late(job: StudyJob = current) -> None:
            proc = job.proc
            if proc is not None:
                with contextlib.suppress(subprocess.TimeoutExpired):
                    proc.wait(STOP_GRACE_S)
                    return
                self._signal(job, signal.SIGKILL)

        threading.Thread(target=_kill_late, name=f"stop-{study_id}", daemon=True).start()
        return True

    def shutdown(self, timeout_s: float = 30.0) -> None:
        """Server stop: end the running study's processes, mark it and the queued ones ``interrupted``."""
        with self._cond:
            self._closing = True
            queued = list(self._queue)
            self._queue.clear()
            current = self._current
            self._cond.notify_all()
        for job in queued:
            self._end(job, RunStatus.INTERRUPTED, "the server stopped before the study started")
        if current is not None:
            self._signal(current, signal.SIGTERM)
        thread = self._thread
        if thread is not None:
            thread.join(STOP_GRACE_S)
            if thread.is_alive() and current is not None:
                self._signal(current, signal.SIGKILL)
                thread.join(max(0.0, timeout_s - STOP_GRACE_S))
        self.store.mark_studies_interrupted()

    # ---- the worker thread -----------------------------------------------------------------------
    def _loop(self) -> None:
        while True:
            with self._cond:
                while not self._queue and not self._closing:
                    self._cond.wait()
                if self._closing:
                    return
                job = self._queue.popleft()
                self._current = job
            try:
                self._run(job)
            except Exception as exc:  # pragma: no cover - a bug here must not stop the next studies
                log.exception("study %s", job.id)
                self._end(job, RunStatus.ERROR, f"{type(exc).__name__}: {exc}")
            finally:
                with self._cond:
                    self._current = None

    def _run(self, job: StudyJob) -> None:
        job.folder.mkdir(parents=True, exist_ok=True)
        payload = json.dumps({"study": job.study, "folder": str(job.folder), "workers": job.workers,
                              "parent_pid": os.getpid()}).encode()
        with open(job.folder / LOG_FILE, "ab") as err, self._cond:
            if self._closing:
                return
            if job.stop_requested:  # stopped between the queue and its process
                self._end(job, RunStatus.STOPPED, "stopped before it started (POST /studies/{id}/stop)")
                return
            job.proc = subprocess.Popen(
                [sys.executable, "-m", "shipsim.web.study_child"], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                stderr=err, start_new_session=True, env={**os.environ, "MPLBACKEND": "Agg"},
            )
        self.store.update_study(job.id, status=RunStatus.RUNNING)
        out, _ = job.proc.communicate(payload)
        lines = out.decode("utf-8", "replace").strip().splitlines()
        try:
            result = json.loads(lines[-1]) if lines else {}
        except json.JSONDecodeError:
            result = {}
        with self._cond:
            closing = self._closing
        if job.stop_requested:
            self._end(job, RunStatus.STOPPED, "stopped by the user (POST /studies/{id}/stop); the stored runs are "
                      "kept: shipsim study --resume on its folder continues it")
        elif result.get("status") == "finished":
            self._end(job, RunStatus.FINISHED, None)
        elif closing:
            self._end(job, RunStatus.INTERRUPTED, "the server stopped while the study was running")
        else:
            why = result.get("error") or f"the study process ended with exit code {job.proc.returncode}"
            self._end(job, RunStatus.ERROR, f"{why} (details in the study's {LOG_FILE})")

    def _end(self, job: StudyJob, status: RunStatus, error: str | None) -> None:
        stored = stored_runs(job.folder) if job.folder.is_dir() else 0
        self.store.update_study(job.id, status=status, stored=stored, error=error)

    @staticmethod
    def _signal(job: StudyJob, sig: int) -> None:
        """Send ``sig`` to the study's process group (the study process, its pool and forkserver)."""
        proc = job.proc
        if proc is None or proc.returncode is not None:  # never signal a group whose leader was reaped
            return
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(proc.pid, sig)
