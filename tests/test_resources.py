"""Built-in files: package data through importlib.resources, SHIPSIM_DATA searched first, clear errors when the
built-ins are missing (a broken install) that say where shipsim looked."""

from __future__ import annotations

from importlib import resources as importlib_resources
from pathlib import Path

import pytest
from typer.testing import CliRunner

from shipsim import resources
from shipsim.cli import app
from shipsim.errors import ConfigError, UnknownNameError
from shipsim.scenario import builtin_cases, load_scenario

runner = CliRunner()


def test_builtins_are_package_data() -> None:
    root = resources.data_root()
    assert root == Path(str(importlib_resources.files("shipsim"))) / "data"
    assert resources.builtin_dir("vessels") == root / "vessels"
    assert resources.resolve("vessels", "kvlcc2") == root / "vessels" / "kvlcc2.toml"
    assert resources.builtin_names("environments") == ["calm", "case11", "main"]
    assert "demo_channel" in resources.builtin_names("studies")


def test_shipsim_data_is_searched_first_and_names_are_the_union(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    own = tmp_path / "mydata"
    (own / "cases").mkdir(parents=True)
    case03 = resources.resolve("cases", "case03").read_text(encoding="utf-8")
    (own / "cases" / "case03.toml").write_text(case03.replace('name = "case03"', 'name = "my_case03"'))
    (own / "cases" / "harbour.toml").write_text(case03)
    monkeypatch.setenv("SHIPSIM_DATA", str(own))
    assert resources.search_dirs("cases") == [own / "cases", resources.builtin_dir("cases")]
    assert builtin_cases() == sorted([f"case{i:02d}" for i in range(1, 12)] + ["harbour"])
    assert resources.resolve("cases", "case03") == own / "cases" / "case03.toml"
    assert resources.resolve("cases", "case04") == resources.builtin_dir("cases") / "case04.toml"
    assert load_scenario("case03").name == "my_case03"
    assert resources.resolve("vessels", "kvlcc2") == resources.builtin_dir("vessels") / "kvlcc2.toml"  # no vessels/


def _hide_builtins(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """Point the package's data folder at an empty folder: what a wheel without its package data looks like."""
    empty = tmp_path / "site-packages" / "shipsim" / "data"
    empty.mkdir(parents=True)
    monkeypatch.setattr(resources, "data_root", lambda: empty)
    monkeypatch.delenv("SHIPSIM_DATA", raising=False)
    return empty


def test_no_builtins_is_an_error_naming_the_folders_searched(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    empty = _hide_builtins(tmp_path, monkeypatch)
    with pytest.raises(ConfigError, match="no built-in cases found") as err:
        builtin_cases()
    assert str(empty / "cases") in str(err.value)
    with pytest.raises(UnknownNameError) as err2:
        resources.resolve("vessels", "kvlcc2")
    assert str(empty / "vessels") in str(err2.value)
    own = tmp_path / "mydata"
    monkeypatch.setenv("SHIPSIM_DATA", str(own))
    with pytest.raises(ConfigError) as err:
        builtin_cases()
    assert f"{own / 'cases'}, {empty / 'cases'}" in str(err.value)


def test_cases_command_without_builtins_exits_2_naming_the_folders(tmp_path: Path,
                                                                   monkeypatch: pytest.MonkeyPatch) -> None:
    """Before: a wheel without its data printed {"cases": []} and exited 0."""
    empty = _hide_builtins(tmp_path, monkeypatch)
    res = runner.invoke(app, ["cases", "--runs", "1", "--json"])
    assert res.exit_code == 2
    assert res.stdout == ""
    assert res.stderr.strip() == (
        f"error: no built-in cases found: searched {empty / 'cases'} "
        "(a broken install? SHIPSIM_DATA may name a folder holding cases/)"
    )
    res = runner.invoke(app, ["maneuver", "turning", "--vessel", "kvlcc2", "--json"])
    assert res.exit_code == 2 and str(empty / "vessels") in res.stderr
    res = runner.invoke(app, ["run", "case03", "--json"])
    assert res.exit_code == 2 and str(empty / "cases") in res.stderr
