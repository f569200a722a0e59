"""A finished run's derived files, drawn or written from its stored files (``metrics.json`` and
``timeseries.parquet``, written by ``RunResult.write``) in the server's helper process: the figure set and the
rosbag2 bag."""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import TYPE_CHECKING

from shipsim.scenario import Scenario

if TYPE_CHECKING:
    import pandas as pd


def _stored_run(d: Path) -> tuple[Scenario, pd.DataFrame]:
    """The scenario (from ``metrics.json``) and the time series (``timeseries.parquet``) stored in ``d``."""
    import pandas as pd

    scenario = Scenario.model_validate(json.loads((d / "metrics.json").read_text())["scenario"])
    return scenario, pd.read_parquet(d / "timeseries.parquet")


def write_plots(run_dir: str) -> list[str]:
    """Draw a run's figure set (PNG) into its folder from its stored files; returns the files written."""
    from shipsim import plots
    from shipsim.vessel import load_vessel

    d = Path(run_dir)
    scenario, ts = _stored_run(d)
    outline = load_vessel(scenario.vessel).hull_outline(60)
    files = plots.write_figures(ts, scenario.waypoint_array(), scenario.R_w, scenario.R_w_final, outline, d)
    return [str(f) for f in files]


def write_run_bag(run_dir: str) -> str:
    """Write ``<run_dir>/bag`` (rosbag2, MCAP) from a run's stored files with
    :func:`shipsim.record.write_timeseries_bag`; returns its folder.

    The bag is written under ``bag.partial/`` and moved, so a half-written bag is never served.
    """
    from shipsim.record import write_timeseries_bag

    d = Path(run_dir)
    scenario, ts = _stored_run(d)
    # rosbag2 names the storage file after its folder: write <tmp>/bag (so bag/bag.mcap), then move it in place
    tmp = d / "bag.partial"
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir()
    write_timeseries_bag(ts, scenario, tmp / "bag")
    (tmp / "bag").rename(d / "bag")
    tmp.rmdir()
    return str(d / "bag")


__all__ = ["write_plots", "write_run_bag"]
