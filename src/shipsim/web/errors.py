"""422 answers that name the field and the reason, in one shape for every route.

Body: ``{"success": false, "detail": [{"field": "position.x", "reason": "..."}], "message": "position.x: ..."}``.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

from fastapi import Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from pydantic import ValidationError


class FieldError(Exception):
    """Bad input: one or more ``(field, reason)`` pairs; answered with 422."""

    def __init__(self, errors: Sequence[tuple[str, str]]) -> None:
        super().__init__("; ".join(f"{f}: {r}" for f, r in errors))
        self.errors = list(errors)


def loc_to_field(loc: Iterable[Any], prefix: str = "") -> str:
    """``("body", "position", "x", 2)`` -> ``position.x[2]``."""
    out = prefix
    for part in loc:
        if part == "body" and not out:
            continue
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out or "body"


def _reason(err: dict[str, Any]) -> str:
    if err.get("type") == "json_invalid":
        ctx = err.get("ctx") or {}
        return f"malformed JSON: {ctx.get('error', err.get('msg'))}"
    if err.get("type") == "extra_forbidden":
        return "unknown field"
    if err.get("type") == "missing":
        return "missing field"
    return str(err.get("msg"))


def from_validation_errors(errors: Iterable[dict[str, Any]], prefix: str = "") -> FieldError:
    """pydantic error dicts -> a :class:`FieldError` (loc joined, prefixed by ``prefix``)."""
    out = []
    for e in errors:
        if e.get("type") == "json_invalid":  # its loc is ("body", character position)
            loc = list(e.get("loc", ()))
            where = f" at character {loc[-1]}" if loc and isinstance(loc[-1], int) else ""
            out.append(("body", _reason(e) + where))
        else:
            out.append((loc_to_field(e.get("loc", ()), prefix), _reason(e)))
    return FieldError(out)


def from_pydantic(exc: ValidationError, prefix: str = "", rename: dict[str, str] | None = None) -> FieldError:
    """A pydantic ``ValidationError`` -> :class:`FieldError`; ``rename`` maps first loc parts."""
    errs = []
    for e in exc.errors():
        loc = list(e.get("loc", ()))
        if rename and loc and str(loc[0]) in rename:
            loc[0] = rename[str(loc[0])]
        errs.append({**e, "loc": tuple(loc)})
    return from_validation_errors(errs, prefix)


def field_error_response(exc: FieldError) -> JSONResponse:
    """The 422 answer."""
    return JSONResponse(
        status_code=422,
        content={
            "success": False,
            "detail": [{"field": f, "reason": r} for f, r in exc.errors],
            "message": str(exc),
        },
    )


async def handle_field_error(_: Request, exc: Exception) -> JSONResponse:
    """Exception handler for :class:`FieldError`."""
    assert isinstance(exc, FieldError)
    return field_error_response(exc)


async def handle_request_validation(request: Request, exc: Exception) -> JSONResponse:
    """Exception handler for FastAPI's ``RequestValidationError`` (bad or malformed bodies).

    A body that is not sent as JSON at all (no or another ``Content-Type``, as ``curl -d`` without ``-H``)
    is the monograph's 400 (its Flask backend could not read it); every other bad input is 422.
    """
    assert isinstance(exc, RequestValidationError)
    ctype = request.headers.get("content-type", "")
    whole_body = all(tuple(e.get("loc", ())) == ("body",) for e in exc.errors())
    if whole_body and "json" not in ctype.lower():
        reason = f"the body must be JSON (Content-Type: application/json), got {ctype or 'no Content-Type'}"
        return JSONResponse(
            status_code=400,
            content={"success": False, "detail": [{"field": "Content-Type", "reason": reason}], "message": reason},
        )
    return field_error_response(from_validation_errors(exc.errors()))
