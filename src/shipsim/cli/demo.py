"""``shipsim demo``: the main job on the built-in default (what ``make demo`` runs)."""

from __future__ import annotations

import typer


def register(app: typer.Typer) -> None:
    """Add the ``demo`` command to ``app``."""

    @app.command()
    def demo() -> None:
        """Run the built-in default job and print its table."""
        typer.echo("shipsim demo: nothing is built yet")
