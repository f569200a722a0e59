"""A study's folder: the study as it was run, one stored outcome per finished run, and a lock.

Layout of a folder (``runs/studies/<name>`` unless ``--out`` says otherwise)::

    study.json            the validated study as run (every default filled in): what --resume checks against
    .lock                 held (flock) by the process running the study, its pid inside; the kernel drops it if
                          that dies
    runs/run_00017.json   one run: status, metrics, per-bin figures, decimated track (marks the run as stored)
    runs/run_00017.parquet  its time series (renamed into place before the JSON)
    summary.json, report.html, tables and figures   written at the end

Every file is written under a temporary name and renamed, so a study killed at any moment (SIGKILL included)
leaves complete runs and at most temporary files, which are ignored and removed when the study is resumed.
"""

from __future__ import annotations

import fcntl
import json
import os
from pathlib import Path
from types import TracebackType
from typing import Any

from shipsim.errors import InputError
from shipsim.studies.config import Study
from shipsim.studies.outcome import RunOutcome

STUDY_FILE = "study.json"
"""The study as run, in the folder."""
RUNS_DIR = "runs"
"""Sub-folder of the stored runs."""
LOCK_FILE = ".lock"
"""The lock file, held while a process runs the study."""


def default_folder(study: Study) -> Path:
    """Where a study is stored unless told otherwise: ``runs/studies/<name>`` (relative to the working folder)."""
    return Path("runs") / "studies" / study.name


def study_document(study: Study) -> dict[str, Any]:
    """The study as the folder stores it (and as --resume compares it): its JSON dump, defaults filled in."""
    doc: dict[str, Any] = study.model_dump(mode="json")
    return doc


def write_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` under a temporary name in the same folder, then rename it into place."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(path)


class StudyFolder:
    """A study folder: open it with :meth:`open` (takes the lock), read and store runs, close it."""

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)
        self.runs_dir = self.path / RUNS_DIR
        self._lock_fd: int | None = None

    # ---- opening -------------------------------------------------------------------------------------------
    def open(self, study: Study, *, resume: bool) -> StudyFolder:
        """Take the folder for ``study``: lock it, check a study stored there, store the study, tidy up.

        Without ``resume``, a folder that already holds a study is an error (its runs are not overwritten);
        with it, the stored study must equal ``study``.  Returns ``self``.
        """
        if self.path.exists() and not self.path.is_dir():
            raise InputError(f"--out: {self.path} is a file, not a folder")
        self.path.mkdir(parents=True, exist_ok=True)
        self._lock()
        try:
            doc = study_document(study)
            stored = self.stored_study()
            if stored is not None:
                if not resume:
                    raise InputError(
                        f"--out: {self.path} holds study {stored.get('name')!r} already "
                        f"({len(self.stored_indices())} stored runs); --resume continues it, or choose another "
                        "folder (or remove this one)")
                if stored != doc:
                    raise InputError(
                        f"--resume: the study stored in {self.path / STUDY_FILE} differs from the given one in "
                        f"{', '.join(_differences(stored, doc))}; resume with the same study file and --runs")
            else:
                write_atomic(self.path / STUDY_FILE, json.dumps(doc, indent=2) + "\n")
            self.runs_dir.mkdir(exist_ok=True)
            self._remove_temporaries()
        except BaseException:
            self.close()
            raise
        return self

    def _lock(self) -> None:
        """Take the folder's flock and write this process's pid into it (the holder a refusal names)."""
        fd = os.open(self.path / LOCK_FILE, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            try:
                owner = os.pread(fd, 64, 0).decode("ascii", "replace").strip() or "unknown"
            except OSError:
                owner = "unknown"
            os.close(fd)
            raise InputError(f"--out: another process is running a study in {self.path} (pid {owner}); wait for "
                             "it or stop it, or give this study another --out") from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode("ascii"), 0)
        self._lock_fd = fd

    def close(self) -> None:
        """Release the lock."""
        if self._lock_fd is not None:
            os.close(self._lock_fd)  # closing the descriptor releases the flock
            self._lock_fd = None

    def __enter__(self) -> StudyFolder:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()

    def _remove_temporaries(self) -> None:
        """Remove the temporary files a killed study left (``.name.tmp``, the GeoPackage's ``.name.tmp.gpkg``);
        complete runs stay."""
        for folder in (self.path, self.runs_dir):
            for p in [*folder.glob(".*.tmp"), *folder.glob(".*.tmp.gpkg")]:
                p.unlink(missing_ok=True)

    # ---- contents ------------------------------------------------------------------------------------------
    def stored_study(self) -> dict[str, Any] | None:
        """The study stored in the folder (its JSON document), or None if there is none."""
        path = self.path / STUDY_FILE
        if not path.is_file():
            return None
        try:
            doc: dict[str, Any] = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, json.JSONDecodeError) as exc:
            raise InputError(f"--out: {path} is not a readable study file ({exc})") from None
        return doc

    def stored_indices(self) -> list[int]:
        """Indices of the runs stored in the folder: their JSON is there (written last, after the time series the
        study keeps, if any: a study run with ``--timeseries none`` has no series to wait for)."""
        return RunOutcome.stored(self.runs_dir)

    def read(self, index: int, *, timeseries: bool = False) -> RunOutcome:
        """Stored run ``index`` (without its time series unless asked)."""
        return RunOutcome.read(self.runs_dir, index, timeseries=timeseries)

    def store(self, outcome: RunOutcome, timeseries: str = "full") -> None:
        """Store a run (time series in the form ``timeseries``, then the JSON that marks it stored; each renamed
        into place)."""
        outcome.write(self.runs_dir, timeseries)


def _differences(a: dict[str, Any], b: dict[str, Any]) -> list[str]:
    """The top-level keys whose values differ between two study documents."""
    return sorted(k for k in set(a) | set(b) if a.get(k) != b.get(k)) or ["(nothing visible)"]


__all__ = ["LOCK_FILE", "RUNS_DIR", "STUDY_FILE", "StudyFolder", "default_folder", "study_document", "write_atomic"]
