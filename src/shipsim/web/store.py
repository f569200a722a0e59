"""SQLite persistence of runs and studies: one row per run, result files under ``<data_dir>/runs/<id>/``; one
row per channel study, its folder ``<data_dir>/studies/<id>/`` (written by ``shipsim.studies.execute``).

The database is ``<data_dir>/shipsim.db``.  Rows are written by the request handlers and the run workers
(one connection, serialised by a lock; WAL journal so readers do not wait for writers).
"""

from __future__ import annotations

import builtins
import contextlib
import fcntl
import json
import os
import shutil
import sqlite3
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from shipsim.errors import InputError
from shipsim.status import ACTIVE_STATUSES, RunStatus

_SCHEMA = """
CREATE TABLE IF NOT EXISTS runs (
    id          TEXT PRIMARY KEY,
    created     REAL NOT NULL,
    updated     REAL NOT NULL,
    source      TEXT NOT NULL,
    status      TEXT NOT NULL,
    progress    REAL NOT NULL DEFAULT 0,
    pace        REAL NOT NULL,
    seed        INTEGER,
    scenario    TEXT NOT NULL,
    metrics     TEXT,
    error       TEXT,
    sim_time    REAL NOT NULL DEFAULT 0
);
CREATE INDEX IF NOT EXISTS runs_created ON runs(created);
CREATE TABLE IF NOT EXISTS studies (
    id          TEXT PRIMARY KEY,
    created     REAL NOT NULL,
    updated     REAL NOT NULL,
    name        TEXT NOT NULL,
    source      TEXT NOT NULL,
    status      TEXT NOT NULL,
    runs        INTEGER NOT NULL,
    workers     INTEGER NOT NULL,
    stored      INTEGER,
    study       TEXT NOT NULL,
    error       TEXT
);
CREATE INDEX IF NOT EXISTS studies_created ON studies(created);
"""


@dataclass(frozen=True)
class RunRecord:
    """One stored run.  ``pace``: simulated s per wall s (0 = fast time); ``sim_time`` in s."""

    id: str
    created: float
    updated: float
    source: str
    status: RunStatus
    progress: float
    pace: float
    seed: int | None
    scenario: dict[str, Any]
    metrics: dict[str, Any] | None
    error: str | None
    sim_time: float

    def summary(self) -> dict[str, Any]:
        """The fields of ``GET /runs`` (no scenario body)."""
        return {
            "id": self.id,
            "name": self.scenario.get("name"),
            "source": self.source,
            "status": self.status,
            "progress": self.progress,
            "pace": self.pace,
            "sim_time": self.sim_time,
            "created": self.created,
            "updated": self.updated,
        }


@dataclass(frozen=True)
class StudyRecord:
    """One stored channel study.  ``runs``: its runs (any override applied); ``stored``: the runs stored in its
    folder when it ended (None while it goes, or when a server stop left it: then the folder says)."""

    id: str
    created: float
    updated: float
    name: str
    source: str
    status: RunStatus
    runs: int
    workers: int
    stored: int | None
    study: dict[str, Any]
    error: str | None


LOCK_NAME = "serve.lock"
"""The file in the data folder a running server holds locked (``fcntl.flock``, released when it exits, even by
SIGKILL)."""
PARTIAL_TIMESERIES = "timeseries.partial.parquet"
"""A run's time series so far, written at intervals while it goes (kept when the server dies mid-run)."""


