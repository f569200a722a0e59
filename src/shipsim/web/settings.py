"""Settings of the HTTP server (``shipsim serve``): where it binds, where it keeps runs, its limits."""

from __future__ import annotations

import ipaddress
import os
import secrets
from dataclasses import dataclass, replace
from pathlib import Path

from shipsim.errors import InputError

DEFAULT_ORIGIN = (-23.06255, -44.2772)
"""Geographic origin of the viewer's map (lat, lon in degrees): Angra dos Reis, as in the monograph's Venus."""


def is_loopback(host: str) -> bool:
    """True when ``host`` names only this machine (127.0.0.0/8, ::1, localhost)."""
    if host in ("localhost", "localhost.localdomain"):
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


@dataclass(frozen=True)
class ServerSettings:
    """Configuration of one server process.

    ``pace`` is the default pace of runs started without one: simulated seconds per wall-clock second
    (0 = fast time, as fast as the machine goes).  ``max_body_bytes`` bounds every request body (413 above).
    ``max_active`` bounds the runs queued or going (503 above).
    Channel studies (``POST /studies``) run one at a time: ``max_study_runs`` bounds a study's runs (422 above),
    ``max_queued_studies`` the studies waiting behind the running one (503 above), ``study_workers`` the worker
    processes of a study that does not ask for a number (None: one per core).
    ``token`` is required on every route when set; it is generated when the server binds a non-loopback
    address and none is given.
    """

    host: str = "127.0.0.1"
    port: int = 5000
    data_dir: Path = Path("runs")
    token: str | None = None
    pace: float = 20.0
    max_parallel: int = 4
    max_active: int = 32
    max_body_bytes: int = 1_000_000
    origin: tuple[float, float] = DEFAULT_ORIGIN
    base_case: str = "case01"
    snapshot_hz: float = 20.0
    start_timeout_s: float = 15.0
    max_study_runs: int = 5000
    max_queued_studies: int = 8
    study_workers: int | None = None

    def __post_init__(self) -> None:
        if not 0 <= self.port < 65536:
            raise InputError(f"port: {self.port} outside 0..65535 (0 = any free port)")
        if not self.pace >= 0.0:
            raise InputError(f"pace: {self.pace} must be >= 0 (0 = fast time)")
        if self.max_parallel < 1:
            raise InputError(f"max_parallel: {self.max_parallel} must be >= 1")
        if self.max_body_bytes < 1024:
            raise InputError(f"max_body_bytes: {self.max_body_bytes} must be >= 1024")
        if self.max_study_runs < 1:
            raise InputError(f"max_study_runs: {self.max_study_runs} must be >= 1")
        if self.max_queued_studies < 0:
            raise InputError(f"max_queued_studies: {self.max_queued_studies} must be >= 0")
        if self.study_workers is not None and not 1 <= self.study_workers <= (os.cpu_count() or 1):
            raise InputError(f"study_workers: {self.study_workers} outside 1..{os.cpu_count() or 1} (the cores)")
        lat, lon = self.origin
        if not (-90.0 <= lat <= 90.0 and -180.0 <= lon <= 180.0):
            raise InputError(f"origin: ({lat}, {lon}) outside latitude -90..90, longitude -180..180 deg")

    @property
    def needs_token(self) -> bool:
        """Binding anything but loopback requires a token."""
        return not is_loopback(self.host)


def with_token(settings: ServerSettings) -> ServerSettings:
    """The settings with a fresh random token when the bind address needs one and none was given."""
    if settings.needs_token and not settings.token:
        return replace(settings, token=secrets.token_urlsafe(24))
    return settings
