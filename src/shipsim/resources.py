"""Where the built-in vessel, environment, case and study files live, and name-or-path resolution.

Built-ins are package data, read through :mod:`importlib.resources`: the TOML files in
``shipsim/data/vessels/``, ``shipsim/data/environments/``, ``shipsim/data/cases/`` and ``shipsim/data/studies/``
(in the repository ``src/shipsim/data/``; a wheel ships them).  ``SHIPSIM_DATA`` may name a folder of your own
that holds the same sub-folders: it is searched first, so a file there takes the place of the built-in of the
same name, and the names listed are the union of both.
"""

from __future__ import annotations

import os
import tomllib
from importlib import resources as _resources
from pathlib import Path
from typing import Any, Literal, TypeVar

from pydantic import BaseModel, ValidationError

from shipsim.errors import ConfigError, UnknownNameError

Kind = Literal["vessels", "environments", "cases", "studies"]

ENV_VAR = "SHIPSIM_DATA"
"""Environment variable naming a folder of your own (with ``vessels/``, ``cases/``, ... in it), searched first."""


def data_root() -> Path:
    """The package's folder of built-in files (``shipsim/data``), which holds one sub-folder per kind.

    Raises :class:`ConfigError` when shipsim is imported from an archive (a zip), where the files have no path.
    """
    root = _resources.files("shipsim") / "data"
    if not isinstance(root, Path):
        raise ConfigError(
            f"shipsim's built-in files ({root}) are inside an archive, not on the file system: "
            "install shipsim with pip (unpacked) to use its built-in vessels, environments and cases"
        )
    return root


def user_root() -> Path | None:
    """The folder ``SHIPSIM_DATA`` names, or None when it is unset or empty."""
    env = os.environ.get(ENV_VAR)
    return Path(env) if env else None


def builtin_dir(kind: Kind) -> Path:
    """The package's folder of built-in files of one kind (it may not exist, e.g. for a kind with none yet)."""
    return data_root() / kind


def search_dirs(kind: Kind) -> list[Path]:
    """The folders searched for files of one kind, in order: ``$SHIPSIM_DATA/KIND`` (when set), then the package's."""
    user = user_root()
    return ([user / kind] if user is not None else []) + [builtin_dir(kind)]


def _searched(kind: Kind) -> str:
    return ", ".join(str(d) for d in search_dirs(kind))


def builtin_names(kind: Kind, *, required: bool = False) -> list[str]:
    """Sorted names (file stems) of the built-in files of one kind: the union over :func:`search_dirs`.

    With ``required=True`` (a caller that lists the built-ins, such as ``shipsim cases``), no file found raises
    :class:`ConfigError` naming the folders searched.
    """
    names: set[str] = set()
    for d in search_dirs(kind):
        if d.is_dir():
            names.update(p.stem for p in d.glob("*.toml") if p.is_file())
    if required and not names:
        raise ConfigError(
            f"no built-in {kind} found: searched {_searched(kind)} "
            f"(a broken install? {ENV_VAR} may name a folder holding {kind}/)"
        )
    return sorted(names)


def resolve(kind: Kind, name_or_path: str | os.PathLike[str]) -> Path:
    """A built-in name (``tanker_l186``) or a path to a TOML file -> the file's path.

    A name is looked up in :func:`search_dirs` in order (``SHIPSIM_DATA`` first).  Raises
    :class:`UnknownNameError` naming the built-ins when it is neither, and the folders searched when there are
    no built-ins at all.
    """
    p = Path(name_or_path)
    if p.suffix == ".toml" and p.is_file():
        return p
    name = str(name_or_path)
    if name and "/" not in name and os.sep not in name:
        for d in search_dirs(kind):
            candidate = d / f"{name}.toml"
            if candidate.is_file():
                return candidate
    singular = kind[:-1]
    names = builtin_names(kind)
    known = f"({', '.join(names)})" if names else f"(none found: searched {_searched(kind)})"
    raise UnknownNameError(f"{singular} {name!r} is neither a built-in {singular} {known} nor a .toml file")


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
