"""A normal (not editable) install works outside the repository: the wheel carries the built-in vessels,
environments and cases and the ROS 2 interface files, and its ``shipsim`` finds them from any folder.

Oracle: the issue's report (``shipsim cases --json`` printed ``{"cases": []}`` after ``pip install .`` into a
fresh virtual environment) and the README's commands.  The wheel is built from a copy of the sources, so neither
the repository's ``build/`` nor its egg-info can put into it files that a fresh clone would not.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import sysconfig
import zipfile
from importlib import metadata
from pathlib import Path

import pytest

from ros_domains import claim

REPO = Path(__file__).resolve().parents[1]
SETUPTOOLS_MIN = 77  # the SPDX licence expression and license-files (pyproject's [build-system])

pytestmark = pytest.mark.slow


def _run(cmd: list[str], timeout: float, cwd: Path | None = None,
         env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, check=False, cwd=cwd, env=env)
    assert res.returncode == 0, f"{' '.join(cmd)} exited {res.returncode}:\n{res.stdout}\n{res.stderr}"
    return res


def _build_wheel(tmp: Path) -> Path:
    """``pip wheel`` of a copy of the sources (pyproject, README, LICENSE, src/), without build isolation."""
    version = int(metadata.version("setuptools").split(".")[0])
    assert version >= SETUPTOOLS_MIN, (
        f"setuptools {metadata.version('setuptools')} in {sys.prefix} is older than {SETUPTOOLS_MIN}: "
        "`make venv` (the dev extra) or `pip install 'setuptools>=77'` updates it"
    )
    src = tmp / "src-copy"
    src.mkdir()
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        shutil.copy2(REPO / name, src / name)
    shutil.copytree(REPO / "src", src / "src",
                    ignore=shutil.ignore_patterns("__pycache__", "*.egg-info", "node_modules", "*.pyc"))
    out = tmp / "wheel"
    _run([sys.executable, "-m", "pip", "wheel", str(src), "--no-deps", "--no-build-isolation", "-q", "-w", str(out)],
         timeout=300)
    wheels = list(out.glob("shipsim-*.whl"))
    assert len(wheels) == 1, wheels
    return wheels[0]


@pytest.fixture(scope="module")
def wheel(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return _build_wheel(tmp_path_factory.mktemp("build"))


def _new_venv(tmp: Path, wheel: Path) -> Path:
    """A new virtual environment with the wheel alone; its dependencies come from the test environment's
    site-packages through a ``.pth`` line (the editable finder there is not loaded: a directory named in a
    ``.pth`` file is appended to sys.path without its own ``.pth`` files being run)."""
    venv = tmp / "venv"
    _run([sys.executable, "-m", "venv", "--without-pip", str(venv)], timeout=120)
    py = venv / "bin" / "python"
    _run([sys.executable, "-m", "pip", "--python", str(py), "install", "--no-deps", "-q", str(wheel)], timeout=300)
    site = Path(_run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                     timeout=60).stdout.strip())
    deps = dict.fromkeys([sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]])
    (site / "zz_shipsim_test_dependencies.pth").write_text("".join(f"{d}\n" for d in deps))
    return venv


def test_wheel_contains_the_data_the_interfaces_and_the_licence(wheel: Path) -> None:
    names = set(zipfile.ZipFile(wheel).namelist())
    for kind, stems in (("vessels", ["kvlcc2", "tanker_l186"]), ("environments", ["calm", "case11", "main"]),
                        ("cases", [f"case{i:02d}" for i in range(1, 12)])):
        for stem in stems:
            assert f"shipsim/data/{kind}/{stem}.toml" in names
    iface = "shipsim/interfaces/path_following_interfaces"
    for msg in ("Control", "Position", "PositionsXY", "State", "Velocity", "Waypoints"):
        assert f"{iface}/msg/{msg}.msg" in names
    assert f"{iface}/srv/InitValues.srv" in names
    assert f"{iface}/package.xml" in names and f"{iface}/CMakeLists.txt" in names
    meta = zipfile.ZipFile(wheel).read("shipsim-0.1.0.dist-info/METADATA").decode()
    assert "License-Expression: Apache-2.0" in meta and "License-File: LICENSE" in meta
    assert "Project-URL: Source, " in meta and "Classifier: Development Status :: 3 - Alpha" in meta
    licence = zipfile.ZipFile(wheel).read("shipsim-0.1.0.dist-info/licenses/LICENSE").decode()
    assert licence == (REPO / "LICENSE").read_text() and "END OF TERMS AND CONDITIONS" in licence


def test_installed_wheel_runs_the_builtins_from_outside_the_repository(tmp_path: Path, wheel: Path) -> None:
    venv = _new_venv(tmp_path, wheel)
    outside = tmp_path / "elsewhere"
    outside.mkdir()
    env = {k: v for k, v in os.environ.items()
           if k not in ("SHIPSIM_DATA", "SHIPSIM_ROS_INTERFACES", "PYTHONPATH", "VIRTUAL_ENV", "PYTHONHOME")}
    env["MPLBACKEND"] = "Agg"
    env["PATH"] = f"{venv / 'bin'}{os.pathsep}{env.get('PATH', '')}"

    def shipsim(*args: str, timeout: float = 600, **extra: str) -> subprocess.CompletedProcess[str]:
        return _run([str(venv / "bin" / "shipsim"), *args], timeout=timeout, cwd=outside, env={**env, **extra})

    where = _run([str(venv / "bin" / "python"), "-c", "import shipsim; print(shipsim.__file__)"],
                 timeout=60, cwd=outside, env=env).stdout.strip()
    assert Path(where).is_relative_to(venv), f"shipsim imported from {where}, not from the new venv {venv}"

    cases = json.loads(shipsim("cases", "--runs", "1", "--json").stdout)["cases"]
    assert [c["name"] for c in cases] == [f"case{i:02d}" for i in range(1, 12)]
    turning = json.loads(shipsim("maneuver", "turning", "--vessel", "kvlcc2", "--json").stdout)
    assert turning["advance_m"] > 0 and turning["advance_L"] > 0
    launch = shipsim("launch", "case03", "--json", ROS_DOMAIN_ID=str(claim(199, 232)))
    run = json.loads(launch.stdout.strip().splitlines()[-1])["runs"][0]
    assert run["status"] == "finished", launch.stdout + launch.stderr
