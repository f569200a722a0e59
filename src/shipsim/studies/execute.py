"""Running a study: its runs on a local process pool or a Dask cluster, each stored as soon as it ends.

:func:`run_study` is the one entry point (``shipsim study`` and the web API call it).  It opens the study's
folder (:class:`~shipsim.studies.store.StudyFolder`), computes the runs not stored there yet, then the summary
(:func:`~shipsim.studies.stats.summarize`) and the report (:func:`~shipsim.studies.report.write_report`).

Executors, and what each guarantees:

* **Local** (the default): a :class:`concurrent.futures.ProcessPoolExecutor` of ``workers`` processes started by
  ``forkserver`` (a fresh, single-threaded process that has imported the study code; never ``fork``, which
  would copy the parent's threads and numba state).  Each worker computes its run with
  :func:`~shipsim.studies.outcome.compute_run` and stores it in the folder itself, and returns to the parent
  only the outcome without its time series, so the parent is no bottleneck.  At most two runs a worker are in
  flight (one computing, the next queued, so that no worker waits for its result to reach the parent before it
  gets another run).  A worker that dies (killed, crashed) breaks the pool: the runs in flight that were not stored are
  *lost*, each loss counts as a try, and a new pool is started in which the lost runs are re-run one at a time
  (nothing else in flight), so that a later death is the run's own.  A run lost more than ``max_retries`` times,
  the last time alone in flight, is marked failed with the reason, and the study goes on; a run lost only beside
  others is never failed for it.
* **Dask** (``dask="local"`` or a scheduler address ``"tcp://host:port"``): the runs are submitted to a
  ``distributed`` cluster (``"local"`` starts a ``LocalCluster`` of ``workers`` single-threaded worker
  processes, forked from the same forkserver as the local pool's).  The runs go a few to a task while many are
  left, one to a task at the end.  A local cluster's workers store their runs in the folder themselves, as the
  local pool's do; a remote cluster's need not share the folder: each outcome comes back with its files encoded
  (the series as Parquet bytes, the JSON record) to this process, which writes them.  A worker that dies has its
  task re-run by the scheduler; with ``"local"`` the scheduler allows ``max_retries`` such failures per task
  (``distributed.scheduler.allowed-failures``), with a remote scheduler its own setting holds; then
  (``KilledWorker``) the task's runs not stored yet are re-run one at a time with nothing else in flight, and a
  run is failed only when its task fails so, alone (so a run that always kills its worker costs about twice
  ``max_retries + 1`` deaths).

Either way a run gives the same result bit for bit (its seed comes from the study seed and its index, and each
worker runs the same compiled code in a process of its own).  A run whose computation raises is failed at once
with the error (it would fail again); a run that ends by its time limit, by divergence or out of bounds is
completed, with its status.  ``failed`` counts only runs that could not be computed.
"""

from __future__ import annotations

import contextlib
import dataclasses
import json
import logging
import multiprocessing
import os
import threading
import time
from collections import deque
from collections.abc import Callable, Iterable
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import Any

from shipsim.errors import InputError, ShipsimError
from shipsim.status import RunStatus
from shipsim.studies.config import Study
from shipsim.studies.outcome import TIMESERIES_MODES, RunOutcome, compute_run, timeseries_bytes
from shipsim.studies.stats import StudySummary, summarize
from shipsim.studies.store import StudyFolder, default_folder, write_atomic

ComputeRun = Callable[[Study, int], RunOutcome]
"""What computes run ``index`` of a study (:func:`compute_run`; a picklable top-level function, so that a test can
give one that fails on purpose)."""

SUMMARY_FILE = "summary.json"
"""The summary (``shipsim study --json``'s object) in the study folder."""

GEOPACKAGE_FILE = "study.gpkg"
"""The study's geometry for GIS tools (:func:`shipsim.studies.gis.write_geopackage`), in the channel's CRS."""

_IN_FLIGHT_PER_WORKER = 2
"""Runs in flight a local pool worker: the one it computes and the next, queued."""

_DASK_CHUNK_MAX = 8
"""The most runs a Dask task computes (:func:`_dask_chunk`)."""

_PARENT_POLL_S = 0.5
"""How often a pool worker checks that the study's process is still alive, s."""


@dataclass(frozen=True)
class RunFailure:
    """A run that could not be computed (this time): its index, why, and whether the worker itself is unusable."""

    index: int
    reason: str
    fatal: bool = False
    """True when the worker could not even start (a broken installation): the study stops."""


