"""Run results: status, metrics, time series, and writing them (JSON, Parquet, CSV, PNG).

The status vocabulary is :class:`shipsim.status.RunStatus` (re-exported here).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from shipsim.jsonsafe import json_safe
from shipsim.scenario import Scenario
from shipsim.signals import COLUMNS
from shipsim.status import RunStatus

TIMESERIES_COLUMNS: tuple[str, ...] = COLUMNS
"""Columns of :attr:`RunResult.timeseries`: :data:`shipsim.signals.COLUMNS` (true = reported simulator state;
``_s`` sensed; ``_f`` filtered)."""

JSON_KEYS = ("cte_mean", "cte_max", "we_mean", "we_max", "cte_path_mean", "cte_path_max", "rudder_rate_mean_deg_s",
             "reached_final", "finish_time_s", "status", "seed", "success_path", "settle_distance_m", "overshoot_m",
             "cte_path_settled_mean_m", "limit_cycle", "overspeed", "ukc_min_m")


@dataclass
class RunResult:
    """Everything a run computed: the scenario it ran, its seed, status, metrics and time series."""

    scenario: Scenario
    seed: int
    status: RunStatus
    metrics: dict[str, Any]
    timeseries: pd.DataFrame
    message: str = ""
    extra: dict[str, Any] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)
    """Where the ship or the water leave a method's range, one string each (the simulator's
    :attr:`~shipsim.simulator.Simulator.warnings`)."""

    def to_json_dict(self) -> dict[str, Any]:
        """The per-run object of ``shipsim run --json``."""
        out = {k: json_safe(self.metrics.get(k)) for k in JSON_KEYS if k not in ("status", "seed")}
        out["status"] = self.status.value
        out["seed"] = self.seed
        out["warnings"] = list(self.warnings)
        return out

    @property
    def success(self) -> bool:
        """Reached the final waypoint and mean |cte| < beam / 2 (monograph eq. 5.1-5.2)."""
        return bool(self.metrics.get("success", False))

    def write(self, out_dir: str | Path, *, plots: bool = True, csv: bool = True) -> list[Path]:
        """Write metrics.json, timeseries.parquet (and .csv) and the figure set into ``out_dir``."""
        from shipsim import plots as plotting
        from shipsim.vessel import load_vessel

        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        files = []
        meta = {
            **{k: json_safe(v) for k, v in self.metrics.items()},
            "status": self.status.value,
            "seed": self.seed,
            "message": self.message,
            "warnings": list(self.warnings),
            "scenario": self.scenario.model_dump(mode="json"),
        }
        (out / "metrics.json").write_text(json.dumps(meta, indent=2) + "\n")
        files.append(out / "metrics.json")
        self.timeseries.to_parquet(out / "timeseries.parquet", index=False)
        files.append(out / "timeseries.parquet")
        if csv:
            self.timeseries.to_csv(out / "timeseries.csv", index=False, float_format="%.9g")
            files.append(out / "timeseries.csv")
        if plots:
            vessel = load_vessel(self.scenario.vessel)
            files += plotting.write_figures(
                self.timeseries, self.scenario.waypoint_array(), self.scenario.R_w, self.scenario.R_w_final,
                vessel.hull_outline(60), out,
            )
        return files


def campaign_success(results: Sequence[RunResult]) -> bool:
    """Monograph success of a set of runs of one scenario (eq. 5.1-5.2, §6.2.1): every run reached the final
    waypoint and the mean over the runs of the mean |cross-track error| is below half the beam."""
    if not results:
        return False
    if not all(bool(r.metrics.get("reached_final")) for r in results):
        return False
    beam = float(results[0].metrics.get("beam", float("nan")))
    ctes = [float(r.metrics["cte_mean"]) for r in results]
    return sum(ctes) / len(ctes) < beam / 2.0
