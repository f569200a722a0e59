"""The channel studies API (issue 10): queue a study, follow it, fetch its summary, figures, tables, report and map.

``POST /studies`` takes JSON ``{"study": {...}}`` (a study object) or ``{"name": "demo_channel"}`` (a built-in),
with optional ``runs`` (overrides the study's) and ``workers``; or the study file itself as TOML
(``Content-Type: application/toml`` or ``text/plain``; ``?runs=`` and ``?workers=``).  It validates the study
(422 naming the field, ``study.channel.width``), answers 201 at once and runs it in the background
(:mod:`shipsim.web.study_runner`, one at a time) into ``<data_dir>/studies/<id>/``.
``GET /studies``, ``GET /studies/{id}`` (status, progress, the summary once finished),
``GET /studies/{id}/figures/{name}``, ``/tables/{name}?format=csv|parquet``, ``/report``, ``/geometry``.
``POST /studies/{id}/stop`` ends a queued or running study (``stopped``, its stored runs kept: ``shipsim study
--resume`` on its folder continues it); ``DELETE /studies/{id}`` removes a study that is not active (its row and
folder; 409 while it is queued or running).

A study names its vessel and environments by built-in names only: no route takes a file path.
"""

from __future__ import annotations

import itertools
import json
import math
import os
import re
import tomllib
from pathlib import Path
from typing import TYPE_CHECKING, Any

from fastapi import APIRouter, Depends, HTTPException, Query, Request
from fastapi.responses import FileResponse, JSONResponse, Response
from pydantic import ValidationError
from starlette.concurrency import run_in_threadpool

from shipsim.jsonsafe import json_safe
from shipsim.status import RunStatus
from shipsim.web import catalog
from shipsim.web.context import ServerContext, ctx
from shipsim.web.errors import FieldError, from_pydantic
from shipsim.web.runner import ServerBusyError
from shipsim.web.schemas import StudyCreate
from shipsim.web.store import StudyRecord
from shipsim.web.study_child import GEOMETRY_FILE
from shipsim.web.study_runner import stored_runs

if TYPE_CHECKING:
    from shipsim.studies.config import Study

router = APIRouter(tags=["studies"])

FIGURES = ("tracks", "width", "excursions", "contact")
"""The figures of a finished study (``shipsim.studies.report.FIGURES``), PNG."""
TABLES = ("runs", "bins", "bins_by_condition")
"""The tables of a finished study, CSV and Parquet."""
SUMMARY_FILE = "summary.json"
REPORT_FILE = "report.html"
MAX_BINS = 20_000
"""Most chainage bins (centreline length / bin_m) a server study may have: each run keeps a row per bin."""
TOML_TYPES = ("application/toml", "application/x-toml", "text/toml", "text/x-toml", "text/plain")

_ID = re.compile(r"^[A-Za-z0-9_-]{1,64}$")


# ---- validation ------------------------------------------------------------------------------------------


def _cores() -> int:
    return os.cpu_count() or 1


def _decode(raw: bytes) -> str:
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError:
        raise FieldError([("body", "not UTF-8 text")]) from None


def _no_constant(name: str) -> float:
    raise ValueError(f"{name} is not a JSON number")


def _parse_json(raw: bytes) -> Any:
    try:
        return json.loads(_decode(raw), parse_constant=_no_constant)
    except ValueError as exc:  # JSONDecodeError too
        raise FieldError([("body", f"malformed JSON: {exc}")]) from None


def _builtin_study(name: str) -> dict[str, Any]:
    """A built-in study by name (never a path) as a study object."""
    from shipsim.studies.config import builtin_studies, load_study

    names = builtin_studies()
    if name not in names:
        raise FieldError([("name", f"{name!r} is not a built-in study ({', '.join(names) or 'none'})")])
    doc: dict[str, Any] = load_study(name).model_dump(mode="json")
    return doc