# ---- worker side of the local pool -----------------------------------------------------------------------------

_WORKER: dict[str, Any] = {}
"""The pool worker's study, compute function and runs folder (set once by :func:`_init_pool_worker`)."""


def _init_pool_worker(compute: ComputeRun, study: Study, runs_dir: str, timeseries: str, parent_pid: int) -> None:
    """Initializer of a pool worker: keep what every task needs, and exit when the study's process is gone
    (a study killed by SIGKILL leaves no orphans computing).  It never raises: an error is reported by each task
    instead, so that it is not mistaken for a dying worker."""
    try:
        _WORKER.update(compute=compute, study=study, runs_dir=runs_dir, timeseries=timeseries, error=None)
        threading.Thread(target=_watch_parent, args=(parent_pid,), name="shipsim-parent-watch", daemon=True).start()
    except Exception as exc:  # pragma: no cover - a broken installation
        _WORKER["error"] = f"{type(exc).__name__}: {exc}"


def _watch_parent(parent_pid: int) -> None:
    """End this process once ``parent_pid`` no longer exists (checked every :data:`_PARENT_POLL_S`)."""
    while True:
        time.sleep(_PARENT_POLL_S)
        try:
            os.kill(parent_pid, 0)
        except ProcessLookupError:
            os._exit(1)
        except PermissionError:  # pragma: no cover - a pid reused by another user's process: ours is gone
            os._exit(1)


def _pool_task(index: int) -> RunOutcome | RunFailure:
    """Compute run ``index`` and store it in the folder; the outcome without its time series goes back."""
    if _WORKER.get("error"):
        return RunFailure(index, f"the worker process could not start: {_WORKER['error']}", fatal=True)
    return _compute_and_store(_WORKER["compute"], _WORKER["study"], index, _WORKER["runs_dir"],
                              _WORKER["timeseries"])


def _compute(compute: ComputeRun, study: Study, index: int) -> RunOutcome | RunFailure:
    """Run ``index`` computed, or why it could not be (it raised, or ended in error)."""
    try:
        outcome = compute(study, index)
    except Exception as exc:
        return RunFailure(index, f"{type(exc).__name__}: {exc}")
    if outcome.status is RunStatus.ERROR:
        return RunFailure(index, outcome.message or "the run could not be computed")
    return outcome


def _compute_and_store(compute: ComputeRun, study: Study, index: int, runs_dir: str, timeseries: str
                       ) -> RunOutcome | RunFailure:
    """Compute run ``index`` and store it in ``runs_dir`` (a worker on this machine); the outcome goes back
    without its time series."""
    outcome = _compute(compute, study, index)
    if isinstance(outcome, RunFailure):
        return outcome
    try:
        outcome.write(Path(runs_dir), timeseries)
    except Exception as exc:
        return RunFailure(index, f"storing the run: {type(exc).__name__}: {exc}")
    return dataclasses.replace(outcome, timeseries=None)


def _dask_task(compute: ComputeRun, study: Study, indices: list[int], timeseries: str, runs_dir: str | None = None
               ) -> list[RunOutcome | tuple[RunOutcome, bytes | None, str] | RunFailure]:
    """Compute runs ``indices`` (a chunk: one Dask task) on a Dask worker.  On this machine's cluster
    (``runs_dir`` given) the worker stores each run in the folder itself, as a local pool worker does, and the
    outcome goes back without its time series.  On a remote cluster (the folder may not be reachable) each outcome
    goes back with the files the study stores encoded here: the series as the Parquet file's bytes (a quarter of
    the pickled float64 series in the default compact form) and the run's JSON record, so that the parent only
    writes them."""
    out: list[RunOutcome | tuple[RunOutcome, bytes | None, str] | RunFailure] = []
    for index in indices:
        if runs_dir is not None:
            out.append(_compute_and_store(compute, study, index, runs_dir, timeseries))
            continue
        outcome = _compute(compute, study, index)
        if isinstance(outcome, RunFailure):
            out.append(outcome)
            continue
        try:
            encoded = None
            if outcome.timeseries is not None and timeseries != "none":
                encoded = timeseries_bytes(outcome.timeseries, timeseries)
            outcome = dataclasses.replace(outcome, timeseries=None)
            out.append((outcome, encoded, outcome.record()))
        except Exception as exc:
            out.append(RunFailure(index, f"encoding the run: {type(exc).__name__}: {exc}"))
    return out


