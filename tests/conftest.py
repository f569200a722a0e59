"""What a test needs that the package does not: optional modules, the shared reference file, Debian's chromium.

One rule for all three (:func:`missing`): outside CI a test whose prerequisite is missing is skipped, saying
what is missing and how to get it; in CI (the environment variable ``CI`` set, as ``CI=true bash .ci/run``
does, where ``make test`` installs everything and the clone has ``shared/`` beside it) it fails instead, so a
prerequisite lost in CI is seen rather than silently skipped.

- ``@pytest.mark.requires("shipmmg.mmg_3dof", ...)`` (declared in pyproject's markers): the test needs these
  importable modules;
- the ``seed_cases`` fixture: ``seed_cases.json`` parsed, from ``$SHIPSIM_REFERENCE_DIR`` or else
  ``../shared/reference/`` beside the repository;
- the ``chromium`` fixture: the path of Debian's chromium (``make browser`` installs it).
"""

from __future__ import annotations

import importlib
import json
import os
from pathlib import Path
from typing import Any, NoReturn

import pytest

REPO = Path(__file__).resolve().parents[1]
REFERENCE_ENV = "SHIPSIM_REFERENCE_DIR"
CHROMIUM = Path("/usr/bin/chromium")


def in_ci() -> bool:
    """True when the environment variable ``CI`` is set to anything but empty, 0, false or no."""
    return os.environ.get("CI", "").strip().lower() not in ("", "0", "false", "no")


def missing(what: str) -> NoReturn:
    """A test's prerequisite is missing: a failure in CI, a skip elsewhere; ``what`` says what and where."""
    if in_ci():
        pytest.fail(f"{what} (CI is set: a missing prerequisite is a failure, not a skip)", pytrace=False)
    pytest.skip(what)


def reference_dir() -> Path:
    """``$SHIPSIM_REFERENCE_DIR``, or ``shared/reference`` beside the repository (``../shared/reference``)."""
    env = os.environ.get(REFERENCE_ENV)
    return Path(env) if env else REPO.parent / "shared" / "reference"


@pytest.hookimpl(tryfirst=True)
def pytest_runtest_setup(item: pytest.Item) -> None:
    """``@pytest.mark.requires(...)``: before the test's fixtures, import each module it names."""
    for mark in item.iter_markers(name="requires"):
        for module in mark.args:
            problem = _import_problem(module)
            if problem:
                missing(f"optional module {module} is not importable ({problem}): pip install -e '.[dev]' installs it")


def _import_problem(module: str) -> str | None:
    """Why ``module`` cannot be imported, or None when it can."""
    try:
        importlib.import_module(module)
    except ImportError as err:
        return str(err)
    return None


@pytest.fixture(scope="session")
def seed_cases() -> dict[str, Any]:
    """The transcribed monograph data, ``seed_cases.json``, parsed."""
    path = reference_dir() / "seed_cases.json"
    if not path.is_file():
        missing(f"reference file {path} not found (looked in {REFERENCE_ENV} if set, else ../shared/reference "
                f"beside the repository {REPO})")
    data: dict[str, Any] = json.loads(path.read_text(encoding="utf-8"))
    return data


@pytest.fixture(scope="session")
def chromium() -> Path:
    """Debian's chromium, for the viewer's end-to-end tests."""
    if not CHROMIUM.exists():
        missing(f"Debian chromium missing at {CHROMIUM}: `make browser` installs it")
    return CHROMIUM
