"""HTTP backend and live viewer: the monograph's routes (section 5.5.3, appendix E.1), a REST API for many
runs persisted in SQLite, channel studies, a WebSocket of the live state, and the static viewer page
(``shipsim serve``).

``create_app`` and ``ServerSettings`` are loaded on first use, so that a process that needs only a small part of
the package (the study process, :mod:`shipsim.web.study_child`) does not import the web application.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from shipsim.web.app import create_app
    from shipsim.web.settings import ServerSettings


def __getattr__(name: str) -> Any:
    if name == "create_app":
        from shipsim.web.app import create_app

        return create_app
    if name == "ServerSettings":
        from shipsim.web.settings import ServerSettings

        return ServerSettings
    raise AttributeError(f"module 'shipsim.web' has no attribute {name!r}")


__all__ = ["ServerSettings", "create_app"]