# ---- parent side -----------------------------------------------------------------------------------------------


class _Collector:
    """Receives each run's result: keeps the outcomes and failures, updates the progress bar."""

    def __init__(self, folder: StudyFolder, outcomes: dict[int, RunOutcome], bar: _Bar, timeseries: str) -> None:
        self.folder = folder
        self.timeseries = timeseries
        """How each run's time series is stored (:data:`~shipsim.studies.outcome.TIMESERIES_MODES`)."""
        self.outcomes = outcomes
        self.failed: dict[int, str] = {}
        self.bar = bar
        self.computed = 0
        """Runs computed (and stored) by this call."""

    def recover(self, indices: list[int]) -> list[int]:
        """Of runs whose worker went before their results came back, take those stored in the folder (a worker
        stores a run before it returns it) as done; returns the others, in order."""
        stored = set(self.folder.stored_indices())
        for index in indices:
            if index in stored:
                self.done(self.folder.read(index))
        return [i for i in indices if i not in stored]

    def done(self, result: RunOutcome | RunFailure, *, store: bool = False, encoded: bytes | None = None,
             record: str | None = None) -> None:
        """A run ended: ``store`` it first when the worker did not (Dask: its series ``encoded`` as Parquet and its
        JSON ``record``, as the worker encoded them)."""
        if isinstance(result, RunFailure):
            if result.fatal:
                raise ShipsimError(result.reason)
            self.failed[result.index] = result.reason
            self.bar.advance(failed=True)
            return
        if store:
            result.write(self.folder.runs_dir, self.timeseries, encoded, record)
            result = dataclasses.replace(result, timeseries=None)
        self.outcomes[result.index] = result
        self.failed.pop(result.index, None)
        self.computed += 1
        self.bar.advance(failed=False)


class _Bar:
    """The progress bar on stderr (runs done, failures, time left), or nothing."""

    def __init__(self, enabled: bool, name: str, total: int, done: int) -> None:
        self._progress: Any = None
        self._failed = 0
        if not enabled:
            return
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        self._progress = Progress(
            TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(), TextColumn("runs"),
            TextColumn("[red]{task.fields[failed]} failed"), TimeElapsedColumn(), TextColumn("left"),
            TimeRemainingColumn(), console=Console(stderr=True), transient=False,
        )
        self._task = self._progress.add_task(name, total=total, completed=done, failed=0)

    def __enter__(self) -> _Bar:
        if self._progress is not None:
            self._progress.start()
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        if self._progress is not None:
            self._progress.stop()

    def advance(self, failed: bool) -> None:
        """One run ended (``failed``: it could not be computed)."""
        self._failed += failed
        if self._progress is not None:
            self._progress.update(self._task, advance=1, failed=self._failed)


def _pool_context() -> multiprocessing.context.BaseContext:
    """The pool's start method: forkserver (its server imports the study code once), else spawn."""
    if "forkserver" in multiprocessing.get_all_start_methods():
        ctx = multiprocessing.get_context("forkserver")
        ctx.set_forkserver_preload(["shipsim.studies.outcome"])
        return ctx
    return multiprocessing.get_context("spawn")  # pragma: no cover - not Linux


def _run_local(study: Study, todo: Iterable[int], folder: StudyFolder, workers: int, max_retries: int,
               compute: ComputeRun, collect: _Collector) -> None:
    """Compute ``todo`` on local process pools (see the module docstring for the retry rules)."""
    pending: deque[int] = deque(todo)
    suspects: deque[int] = deque()
    """Runs lost when a worker died: re-run one at a time."""
    deaths: dict[int, int] = {}
    ctx = _pool_context()
    while pending or suspects:
        n = min(workers, len(pending) + len(suspects))
        pool = ProcessPoolExecutor(max_workers=n, mp_context=ctx, initializer=_init_pool_worker,
                                   initargs=(compute, study, str(folder.runs_dir), collect.timeseries, os.getpid()))
        try:
            lost, blamed = _pool_round(pool, n, pending, suspects, collect)
        finally:
            pool.shutdown(wait=True, cancel_futures=True)
        # each loss of a run not stored is a try; a run is failed only on a loss it was alone in flight for
        for index in collect.recover(lost):
            deaths[index] = deaths.get(index, 0) + 1
            if index == blamed and deaths[index] > max_retries:
                collect.done(RunFailure(index, f"its worker process died {deaths[index]} times (killed or crashed "
                                               f"while computing it; {max_retries} retries allowed)"))
            else:
                suspects.append(index)