class DataDirLock:
    """One server per data folder: an exclusive ``flock`` on :data:`LOCK_NAME`, holding the owner's pid.

    A second server on the same folder would mark the first one's active runs ``interrupted`` and write into
    the same run folders; :meth:`acquire` refuses it with an :class:`~shipsim.errors.InputError` instead.
    """

    def __init__(self, data_dir: Path) -> None:
        self.path = Path(data_dir) / LOCK_NAME
        self._fh: Any = None

    def acquire(self) -> DataDirLock:
        """Take the lock or raise InputError naming the folder and the pid that holds it."""
        self.path.parent.mkdir(parents=True, exist_ok=True)
        fh = open(self.path, "a+")  # noqa: SIM115  (held open for the server's lifetime)
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            fh.seek(0)
            owner = fh.read().strip() or "unknown"
            fh.close()
            raise InputError(f"--data-dir {self.path.parent} is in use by another shipsim serve (pid {owner}); "
                             f"stop it, or give this server another --data-dir") from None
        fh.seek(0)
        fh.truncate()
        fh.write(f"{os.getpid()}\n")
        fh.flush()
        self._fh = fh
        return self

    def release(self) -> None:
        """Unlock (idempotent)."""
        if self._fh is not None:
            with contextlib.suppress(OSError):
                fcntl.flock(self._fh, fcntl.LOCK_UN)
            self._fh.close()
            self._fh = None