def check_study(data: Any, *, runs: int | None, max_runs: int) -> Study:
    """Validate a study object (``runs`` replacing its own): the model's checks, built-in names only, speeds
    within the vessel's range, at most ``max_runs`` runs and :data:`MAX_BINS` bins, run 0 buildable.

    Returns the :class:`~shipsim.studies.config.Study`; :class:`FieldError` naming ``study.<field>`` otherwise.
    """
    from shipsim.studies.config import Study
    from shipsim.studies.plan import run_scenario

    if not isinstance(data, dict):
        raise FieldError([("study", "must be an object (a study, as a study file holds)")])
    if runs is not None:
        data = {**data, "runs": runs}
    try:
        study = Study.model_validate(data)
    except ValidationError as exc:
        raise from_pydantic(exc, prefix="study") from None
    errors: list[tuple[str, str]] = []
    if study.runs > max_runs:
        errors.append(("study.runs", f"{study.runs} runs; this server runs at most {max_runs} in a study"))
    vessels = catalog.vessel_names()
    if study.vessel not in vessels:
        errors.append(("study.vessel", f"{study.vessel!r} is not a built-in vessel ({', '.join(vessels)})"))
    envs = catalog.environment_names()
    for i, cond in enumerate(study.conditions):
        if cond.environment is not None and cond.environment not in envs:
            errors.append((f"study.conditions[{i}].environment",
                           f"{cond.environment!r} is not a built-in environment ({', '.join(envs)})"))
    pts = study.channel.centreline
    length = sum(math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in itertools.pairwise(pts))
    if length / study.bin_m > MAX_BINS:
        errors.append(("study.bin_m", f"{study.bin_m:g} m bins over a {length:.0f} m centreline are "
                                      f"{length / study.bin_m:.0f} bins; at most {MAX_BINS}"))
    if not errors:
        _, top = catalog.speed_range(study.vessel)
        ch = study.channel
        speeds = [("study.channel.speed", ch.speed)] if ch.speed is not None else [
            (f"study.channel.speeds[{i}]", v) for i, v in enumerate(ch.speeds or [])]
        if study.start.u is not None:
            speeds.append(("study.start.u", study.start.u))
        for where, v in speeds:
            if v is not None and v > top:
                errors.append((where, f"{v} m/s is above {study.vessel}'s top speed, {top} m/s"))
    if errors:
        raise FieldError(errors)
    try:
        run_scenario(study, 0)
    except Exception as exc:  # the study is valid but its runs cannot be built
        raise FieldError([("study", f"its first run cannot be built: {exc}")]) from None
    return study


async def _study_request(request: Request, runs_q: int | None, workers_q: int | None
                         ) -> tuple[Any, str, int | None, int | None]:
    """The body of ``POST /studies``: (study object, source, runs, workers)."""
    raw = await request.body()
    ctype = request.headers.get("content-type", "").split(";")[0].strip().lower()
    if "json" in ctype:
        if runs_q is not None or workers_q is not None:
            raise FieldError([("query", "with a JSON body, give runs and workers in the body")])
        try:
            body = StudyCreate.model_validate(_parse_json(raw))
        except ValidationError as exc:
            raise from_pydantic(exc) from None
        if (body.study is None) == (body.name is None):
            raise FieldError([("study", "give exactly one of study (a study object) and name (a built-in study)")])
        if body.name is not None:
            return _builtin_study(body.name), f"builtin:{body.name}", body.runs, body.workers
        return body.study, "study", body.runs, body.workers
    if ctype in TOML_TYPES:
        try:
            data = tomllib.loads(_decode(raw))
        except tomllib.TOMLDecodeError as exc:
            raise FieldError([("body", f"malformed TOML: {exc}")]) from None
        return data, "toml", runs_q, workers_q
    reason = (f"the body must be a study as JSON (application/json) or TOML (application/toml, text/plain), "
              f"got {ctype or 'no Content-Type'}")
    raise HTTPException(status_code=415, detail={"success": False, "detail": [{"field": "Content-Type",
                                                                                "reason": reason}],
                                                 "message": reason})


# ---- views -----------------------------------------------------------------------------------------------


def _not_found(what: str, name: str) -> HTTPException:
    return HTTPException(status_code=404, detail={"success": False, "message": f"{what} {name!r} not found"})


def _record(c: ServerContext, study_id: str) -> StudyRecord:
    rec = c.store.get_study(study_id) if _ID.match(study_id) else None
    if rec is None:
        raise _not_found("study", study_id)
    return rec


def _stored(c: ServerContext, rec: StudyRecord) -> int:
    if rec.stored is not None:
        return rec.stored
    folder = c.store.study_dir(rec.id)
    return stored_runs(folder) if folder.is_dir() else 0


def study_summary(c: ServerContext, rec: StudyRecord) -> dict[str, Any]:
    """The fields of ``GET /studies`` (no study body, no summary)."""
    stored = _stored(c, rec)
    return {
        "id": rec.id, "name": rec.name, "source": rec.source, "status": rec.status.value, "runs": rec.runs,
        "workers": rec.workers, "stored": stored, "progress": min(1.0, stored / rec.runs) if rec.runs else 0.0,
        "created": rec.created, "updated": rec.updated, "error": rec.error, "url": f"/studies/{rec.id}",
    }