def _pool_round(pool: ProcessPoolExecutor, n: int, pending: deque[int], suspects: deque[int],
                collect: _Collector) -> tuple[list[int], int | None]:
    """Feed ``pool`` until the runs are done or it breaks: the suspects first, each alone in flight, then up to
    :data:`_IN_FLIGHT_PER_WORKER` x ``n`` pending runs at a time.  Returns the runs lost with the pool (in flight
    when it broke, queued ones included) and the suspect that was alone in flight when it broke, if any (the only
    loss a run is blamed for: a queued run that never started, or a run whose neighbour was stored before the
    worker died, is not)."""
    inflight: dict[Future[RunOutcome | RunFailure], int] = {}
    lost: list[int] = []
    alone: int | None = None
    """The suspect in flight alone, if any."""

    def submit(index: int) -> bool:
        try:
            inflight[pool.submit(_pool_task, index)] = index
        except BrokenProcessPool:  # the pool broke between two results
            return False
        return True

    blamed: int | None = None

    def ended(fut: Future[RunOutcome | RunFailure]) -> bool:
        """Take a finished future's result; False when its run was lost with the pool."""
        nonlocal blamed
        index = inflight.pop(fut)
        exc = fut.exception()
        if isinstance(exc, BrokenProcessPool):
            lost.append(index)
            if index == alone:
                blamed = index
            return False
        # another exception: the result could not travel back (pickling), computed but not usable
        collect.done(fut.result() if exc is None else RunFailure(index, f"{type(exc).__name__}: {exc}"))
        return True

    broken = False
    while not broken:
        if alone is None and suspects and not inflight:  # a suspect runs with nothing beside it
            alone = suspects.popleft()
            if not submit(alone):
                suspects.appendleft(alone)
                return lost, None
        while alone is None and not suspects and pending and len(inflight) < _IN_FLIGHT_PER_WORKER * n:
            if not submit(pending[0]):
                broken = True
                break
            pending.popleft()
        if not inflight:
            break
        finished, _ = wait(list(inflight), return_when=FIRST_COMPLETED)
        for fut in finished:
            broken |= not ended(fut)
        if alone is not None and alone not in inflight.values():
            alone = None
    for fut in list(inflight):  # broken: each future still in flight ends with its result or the break
        wait([fut])
        ended(fut)
    return lost, blamed


