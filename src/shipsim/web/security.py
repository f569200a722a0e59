"""ASGI middleware: the request body size limit (413) and the access token (401/403 on every route)."""

from __future__ import annotations

import json
import secrets
from http.cookies import SimpleCookie
from typing import Any
from urllib.parse import parse_qs

Scope = dict[str, Any]
ASGIApp = Any

TOKEN_COOKIE = "shipsim_token"
TOKEN_HEADER = "x-shipsim-token"


async def _json_answer(send: Any, status: int, body: dict[str, Any]) -> None:
    raw = json.dumps(body).encode()
    await send(
        {
            "type": "http.response.start",
            "status": status,
            "headers": [(b"content-type", b"application/json"), (b"content-length", str(len(raw)).encode())],
        }
    )
    await send({"type": "http.response.body", "body": raw})


class BodyLimitMiddleware:
    """Answer 413 when a request body (declared or streamed) is larger than ``max_bytes``."""

    def __init__(self, app: ASGIApp, max_bytes: int) -> None:
        self.app = app
        self.max_bytes = max_bytes

    def _answer(self) -> dict[str, Any]:
        reason = f"request body larger than the limit of {self.max_bytes} bytes"
        return {"success": False, "detail": [{"field": "body", "reason": reason}], "message": f"body: {reason}"}

    async def __call__(self, scope: Scope, receive: Any, send: Any) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        for name, value in scope.get("headers", []):
            if name == b"content-length" and (not value.isdigit() or int(value) > self.max_bytes):
                await _json_answer(send, 413, self._answer())
                return
        # read the body first (bounded), so an oversized stream is answered 413 before any route sees it
        chunks: list[bytes] = []
        received = 0
        more = True
        while more:
            msg = await receive()
            if msg["type"] == "http.disconnect":
                return
            body = msg.get("body", b"")
            received += len(body)
            if received > self.max_bytes:
                await _json_answer(send, 413, self._answer())
                return
            chunks.append(body)
            more = bool(msg.get("more_body", False))
        replayed = False

        async def replay() -> Any:
            nonlocal replayed
            if not replayed:
                replayed = True
                return {"type": "http.request", "body": b"".join(chunks), "more_body": False}
            return await receive()

        await self.app(scope, replay, send)


def presented_token(scope: Scope) -> str | None:
    """The token a request carries: ``Authorization: Bearer``, ``X-Shipsim-Token``, ``?token=`` or the cookie."""
    for name, value in scope.get("headers", []):
        if name == b"authorization" and value[:7].lower() == b"bearer ":
            return str(value[7:].decode("latin-1").strip())
        if name == TOKEN_HEADER.encode():
            return str(value.decode("latin-1").strip())
    qs = parse_qs(scope.get("query_string", b"").decode("latin-1"))
    if qs.get("token"):
        return qs["token"][0]
    for name, value in scope.get("headers", []):
        if name == b"cookie":
            cookie: SimpleCookie = SimpleCookie()
            try:
                cookie.load(value.decode("latin-1"))
            except Exception:  # a malformed cookie header carries no token
                continue
            if TOKEN_COOKIE in cookie:
                return cookie[TOKEN_COOKIE].value
    return None


class TokenMiddleware:
    """When ``token`` is set, every HTTP route and WebSocket requires it (401 without, 403 when wrong)."""

    def __init__(self, app: ASGIApp, token: str | None) -> None:
        self.app = app
        self.token = token

    async def __call__(self, scope: Scope, receive: Any, send: Any) -> None:
        if not self.token or scope["type"] not in ("http", "websocket"):
            await self.app(scope, receive, send)
            return
        given = presented_token(scope)
        if given is not None and secrets.compare_digest(given.encode(), self.token.encode()):
            await self.app(scope, receive, send)
            return
        if scope["type"] == "websocket":
            await send({"type": "websocket.close", "code": 1008})
            return
        status = 401 if given is None else 403
        reason = "a token is required (Authorization: Bearer ..., X-Shipsim-Token or ?token=)"
        if given is not None:
            reason = "the token is wrong"
        await _json_answer(
            send, status, {"success": False, "detail": [{"field": "token", "reason": reason}], "message": reason}
        )


def _host_name(host_header: str) -> str:
    """``127.0.0.1:5000`` -> ``127.0.0.1``; ``[::1]:5000`` -> ``::1``."""
    h = host_header.strip().lower()
    if h.startswith("["):
        return h[1 : h.find("]")] if "]" in h else h
    return h.rsplit(":", 1)[0] if h.count(":") == 1 else h


class BrowserGuardMiddleware:
    """Against other web sites driving the server through a visitor's browser.

    Requests a browser marks ``Sec-Fetch-Site: cross-site`` or ``same-site`` (a page of another port of the
    same host) are refused (403): a page elsewhere cannot make a browser call ``GET /start`` or ``/shutdown``
    here; the viewer's own requests are ``same-origin``, typed addresses ``none``.  When the server is
    loopback-only (no token), the ``Host`` header must name this machine too (DNS rebinding).  HTTP clients
    such as curl or Insomnia send neither header and pass.
    """

    def __init__(self, app: ASGIApp, loopback_only: bool) -> None:
        self.app = app
        self.loopback_only = loopback_only

    async def __call__(self, scope: Scope, receive: Any, send: Any) -> None:
        if scope["type"] not in ("http", "websocket"):
            await self.app(scope, receive, send)
            return
        reason = None
        for name, value in scope.get("headers", []):
            if name == b"sec-fetch-site" and value.strip().lower() in (b"cross-site", b"same-site"):
                # same-site: another port of the same host (browsers ignore ports for sites), not this page
                reason = "browser requests from other sites or ports are refused"
            elif name == b"host" and self.loopback_only:
                from shipsim.web.settings import is_loopback

                if not is_loopback(_host_name(value.decode("latin-1"))):
                    reason = "the Host header does not name this machine (the server is loopback-only)"
        if reason is None:
            await self.app(scope, receive, send)
        elif scope["type"] == "websocket":
            await send({"type": "websocket.close", "code": 1008})
        else:
            await _json_answer(send, 403, {"success": False, "detail": [{"field": "headers", "reason": reason}],
                                           "message": reason})
