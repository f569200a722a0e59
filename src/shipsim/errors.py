"""shipsim's exception classes.  Messages name the field and the allowed range."""

from __future__ import annotations


class ShipsimError(Exception):
    """Base class of every error shipsim raises on purpose."""


class ConfigError(ShipsimError, ValueError):
    """A vessel, environment or scenario file (or API body) is invalid; the message names the field."""


class UnknownNameError(ConfigError, KeyError):
    """A vessel, environment or case name that is not built in and is not a file."""

    def __str__(self) -> str:  # KeyError quotes its message; keep it readable
        return str(self.args[0]) if self.args else ""


class InputError(ShipsimError, ValueError):
    """A command or argument outside its allowed range (non-finite, negative dt, ...)."""


class SimulationDivergedError(ShipsimError, RuntimeError):
    """The integration produced NaN or left the physical bounds; the run stops with what it computed."""