def _dask_chunk(queued: int, slots: int) -> int:
    """Runs per Dask task with ``queued`` runs left for ``slots`` worker threads: a few runs a task while many
    are left (a task costs the scheduler, the client and the worker a few milliseconds each, a twentieth of a
    run), shrinking to one at the end so that no worker is left computing a long chunk alone (guided
    scheduling)."""
    return max(1, min(_DASK_CHUNK_MAX, queued // (4 * slots)))


def _local_cluster(workers: int) -> Any:
    """A Dask ``LocalCluster`` of ``workers`` single-threaded worker processes, started as the local pool's are:
    forked from the forkserver that has imported the study code (Dask's default, ``spawn``, imports it again in
    every worker, about two seconds each)."""
    from distributed import LocalCluster
    from distributed.utils import get_mp_context

    # the caller keeps distributed.worker.multiprocessing-method at "forkserver" for the cluster's life (its
    # nannies start a dead worker's successor by the setting of the time); Dask sets its forkserver preload once
    # per process, at its first call, and ours replaces it (without effect when a local pool has started the
    # forkserver already: its workers import distributed after the fork)
    get_mp_context().set_forkserver_preload(["distributed", "shipsim.studies.outcome"])
    return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                        silence_logs=logging.ERROR)


def _run_dask(study: Study, todo: Iterable[int], address: str, workers: int, max_retries: int,
              compute: ComputeRun, collect: _Collector) -> None:
    """Compute ``todo`` on a Dask cluster (``"local"``: a LocalCluster of ``workers`` processes).  The runs go in
    chunks (:func:`_dask_chunk`).  A task that fails as a whole (its worker died too often, or its result could
    not travel) beside others has its runs re-run one at a time with nothing else in flight (the scheduler counts
    a worker's death against every task the worker held), so that a run is failed only for a failure of its own,
    as on the local pool."""
    import dask
    import distributed  # noqa: F401  # its defaults in dask's config first: a set() of keys new to the config
    #                                  removes their whole section again on exit

    settings: dict[str, Any] = {"distributed.scheduler.allowed-failures": max_retries}
    if address == "local":
        settings["distributed.worker.multiprocessing-method"] = "forkserver"  # for the cluster's life
    with dask.config.set(settings):
        _run_dask_on(study, todo, address, workers, compute, collect)


def _run_dask_on(study: Study, todo: Iterable[int], address: str, workers: int, compute: ComputeRun,
                 collect: _Collector) -> None:
    """:func:`_run_dask` with its Dask settings in force."""
    from distributed import Client, as_completed

    cluster: Any = None
    try:
        if address == "local":
            cluster = _local_cluster(workers)
            client = Client(cluster)
        else:
            client = Client(address, timeout="20s")
    except (OSError, TimeoutError, ValueError) as exc:
        if cluster is not None:
            cluster.close()
        raise InputError(f"--dask: cannot reach the scheduler {address!r}: {exc}") from None
    try:
        slots = max(1, sum(client.nthreads().values()))
        runs_dir = str(collect.folder.runs_dir) if cluster is not None else None
        """The folder, where the workers are on this machine (they store their runs themselves)."""
        queue = deque(todo)
        suspects: deque[int] = deque()
        """Runs of a task that failed beside others: each re-run alone."""
        futures: dict[Any, list[int]] = {}
        alone: Any = None
        """The suspect's task in flight alone, if any."""
        ready = as_completed()

        def send(chunk: list[int]) -> Any:
            fut = client.submit(_dask_task, compute, study, chunk, collect.timeseries, runs_dir, pure=False,
                                key=f"shipsim-study-{study.name}-{chunk[0]:05d}-{len(chunk)}-{os.getpid()}-"
                                    f"{time.time_ns()}")
            futures[fut] = chunk
            ready.add(fut)
            return fut

        def submit() -> None:
            nonlocal alone
            if suspects:  # the suspects first, each with nothing beside it
                if not futures:
                    alone = send([suspects.popleft()])
                return
            while queue and len(futures) < _IN_FLIGHT_PER_WORKER * slots:
                send([queue.popleft() for _ in range(_dask_chunk(len(queue), slots))])

        submit()
        for fut in ready:
            chunk = futures.pop(fut)
            was_alone = fut is alone
            if was_alone:
                alone = None
            try:
                got = fut.result()
            except Exception as exc:  # KilledWorker (the worker died too often), or the result could not travel
                fut.release()
                if runs_dir is not None:  # a local cluster's worker may have stored some of them before it went
                    chunk = collect.recover(chunk)
                if was_alone and chunk:
                    kind = type(exc).__name__
                    why = "its Dask worker died too often" if kind == "KilledWorker" else "it could not be computed"
                    collect.done(RunFailure(chunk[0], f"{why} ({kind}: {exc})"))
                else:
                    suspects.extend(chunk)
                submit()
                continue
            fut.release()
            for item in got:
                if isinstance(item, (RunFailure, RunOutcome)):  # failed, or stored by the worker
                    collect.done(item)
                else:
                    result, encoded, record = item
                    collect.done(result, store=True, encoded=encoded, record=record)
            submit()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def run_one(study: Study, index: int, *, runs: int | None = None, compute: ComputeRun = compute_run) -> RunOutcome:
    """Run ``index`` of ``study`` alone, in this process (the same result as in the whole study)."""
    study = study.with_runs(runs)
    if not 0 <= index < study.runs:
        raise InputError(f"--only: run index {index} is outside the study's runs 0 .. {study.runs - 1}")
    return compute(study, index)


@dataclass(frozen=True)
class WithoutTimeseries:
    """A one-run function whose outcomes drop their time series (so none is stored): picklable for the workers."""

    compute: ComputeRun

    def __call__(self, study: Study, index: int) -> RunOutcome:
        return dataclasses.replace(self.compute(study, index), timeseries=None)


def run_study(
    study: Study, *, runs: int | None = None, workers: int | None = None, dask: str | None = None,
    out: str | os.PathLike[str] | None = None, resume: bool = False, only: int | None = None, progress: bool = True,
    max_retries: int = 2, compute: ComputeRun = compute_run, report: bool = True, timeseries: bool | str = "compact",
) -> StudySummary:
    """Run ``study`` (``runs`` of it, default its own) and return its summary.

    ``workers``: processes (default ``os.cpu_count()``); ``dask``: ``"local"`` or a scheduler address (default:
    the local pool); ``out``: the study folder (default ``runs/studies/<name>``); ``resume``: compute only the runs
    not stored in ``out`` yet (the stored study must be the same); ``only``: compute run ``only`` alone, in this
    process, store nothing and return its one-run summary; ``max_retries``: times a run is re-run after its
    worker died; ``report``: write the report (figures, tables, report.html) into the folder at the end;
    ``timeseries``: how each run's time series is stored (``runs/run_00017.parquet``), one of
    :data:`~shipsim.studies.outcome.TIMESERIES_MODES`: ``compact`` (float32, the navigation columns), ``full``
    (every column, float64) or ``none`` (a run stores its status, metrics, per-bin figures and decimated track
    only); True means ``full`` and False ``none``.
    """
    study = study.with_runs(runs)
    mode = ("full" if timeseries else "none") if isinstance(timeseries, bool) else timeseries
    if mode not in TIMESERIES_MODES:
        raise InputError(f"--timeseries must be one of {', '.join(TIMESERIES_MODES)}, got {timeseries!r}")
    if mode == "none":
        compute = WithoutTimeseries(compute)
    if workers is not None and workers < 1:
        raise InputError(f"--workers must be >= 1, got {workers}")
    if max_retries < 0:
        raise InputError(f"max_retries must be >= 0, got {max_retries}")
    if dask is not None and dask != "local" and "://" not in dask:
        raise InputError(f"--dask must be 'local' or a scheduler address like tcp://host:8786, got {dask!r}")
    if only is not None:
        outcome = run_one(study, only, compute=compute)
        return summarize(study, [dataclasses.replace(outcome, timeseries=None)], {})
    n_workers = workers or os.cpu_count() or 1
    if report:  # matplotlib's import (about 1.5 s) while the workers compute, not after them
        threading.Thread(target=_import_report, name="shipsim-report-import", daemon=True).start()
    folder_path = Path(out) if out is not None else default_folder(study)
    with StudyFolder(folder_path).open(study, resume=resume) as folder:
        outcomes: dict[int, RunOutcome] = {}
        for index in folder.stored_indices():
            if index < study.runs:
                try:
                    outcomes[index] = folder.read(index)
                except (OSError, ValueError, KeyError):  # unreadable: computed again
                    continue
        todo = [i for i in range(study.runs) if i not in outcomes]
        with _Bar(progress, study.name, study.runs, len(outcomes)) as bar:
            collect = _Collector(folder, outcomes, bar, mode)
            if todo and dask is None:
                _run_local(study, todo, folder, min(n_workers, len(todo)), max_retries, compute, collect)
            elif todo:
                _run_dask(study, todo, dask or "local", n_workers, max_retries, compute, collect)
        summary = summarize(study, [outcomes[i] for i in sorted(outcomes)], collect.failed)
        summary.out = str(folder.path)
        summary.extra["computed"] = collect.computed
        summary.extra["executor"] = "local" if dask is None else f"dask {dask}"
        summary.extra["workers"] = n_workers if dask in (None, "local") else None
        if report:
            _write_outputs(summary, folder)
    return summary


def _import_report() -> None:
    """Import the report's module (and matplotlib); an error shows where the report is written."""
    with contextlib.suppress(Exception):  # raised again, with its message, by _write_outputs
        import shipsim.studies.report  # noqa: F401


def _write_outputs(summary: StudySummary, folder: StudyFolder) -> None:
    """The report (tables, figures, report.html) and ``summary.json`` in the study folder."""
    from shipsim.studies.report import write_report  # matplotlib: only where the report is written

    write_report(summary, folder.path)
    if summary.outcomes:
        from shipsim.studies.gis import write_geopackage

        write_geopackage(summary, folder.path / GEOPACKAGE_FILE)
    write_atomic(folder.path / SUMMARY_FILE, json.dumps(summary.to_json(), indent=2) + "\n")


__all__ = ["GEOPACKAGE_FILE", "SUMMARY_FILE", "ComputeRun", "RunFailure", "run_one", "run_study"]
