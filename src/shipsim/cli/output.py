"""How every ``shipsim`` command reports an error: one ``error: MESSAGE`` on stderr, never hard-wrapped.

A rich Console wraps at 80 columns when stderr is not a terminal, which would cut a path in two in the middle of
a message a user copies it from; ``typer.echo`` writes the message as it is.
"""

from __future__ import annotations

import typer


def fail(exc: BaseException | str, code: int = 2) -> typer.Exit:
    """Print ``error: {exc}`` on stderr, unwrapped; returns the :class:`typer.Exit` (code 2) for the caller to raise."""
    typer.echo(f"error: {exc}", err=True)
    return typer.Exit(code)