def _summary(c: ServerContext, rec: StudyRecord) -> dict[str, Any] | None:
    """The stored summary (``shipsim study --json``'s object); ``out`` is the folder relative to the data folder."""
    path = c.store.study_dir(rec.id) / SUMMARY_FILE
    if not path.is_file():
        return None
    summary: dict[str, Any] = json.loads(path.read_text(encoding="utf-8"))
    summary["out"] = f"studies/{rec.id}"
    return summary


def study_view(c: ServerContext, rec: StudyRecord) -> dict[str, Any]:
    """``GET /studies/{id}``."""
    out = study_summary(c, rec)
    if rec.status is RunStatus.QUEUED:
        out["queue_position"] = c.studies.queue_position(rec.id)
    out["study"] = rec.study
    out["summary"] = _summary(c, rec) if rec.status is RunStatus.FINISHED else None
    if out["summary"] is not None:
        base = f"/studies/{rec.id}"
        out["figures"] = {n: f"{base}/figures/{n}" for n in FIGURES}
        out["tables"] = {n: {f: f"{base}/tables/{n}?format={f}" for f in ("csv", "parquet")} for n in TABLES}
        out["report"] = f"{base}/report"
        out["geometry"] = f"{base}/geometry"
    return json_safe(out)  # type: ignore[no-any-return]


def _output(c: ServerContext, rec: StudyRecord, name: str) -> Path:
    """A file a finished study wrote (409 while it goes, 404 when it is not there)."""
    if rec.status.active:
        raise HTTPException(status_code=409, detail={
            "success": False, "message": f"study {rec.id!r} is {rec.status.value}: its outputs come when it ends"})
    path = c.store.study_dir(rec.id) / name
    if not path.is_file():
        raise HTTPException(status_code=404, detail={
            "success": False, "message": f"study {rec.id!r} ({rec.status.value}) has no {name}"})
    return path


# ---- routes ----------------------------------------------------------------------------------------------


@router.post("/studies", status_code=201, summary="Queue a channel study (a study object, a built-in, or TOML)")
async def create_study(
    request: Request,
    c: ServerContext = Depends(ctx),
    runs: int | None = Query(None, ge=1, description="TOML body only: overrides the study's runs"),
    workers: int | None = Query(None, ge=1, description="TOML body only: worker processes"),
) -> JSONResponse:
    """Validate the study and queue it; answers at once with its id (poll ``GET /studies/{id}``)."""
    data, source, n_runs, n_workers = await _study_request(request, runs, workers)
    query = "query." if source == "toml" else ""
    if n_workers is not None and n_workers > _cores():
        raise FieldError([(f"{query}workers", f"{n_workers} workers; this machine has {_cores()} cores")])
    if n_runs is not None and n_runs > c.settings.max_study_runs:
        raise FieldError([(f"{query}runs", f"{n_runs} runs; this server runs at most {c.settings.max_study_runs}")])
    # off the event loop: the first study loads the study code, and run 0's scenario is built
    study = await run_in_threadpool(check_study, data, runs=n_runs, max_runs=c.settings.max_study_runs)
    n = n_workers or c.settings.study_workers or _cores()
    try:
        study_id = await run_in_threadpool(c.studies.submit, study.model_dump(mode="json"), source=source,
                                           workers=min(n, study.runs))
    except ServerBusyError as exc:
        raise HTTPException(status_code=503, detail={"success": False, "message": str(exc)}) from None
    rec = c.store.get_study(study_id)
    status = rec.status.value if rec is not None else RunStatus.QUEUED.value
    return JSONResponse(status_code=201, content={"id": study_id, "status": status, "url": f"/studies/{study_id}"})


@router.get("/studies", summary="List studies, newest first")
def list_studies(c: ServerContext = Depends(ctx), limit: int = Query(200, ge=1, le=10000)) -> list[dict[str, Any]]:
    """Every stored study (this server's and earlier ones'): status and progress."""
    return [json_safe(study_summary(c, rec)) for rec in c.store.list_studies(limit)]


@router.get("/studies/{study_id}", summary="One study: status, progress, and its summary once finished")
def get_study(study_id: str, c: ServerContext = Depends(ctx)) -> dict[str, Any]:
    """Status (queued, running, finished, error, interrupted), progress (stored runs / runs), the study, and once
    finished the summary (``shipsim study --json``'s object) and the addresses of its outputs."""
    return study_view(c, _record(c, study_id))


