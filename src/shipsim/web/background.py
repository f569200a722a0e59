"""Run the server in a background thread of this process (tests, benchmarks, notebooks)."""

from __future__ import annotations

import contextlib
import socket
import threading
import time
from collections.abc import Iterator
from dataclasses import replace

import uvicorn

from shipsim.web.app import create_app
from shipsim.web.runner import LiveFactory
from shipsim.web.settings import ServerSettings


def free_port(host: str = "127.0.0.1") -> int:
    """A TCP port free on ``host`` now."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((host, 0))
        return int(s.getsockname()[1])


@contextlib.contextmanager
def serve_in_thread(
    settings: ServerSettings, *, live_factory: LiveFactory | None = None, startup_timeout_s: float = 30.0
) -> Iterator[str]:
    """Serve ``settings`` (port 0 = a free one, bound here and kept) until the block ends; yields the base URL.

    On exit the server stops the way ``shipsim serve`` does on Ctrl-C (active runs end as interrupted).
    """
    sockets: list[socket.socket] | None = None
    if settings.port == 0:  # bind now and hand the socket over: no other process can take the port meanwhile
        sock = socket.socket(socket.AF_INET6 if ":" in settings.host else socket.AF_INET, socket.SOCK_STREAM)
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        sock.bind((settings.host, 0))
        sockets = [sock]
        settings = replace(settings, port=int(sock.getsockname()[1]))
    app = create_app(settings, live_factory=live_factory)
    config = uvicorn.Config(app, host=settings.host, port=settings.port, log_level="warning", ws="websockets-sansio")
    server = uvicorn.Server(config)
    thread = threading.Thread(target=server.run, kwargs={"sockets": sockets}, name="shipsim-serve", daemon=True)
    thread.start()
    t0 = time.monotonic()
    try:
        while not server.started:
            if not thread.is_alive() or time.monotonic() - t0 > startup_timeout_s:
                raise RuntimeError(f"the server did not start on {settings.host}:{settings.port}")
            time.sleep(0.02)
        yield f"http://{settings.host}:{settings.port}"
    finally:
        server.should_exit = True
        thread.join(timeout=60.0)
        for s in sockets or []:
            s.close()
