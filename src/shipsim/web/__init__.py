"""HTTP backend and live viewer: the monograph's routes (section 5.5.3, appendix E.1), a REST API for many
runs persisted in SQLite, a WebSocket of the live state, and the static viewer page (``shipsim serve``)."""

from shipsim.web.app import create_app
from shipsim.web.settings import ServerSettings

__all__ = ["ServerSettings", "create_app"]
