"""``shipsim serve``: the HTTP backend (the monograph's routes and the runs API) and the live viewer."""

from __future__ import annotations

from pathlib import Path

import typer

from shipsim.cli.output import fail
from shipsim.errors import InputError


def register(app: typer.Typer) -> None:
    """Add the ``serve`` command to ``app``."""

    @app.command()
    def serve(
        host: str = typer.Option("127.0.0.1", help="bind address; anything but loopback requires a token"),
        port: int = typer.Option(5000, help="TCP port (the monograph's backend used 5000)"),
        data_dir: Path = typer.Option(Path("runs/serve"), help="folder of the SQLite database and run files"),
        token: str | None = typer.Option(
            None, envvar="SHIPSIM_TOKEN", help="access token (generated and printed when binding non-loopback)"
        ),
        pace: float = typer.Option(20.0, help="default pace: simulated s per wall s (0 = fast time)"),
        max_parallel: int = typer.Option(4, help="runs advancing at once; more wait queued"),
        max_body: int = typer.Option(1_000_000, help="largest request body, bytes (413 above)"),
        origin_lat: float = typer.Option(-23.06255, help="map origin latitude, deg (default Angra dos Reis)"),
        origin_lon: float = typer.Option(-44.2772, help="map origin longitude, deg"),
        base_case: str = typer.Option("case01", help="case whose settings GET /start uses"),
        max_study_runs: int = typer.Option(5000, help="most runs a study may ask for (POST /studies: 422 above)"),
        max_queued_studies: int = typer.Option(
            8, help="studies that may wait behind the running one (POST /studies: 503 above)"),
        study_workers: int | None = typer.Option(
            None, help="worker processes of a study that asks for no number (default: one per core)"),
        warm_up: bool = typer.Option(True, help="compile the simulator at start so the first run starts at once"),
        log_level: str = typer.Option("info", help="uvicorn log level"),
    ) -> None:
        """Serve the API on http://HOST:PORT (OpenAPI docs at /docs) and the viewer at /."""
        import uvicorn

        from shipsim.web.app import create_app
        from shipsim.web.settings import ServerSettings, with_token

        try:
            settings = with_token(
                ServerSettings(
                    host=host,
                    port=port,
                    data_dir=data_dir,
                    token=token,
                    pace=pace,
                    max_parallel=max_parallel,
                    max_body_bytes=max_body,
                    origin=(origin_lat, origin_lon),
                    base_case=base_case,
                    max_study_runs=max_study_runs,
                    max_queued_studies=max_queued_studies,
                    study_workers=study_workers,
                )
            )
        except InputError as exc:
            raise fail(exc) from None
        try:
            app_ = create_app(settings, warm_up=warm_up)
        except InputError as exc:  # e.g. the data folder is in use by another server
            raise fail(exc) from None
        shown = "localhost" if host in ("127.0.0.1", "::1", "0.0.0.0") else host
        url = f"http://{shown}:{port}/"
        if settings.token:
            typer.echo(f"token required on every route; open the viewer at {url}?token={settings.token}")
        else:
            typer.echo(f"viewer: {url}   API docs: {url}docs   data: {data_dir}")
        uvicorn.run(app_, host=host, port=port, log_level=log_level, ws="websockets-sansio")
