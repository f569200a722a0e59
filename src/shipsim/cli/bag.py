"""``shipsim bag info|export PATH``: summarise a rosbag2 bag or write its topics as CSV."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from shipsim.errors import ShipsimError


def register(app: typer.Typer) -> None:
    """Add the ``bag`` command group to ``app``."""
    bag = typer.Typer(help="Inspect rosbag2 bags (MCAP or sqlite3) written by shipsim or by ROS 2.",
                      no_args_is_help=True)

    @bag.command("info")
    def info(path: Path,
             as_json: Annotated[bool, typer.Option("--json", help="print a JSON object")] = False) -> None:
        """Print a bag's storage, version, duration, message count and topics."""
        from shipsim.record import bag_info
        try:
            s = bag_info(path)
        except ShipsimError as exc:
            typer.echo(f"error: {exc}", err=True)
            raise typer.Exit(2) from exc
        if as_json:
            typer.echo(json.dumps(s.to_dict(), indent=2))
            return
        typer.echo(f"Files:      {s.path}\nStorage:    {s.storage} (metadata version {s.version})\n"
                   f"Duration:   {s.duration_s:.3f} s\nMessages:   {s.count}\nTopics:")
        for t in s.topics:
            typer.echo(f"  {t.topic:<26} {t.msgtype:<40} {t.count:>7}  {t.rihs01[:19]}…")

    @bag.command("export")
    def export(path: Path,
               out: Annotated[Path, typer.Option("--out", "-o", help="folder for the CSV files")] = Path("bag_csv"),
               topic: Annotated[list[str] | None, typer.Option("--topic", "-t", help="topic(s); default all")] = None,
               ) -> None:
        """Write one CSV per topic (t_ns, then the fields flattened with dots)."""
        from shipsim.record import export_csv
        try:
            files = export_csv(path, out, topic or None)
        except ShipsimError as exc:
            typer.echo(f"error: {exc}", err=True)
            raise typer.Exit(2) from exc
        for f in files:
            typer.echo(str(f))

    app.add_typer(bag, name="bag")