@router.post("/studies/{study_id}/stop", summary="End a queued or running study (status stopped)")
async def stop_study(study_id: str, c: ServerContext = Depends(ctx)) -> dict[str, Any]:
    """The study leaves the queue, or its processes are ended (SIGTERM, SIGKILL after a grace); its stored runs stay.
    Answers once it has ended (409 when it is not active)."""
    rec = _record(c, study_id)
    if not rec.status.active or not await run_in_threadpool(c.studies.stop, rec.id):
        raise HTTPException(status_code=409, detail={
            "success": False, "message": f"study {rec.id!r} is {rec.status.value}: there is nothing to stop"})
    rec = await run_in_threadpool(_wait_final, c, rec.id)
    return study_view(c, rec)


def _wait_final(c: ServerContext, study_id: str, timeout_s: float = 30.0) -> StudyRecord:
    """The study's record once its status is final (or after ``timeout_s``)."""
    import time

    end = time.monotonic() + timeout_s
    while True:
        rec = _record(c, study_id)
        if not rec.status.active or time.monotonic() > end:
            return rec
        time.sleep(0.05)


@router.delete("/studies/{study_id}", summary="Delete a study that is not active (its row and folder)")
def delete_study(study_id: str, c: ServerContext = Depends(ctx)) -> dict[str, Any]:
    """409 while it is queued or running (stop it first)."""
    rec = _record(c, study_id)
    if rec.status.active:
        raise HTTPException(status_code=409, detail={
            "success": False, "message": f"study {rec.id!r} is {rec.status.value}: stop it first "
                                         f"(POST /studies/{rec.id}/stop)"})
    c.store.delete_study(rec.id)
    return {"success": True, "id": rec.id, "deleted": True}


@router.get("/studies/{study_id}/figures/{name}", summary="One of a finished study's figures (PNG)")
def study_figure(study_id: str, name: str, c: ServerContext = Depends(ctx)) -> FileResponse:
    """``name``: ``tracks``, ``width``, ``excursions`` or ``contact`` (``.png`` may be added)."""
    rec = _record(c, study_id)
    stem = name.removesuffix(".png")
    if stem not in FIGURES:
        raise _not_found("figure", name)
    return FileResponse(_output(c, rec, f"{stem}.png"), media_type="image/png")


@router.get("/studies/{study_id}/tables/{name}", summary="One of a finished study's tables (CSV or Parquet)")
def study_table(
    study_id: str, name: str, c: ServerContext = Depends(ctx), format: str = Query("csv", pattern="^(csv|parquet)$")
) -> FileResponse:
    """``name``: ``runs`` (one row per run), ``bins`` (per chainage bin) or ``bins_by_condition``."""
    rec = _record(c, study_id)
    if name not in TABLES:
        raise _not_found("table", name)
    media = "text/csv" if format == "csv" else "application/vnd.apache.parquet"
    return FileResponse(_output(c, rec, f"{name}.{format}"), media_type=media,
                        filename=f"study-{rec.id}-{name}.{format}")


@router.get("/studies/{study_id}/report", summary="A finished study's report.html")
def study_report(study_id: str, c: ServerContext = Depends(ctx)) -> FileResponse:
    """The self-contained report page (figures embedded)."""
    return FileResponse(_output(c, _record(c, study_id), REPORT_FILE), media_type="text/html")


@router.get("/studies/{study_id}/geometry", summary="A finished study's map: channel, tracks, envelopes")
def study_geometry(
    study_id: str, c: ServerContext = Depends(ctx),
    max_tracks: int | None = Query(None, ge=0, le=100_000, description="keep at most this many tracks, evenly"),
) -> Response:
    """m, earth frame (x east, y north): ``centreline``, ``edges`` (port, starboard), ``tracks`` (one per
    completed run: index, condition, status, contact, x, y), ``envelopes`` (``port_p95``, ``stbd_p95``,
    ``port_p99``, ``stbd_p99`` polylines; null where no run reached a bin)."""
    path = _output(c, _record(c, study_id), GEOMETRY_FILE)
    if max_tracks is None:
        return FileResponse(path, media_type="application/json")
    geo = json.loads(path.read_text(encoding="utf-8"))
    tracks = geo.get("tracks", [])
    geo["tracks_total"] = len(tracks)
    if len(tracks) > max_tracks:
        step = len(tracks) / max_tracks if max_tracks else 0.0
        geo["tracks"] = [tracks[int(i * step)] for i in range(max_tracks)]
    return Response(json.dumps(geo), media_type="application/json")