class RunStore:
    """The runs and studies tables, the run folders and the study folders under ``data_dir``."""

    def __init__(self, data_dir: Path) -> None:
        self.data_dir = Path(data_dir)
        self.runs_dir = self.data_dir / "runs"
        self.runs_dir.mkdir(parents=True, exist_ok=True)
        self.studies_dir = self.data_dir / "studies"
        self._lock = threading.Lock()
        self._db = sqlite3.connect(self.data_dir / "shipsim.db", check_same_thread=False, isolation_level=None)
        self._db.row_factory = sqlite3.Row
        with self._lock:
            self._db.execute("PRAGMA journal_mode=WAL")
            self._db.execute("PRAGMA synchronous=NORMAL")
            self._db.executescript(_SCHEMA)

    def close(self) -> None:
        """Close the database."""
        with self._lock:
            self._db.close()

    def run_dir(self, run_id: str) -> Path:
        """The folder of one run's files (the id is generated by the server, never taken from a client)."""
        return self.runs_dir / run_id

    def insert(self, run_id: str, *, source: str, pace: float, seed: int | None, scenario: dict[str, Any]) -> None:
        """Add a queued run."""
        now = time.time()
        with self._lock:
            self._db.execute(
                "INSERT INTO runs (id, created, updated, source, status, pace, seed, scenario) "
                "VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
                (run_id, now, now, source, RunStatus.QUEUED.value, pace, seed, json.dumps(scenario)),
            )

    def _update_row(self, table: str, allowed: set[str], row_id: str, fields: dict[str, Any]) -> None:
        """Set ``fields`` (some of ``allowed``) of row ``row_id`` of ``table``, and its ``updated`` time."""
        bad = set(fields) - allowed
        if bad:
            raise KeyError(f"RunStore: unknown {table} fields {sorted(bad)}")
        cols = ", ".join(f"{k} = ?" for k in fields)
        with self._lock:
            self._db.execute(
                f"UPDATE {table} SET {cols}, updated = ? WHERE id = ?", (*fields.values(), time.time(), row_id)
            )

    def update(self, run_id: str, **fields: Any) -> None:
        """Set some of status, progress, seed, metrics, error, sim_time."""
        if "metrics" in fields and fields["metrics"] is not None:
            fields["metrics"] = json.dumps(fields["metrics"], allow_nan=True)
        self._update_row("runs", {"status", "progress", "seed", "metrics", "error", "sim_time"}, run_id, fields)

    @staticmethod
    def _record(row: sqlite3.Row) -> RunRecord:
        return RunRecord(
            id=row["id"],
            created=row["created"],
            updated=row["updated"],
            source=row["source"],
            status=RunStatus(row["status"]),
            progress=row["progress"],
            pace=row["pace"],
            seed=row["seed"],
            scenario=json.loads(row["scenario"]),
            metrics=json.loads(row["metrics"]) if row["metrics"] else None,
            error=row["error"],
            sim_time=row["sim_time"],
        )

    def get(self, run_id: str) -> RunRecord | None:
        """One run, or None."""
        with self._lock:
            row = self._db.execute("SELECT * FROM runs WHERE id = ?", (run_id,)).fetchone()
        return self._record(row) if row else None

    def list(self, limit: int = 1000) -> list[RunRecord]:
        """The newest runs first."""
        with self._lock:
            rows = self._db.execute("SELECT * FROM runs ORDER BY created DESC LIMIT ?", (limit,)).fetchall()
        return [self._record(r) for r in rows]

    def delete(self, run_id: str) -> bool:
        """Remove a run's row and folder; False when it did not exist."""
        with self._lock:
            cur = self._db.execute("DELETE FROM runs WHERE id = ?", (run_id,))
        shutil.rmtree(self.run_dir(run_id), ignore_errors=True)
        return cur.rowcount > 0

    def mark_interrupted(self) -> int:
        """Turn every run left active (by a stop or a crash; :data:`~shipsim.status.ACTIVE_STATUSES`) into
        ``interrupted``; returns how many."""
        marks = ",".join("?" for _ in ACTIVE_STATUSES)
        with self._lock:
            cur = self._db.execute(
                f"UPDATE runs SET status = ?, updated = ?, "
                f"error = COALESCE(error, 'the server stopped while the run was active') "
                f"WHERE status IN ({marks})",
                (RunStatus.INTERRUPTED.value, time.time(), *ACTIVE_STATUSES),
            )
        return cur.rowcount

    # ---- studies ---------------------------------------------------------------------------------------
    def study_dir(self, study_id: str) -> Path:
        """The folder of one study (the id is generated by the server, never taken from a client)."""
        return self.studies_dir / study_id

    def insert_study(self, study_id: str, *, name: str, source: str, runs: int, workers: int,
                     study: dict[str, Any]) -> None:
        """Add a queued study."""
        now = time.time()
        with self._lock:
            self._db.execute(
                "INSERT INTO studies (id, created, updated, name, source, status, runs, workers, study) "
                "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
                (study_id, now, now, name, source, RunStatus.QUEUED.value, runs, workers, json.dumps(study)),
            )

    def update_study(self, study_id: str, **fields: Any) -> None:
        """Set some of status, stored, error."""
        self._update_row("studies", {"status", "stored", "error"}, study_id, fields)

    @staticmethod
    def _study_record(row: sqlite3.Row) -> StudyRecord:
        return StudyRecord(
            id=row["id"],
            created=row["created"],
            updated=row["updated"],
            name=row["name"],
            source=row["source"],
            status=RunStatus(row["status"]),
            runs=row["runs"],
            workers=row["workers"],
            stored=row["stored"],
            study=json.loads(row["study"]),
            error=row["error"],
        )

    def get_study(self, study_id: str) -> StudyRecord | None:
        """One study, or None."""
        with self._lock:
            row = self._db.execute("SELECT * FROM studies WHERE id = ?", (study_id,)).fetchone()
        return self._study_record(row) if row else None

    def list_studies(self, limit: int = 1000) -> builtins.list[StudyRecord]:
        """The newest studies first."""
        with self._lock:
            rows = self._db.execute("SELECT * FROM studies ORDER BY created DESC LIMIT ?", (limit,)).fetchall()
        return [self._study_record(r) for r in rows]

    def delete_study(self, study_id: str) -> bool:
        """Remove a study's row and folder; False when it did not exist."""
        with self._lock:
            cur = self._db.execute("DELETE FROM studies WHERE id = ?", (study_id,))
        shutil.rmtree(self.study_dir(study_id), ignore_errors=True)
        return cur.rowcount > 0

    def mark_studies_interrupted(self) -> int:
        """Turn every study left queued or running (a server stop or crash) into ``interrupted``; returns how
        many.  What they stored stays in their folders."""
        marks = ",".join("?" for _ in ACTIVE_STATUSES)
        with self._lock:
            cur = self._db.execute(
                f"UPDATE studies SET status = ?, updated = ?, "
                f"error = COALESCE(error, 'the server stopped before the study ended') "
                f"WHERE status IN ({marks})",
                (RunStatus.INTERRUPTED.value, time.time(), *ACTIVE_STATUSES),
            )
        return cur.rowcount
