"""Where the built-in vessel, environment and case files live, and name-or-path resolution.

Built-ins are the TOML files in the repository's top-level ``vessels/``, ``environments/`` and ``cases/``
folders (``SHIPSIM_DATA`` may point to another folder holding the same three sub-folders).
"""

from __future__ import annotations

import os
import tomllib
from pathlib import Path
from typing import Any, Literal, TypeVar

from pydantic import BaseModel, ValidationError

from shipsim.errors import ConfigError, UnknownNameError

Kind = Literal["vessels", "environments", "cases"]


def data_root() -> Path:
    """The folder that holds ``vessels/``, ``environments/`` and ``cases/``."""
    env = os.environ.get("SHIPSIM_DATA")
    if env:
        return Path(env)
    return Path(__file__).resolve().parents[2]


def builtin_dir(kind: Kind) -> Path:
    """The folder of built-in files of one kind."""
    return data_root() / kind


def builtin_names(kind: Kind) -> list[str]:
    """Sorted names (file stems) of the built-in files of one kind."""
    d = builtin_dir(kind)
    return sorted(p.stem for p in d.glob("*.toml")) if d.is_dir() else []


def resolve(kind: Kind, name_or_path: str | os.PathLike[str]) -> Path:
    """A built-in name (``tanker_l186``) or a path to a TOML file -> the file's path.

    Raises :class:`UnknownNameError` naming the built-ins when it is neither.
    """
    p = Path(name_or_path)
    if p.suffix == ".toml" and p.is_file():
        return p
    candidate = builtin_dir(kind) / f"{name_or_path}.toml"
    if candidate.is_file():
        return candidate
    singular = kind[:-1]
    raise UnknownNameError(
        f"{singular} {str(name_or_path)!r} is neither a built-in {singular} ({', '.join(builtin_names(kind))}) "
        f"nor a .toml file"
    )


M = TypeVar("M", bound=BaseModel)


def validate(model: type[M], data: Any, what: str, source: str) -> M:
    """Validate ``data`` into ``model``; :class:`ConfigError` names every bad or unknown field of ``source``."""
    try:
        return model.model_validate(data)
    except ValidationError as err:
        lines = [f"invalid {what} {source}:"]
        for e in err.errors():
            lines.append(f"  {'.'.join(str(p) for p in e['loc']) or '(root)'}: {e['msg']}")
        raise ConfigError("\n".join(lines)) from None


def read_toml(path: Path, what: str) -> dict[str, Any]:
    """Parse a TOML file; :class:`ConfigError` when it is not valid TOML."""
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as err:
        raise ConfigError(f"{what} file {path} is not valid TOML: {err}") from None
