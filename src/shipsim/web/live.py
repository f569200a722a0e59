"""The live side: the WebSocket of a run's state, the viewer page and what it needs.

``WS /ws/runs/{id}``: first a ``hello`` message (the run, its scenario, the track and plotted signals so far,
thinned to one sample per simulated second), then ``state`` messages (the run's snapshot: time, x, y, theta,
u, v, r, rudder, propeller, waypoint, cte, status, progress) while it goes, then one ``end`` message.
"""

from __future__ import annotations

import asyncio
from pathlib import Path
from typing import Any

import pandas as pd
from fastapi import APIRouter, Depends, Request, WebSocket, WebSocketDisconnect
from fastapi.responses import FileResponse, HTMLResponse, JSONResponse, Response
from pydantic import ValidationError

from shipsim.jsonsafe import json_safe
from shipsim.scenario import Waypoint
from shipsim.web.context import ServerContext, ctx
from shipsim.web.errors import from_pydantic
from shipsim.web.runner import TRACK_SPACING_S
from shipsim.web.schemas import GuiWaypoints
from shipsim.web.security import TOKEN_COOKIE

router = APIRouter()
STATIC_DIR = Path(__file__).resolve().parent / "static"
_HISTORY_COLS = ("time", "x", "y", "cte", "rudder", "propeller")


def _stored_history(c: ServerContext, run_id: str) -> dict[str, list[Any]]:
    """The track and plotted signals of an ended run, one sample per simulated second."""
    p = c.store.run_dir(run_id) / "timeseries.parquet"
    if not p.is_file():
        return {k: [] for k in _HISTORY_COLS}
    df = pd.read_parquet(p, columns=[k for k in _HISTORY_COLS])
    if len(df) > 1:
        dt = float(df["time"].iloc[1] - df["time"].iloc[0]) or 0.1
        df = df.iloc[:: max(1, round(TRACK_SPACING_S / dt))]
    return {k: json_safe(df[k].tolist()) for k in _HISTORY_COLS}


@router.websocket("/ws/runs/{run_id}")
async def run_socket(ws: WebSocket, run_id: str) -> None:
    """Stream one run's state (see the module docstring)."""
    c: ServerContext = ws.app.state.ctx
    rec = c.store.get(run_id) if run_id.isalnum() else None
    await ws.accept()
    if rec is None:
        await ws.send_json({"type": "error", "message": f"run {run_id!r} not found"})
        await ws.close(code=1008)
        return
    h = c.manager.get(run_id)
    loop = asyncio.get_running_loop()
    sub = c.manager.subscribe(h, loop) if h is not None else None
    try:
        hello: dict[str, Any] = {"type": "hello", "run": rec.summary(), "scenario": rec.scenario}
        if h is not None and h.active:
            hello["history"] = json_safe(h.history_copy())
            hello["snapshot"] = h.snapshot
            hello["run"].update(status=h.status, progress=h.progress)
        else:  # ended: the stored time series (a fast-time run may have published only once or twice)
            hello["history"] = await asyncio.to_thread(_stored_history, c, run_id)
            if h is not None:
                hello["snapshot"] = h.snapshot
        await ws.send_json(hello)
        if h is None or not h.active:
            fresh = c.store.get(run_id) or rec
            await ws.send_json({"type": "end", "status": fresh.status, "metrics": fresh.metrics, "error": fresh.error})
            await ws.close()
            return
        assert sub is not None
        closed = asyncio.ensure_future(ws.receive())  # notices the client going away
        while True:
            getter = asyncio.ensure_future(sub.queue.get())
            done, _ = await asyncio.wait({getter, closed}, return_when=asyncio.FIRST_COMPLETED)
            if closed in done:
                getter.cancel()
                break
            msg = getter.result()
            await ws.send_json(msg)
            if msg.get("type") == "end":
                closed.cancel()
                await ws.close()
                break
    except (WebSocketDisconnect, RuntimeError):
        pass
    finally:
        if h is not None and sub is not None:
            c.manager.unsubscribe(h, sub)


@router.get("/config", tags=["viewer"], summary="What the viewer needs to know of the server")
def config(c: ServerContext = Depends(ctx)) -> dict[str, Any]:
    """Geographic origin (lat, lon deg), default pace, base case, whether a token is in force."""
    s = c.settings
    return {
        "origin": {"lat": s.origin[0], "lon": s.origin[1]},
        "pace": s.pace,
        "base_case": s.base_case,
        "token_required": bool(s.token),
        "max_body_bytes": s.max_body_bytes,
        "leaflet": (STATIC_DIR / "vendor" / "leaflet" / "leaflet.js").is_file(),
    }


@router.post("/gui/waypoints", tags=["viewer"], summary="The viewer's (dragged) waypoints")
def gui_waypoints(body: GuiWaypoints, c: ServerContext = Depends(ctx)) -> dict[str, Any]:
    """Keep the viewer's waypoints; ``POST /waypoints`` with ``from_gui`` = 1 takes them."""
    wps = []
    for i, w in enumerate(body.waypoints):
        try:
            wps.append(Waypoint(x=w.x, y=w.y, speed=w.speed))
        except ValidationError as exc:
            raise from_pydantic(exc, prefix=f"waypoints[{i}]") from None
    with c.session.lock:
        c.session.gui_waypoints = wps
    return {"success": True, "count": len(wps)}


@router.get("/", include_in_schema=False)
def index(request: Request, c: ServerContext = Depends(ctx)) -> Response:
    """The viewer page."""
    resp = FileResponse(STATIC_DIR / "index.html", media_type="text/html")
    if c.settings.token:  # the token middleware let this request in: keep the token for the page's own requests
        resp.set_cookie(TOKEN_COOKIE, c.settings.token, httponly=True, samesite="strict")
    return resp


@router.get("/docs", include_in_schema=False)
def docs() -> Response:
    """The OpenAPI pages, with Swagger UI served from ``static/vendor`` (``make web``), never from a CDN."""
    from fastapi.openapi.docs import get_swagger_ui_html

    if (STATIC_DIR / "vendor" / "swagger-ui" / "swagger-ui-bundle.js").is_file():
        return get_swagger_ui_html(
            openapi_url="/openapi.json",
            title="shipsim API",
            swagger_js_url="/static/vendor/swagger-ui/swagger-ui-bundle.js",
            swagger_css_url="/static/vendor/swagger-ui/swagger-ui.css",
            swagger_favicon_url="/favicon.ico",
        )
    return HTMLResponse(
        "<!doctype html><title>shipsim API</title><h1>shipsim API</h1><p>The OpenAPI description is at "
        '<a href="/openapi.json">/openapi.json</a>; <code>make web</code> installs the interactive pages.</p>'
    )


@router.get("/favicon.ico", include_in_schema=False)
def favicon() -> Response:
    """No icon."""
    return Response(status_code=204)


def not_found_json(_: Request, exc: Exception) -> JSONResponse:
    """404 in the API's JSON shape."""
    detail = getattr(exc, "detail", None)
    if isinstance(detail, dict):
        return JSONResponse(status_code=getattr(exc, "status_code", 404), content=detail)
    return JSONResponse(
        status_code=getattr(exc, "status_code", 404), content={"success": False, "message": str(detail)}
    )
