"""One run of a study: its scenario run in fast time, and its swept path reduced per chainage bin.

:func:`compute_run` is what an executor calls for run ``i`` (a worker process or a Dask worker); its
:class:`RunOutcome` is picklable and stores itself in a study folder as ``run_00017.json`` (status, metrics,
per-bin figures, the decimated track) and ``run_00017.parquet`` (the time series), each written under a
temporary name and renamed, so a folder never holds half a run.
"""

from __future__ import annotations

import functools
import json
import math
import os
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from shipsim.jsonsafe import json_safe
from shipsim.run import run_scenario as run_closed_loop
from shipsim.status import RunStatus
from shipsim.studies.channel import bin_edges, bin_widths, centreline, swept_bins, ukc_bins
from shipsim.studies.config import Study
from shipsim.studies.plan import run_scenario
from shipsim.vessel import load_vessel
from shipsim.vessel.shallow import ConfinedWaterWarning

OUTLINE_POINTS = 40
"""Points of the hull's waterline outline in the swept path."""
SWEPT_EVERY_S = 0.2
"""Spacing of the hull outlines that make the swept path, s (every second step at 0.1 s: the ship moves under a
metre between two, and the outline's offset changes by less)."""
TRACK_EVERY_S = 5.0
"""Spacing of the decimated track an outcome keeps for the figures, s."""
BIN_COLUMNS = ("chainage_m", "port_m", "stbd_m", "width_m", "channel_width_m", "clearance_port_m",
               "clearance_stbd_m", "contact", "ukc_min_m")
"""Per-bin columns of a run: bin start chainage, the largest excursion to port and to starboard from the centreline
(m; NaN where the hull never reached the bin), the swept width port + stbd, the channel width there, the smallest
clearance to the port and starboard edges (half width minus excursion; negative: over the edge) and whether the
swept path left the channel in the bin, and the smallest under-keel clearance of the steps whose CG lies in the bin
(m; NaN where none did, or in deep water)."""


@dataclass
class RunOutcome:
    """What one run of a study gives."""

    index: int
    condition: int
    seed: int
    status: RunStatus
    metrics: dict[str, Any]
    bins: pd.DataFrame
    """One row per chainage bin, columns :data:`BIN_COLUMNS`."""
    track: pd.DataFrame
    """time, x, y, theta every :data:`TRACK_EVERY_S` s (and the last row)."""
    timeseries: pd.DataFrame | None = field(default=None, repr=False)
    """The whole time series (``shipsim.signals.COLUMNS``); None once stored without it."""
    message: str = ""
    warnings: list[str] = field(default_factory=list)
    """The run's range warnings (:attr:`shipsim.results.RunResult.warnings`)."""

    @functools.cached_property
    def contact(self) -> bool:
        """The swept path left the channel somewhere (bank contact); computed once (the report, the map and the
        statistics each ask), so :attr:`bins` is not to be changed after it is read (make a new outcome with
        ``dataclasses.replace``)."""
        return bool(self.bins["contact"].any())

    def summary(self) -> dict[str, Any]:
        """The run's JSON-ready summary (what ``--only`` prints and the per-run table holds)."""
        b = frame_columns(self.bins, ("port_m", "stbd_m", "width_m", "clearance_port_m", "clearance_stbd_m"))
        top = _skipna(np.fmax, b[:, :3])
        return json_safe({
            "index": self.index, "condition": self.condition, "seed": self.seed, "status": self.status.value,
            "contact": self.contact, "port_max_m": top[0], "stbd_max_m": top[1], "width_max_m": top[2],
            "clearance_min_m": min(_skipna(np.fmin, b[:, 3:]).tolist()),
            **{k: self.metrics.get(k) for k in ("cte_mean", "cte_max", "we_mean", "we_max", "cte_path_mean",
                                                 "cte_path_max", "rudder_rate_mean_deg_s", "reached_final",
                                                 "finish_time_s", "steps", "sim_time_s", "ukc_min_m", "success_path",
                                                 "limit_cycle", "overspeed", "rudder_at_limit_max_s",
                                                 "speed_ratio_max")},
            "message": self.message,
        })

    # ---- storage ------------------------------------------------------------------------------------------
    @staticmethod
    def stem(index: int) -> str:
        """File stem of run ``index`` in a study folder."""
        return f"run_{index:05d}"

    def write(self, folder: str | os.PathLike[str], timeseries: str = "full", encoded: bytes | None = None,
              record: str | None = None) -> Path:
        """Store this run in ``folder`` (time series first, in the form ``timeseries`` of
        :data:`TIMESERIES_MODES`, or the Parquet bytes ``encoded`` when the series was encoded elsewhere, then the
        JSON that marks the run as stored: :meth:`record`, or ``record`` when it was encoded elsewhere)."""
        d = Path(folder)
        d.mkdir(parents=True, exist_ok=True)
        stem = self.stem(self.index)
        if self.timeseries is not None and timeseries != "none":
            tmp = d / f".{stem}.parquet.tmp"
            write_timeseries(self.timeseries, tmp, timeseries)
            tmp.replace(d / f"{stem}.parquet")
        elif encoded is not None:  # a series already encoded (by a Dask worker)
            tmp = d / f".{stem}.parquet.tmp"
            tmp.write_bytes(encoded)
            tmp.replace(d / f"{stem}.parquet")
        tmp = d / f".{stem}.json.tmp"
        tmp.write_text(self.record() if record is None else record, encoding="utf-8")
        tmp.replace(d / f"{stem}.json")
        return d / f"{stem}.json"

    def record(self) -> str:
        """The run's stored JSON (status, metrics, bins, decimated track; what :meth:`read` loads), encoded by
        orjson (every float the shortest text that reads back to the same float64, NaN and infinities null)."""
        import orjson

        return orjson.dumps({
            "index": self.index, "condition": self.condition, "seed": self.seed, "status": self.status.value,
            "message": self.message, "warnings": list(self.warnings), "metrics": json_safe(self.metrics),
            "bins": _columns(self.bins), "track": _columns(self.track)},
            option=orjson.OPT_SERIALIZE_NUMPY).decode("utf-8")

    @classmethod
    def read(cls, folder: str | os.PathLike[str], index: int, *, timeseries: bool = False) -> RunOutcome:
        """Load run ``index`` from ``folder`` (its time series too when asked)."""
        d = Path(folder)
        doc = json.loads((d / f"{cls.stem(index)}.json").read_text(encoding="utf-8"))
        bins = pd.DataFrame({c: doc["bins"].get(c, [None] * len(doc["bins"]["chainage_m"])) for c in BIN_COLUMNS}
                            ).astype({"contact": bool})
        for col in BIN_COLUMNS:
            if col != "contact":
                bins[col] = bins[col].astype(np.float64)
        ts = pd.read_parquet(d / f"{cls.stem(index)}.parquet") if timeseries else None
        return cls(index=int(doc["index"]), condition=int(doc["condition"]), seed=int(doc["seed"]),
                   status=RunStatus(doc["status"]), metrics=doc["metrics"], bins=bins,
                   track=pd.DataFrame(doc["track"], dtype=np.float64), timeseries=ts, message=doc["message"],
                   warnings=list(doc.get("warnings", [])))

    @classmethod
    def stored(cls, folder: str | os.PathLike[str]) -> list[int]:
        """Indices of the runs stored in ``folder`` (their JSON is there: a run is stored once that exists)."""
        d = Path(folder)
        return sorted(int(p.stem.removeprefix("run_")) for p in d.glob("run_*.json")) if d.is_dir() else []


def frame_columns(df: pd.DataFrame, names: tuple[str, ...] | list[str]) -> np.ndarray:
    """The columns ``names`` of a small frame as one float64 array (rows x len(names)), fast: the frame as one
    array, then the columns by position (each ``df[name]``, or a list of names, costs pandas tens to hundreds of
    microseconds; a study asks this of every run's bins and track)."""
    return df.to_numpy(np.float64)[:, [df.columns.get_loc(c) for c in names]]


def _skipna(reduce: np.ufunc, columns: np.ndarray) -> np.ndarray:
    """``reduce`` (``np.fmax`` or ``np.fmin``, which skip NaN) down each column of ``columns`` (rows x k): NaN
    where a column is empty or all NaN, as pandas' ``max`` and ``min`` give."""
    if columns.shape[0] == 0:
        return np.full(columns.shape[1], np.nan)
    return reduce.reduce(columns, axis=0)


def _columns(df: pd.DataFrame) -> dict[str, np.ndarray | list[Any]]:
    """A frame's columns as :meth:`RunOutcome.record` encodes them: floats as contiguous float64 (orjson writes
    NaN and infinities as null), booleans and integers as they are, anything else as a list of Python values."""
    out: dict[str, np.ndarray | list[Any]] = {}
    for c in df.columns:
        a = df[c].to_numpy()
        if a.dtype.kind in "fbiu":
            out[str(c)] = np.ascontiguousarray(a, dtype=np.float64 if a.dtype.kind == "f" else a.dtype)
        else:
            out[str(c)] = [None if isinstance(v, float) and not math.isfinite(v) else v for v in a.tolist()]
    return out


@functools.lru_cache(maxsize=8)
def hull_outline(vessel: str) -> np.ndarray:
    """The waterline outline of ``vessel`` (a name or a file) for the swept path, float64[OUTLINE_POINTS, 2]
    (forward, port; m); read once per process."""
    outline = np.ascontiguousarray(load_vessel(vessel).hull_outline(OUTLINE_POINTS), dtype=np.float64)
    outline.setflags(write=False)
    return outline


TIMESERIES_MODES = ("compact", "full", "none")
"""How a study stores each run's time series (``shipsim study --timeseries``): ``compact`` (the default) the
columns of :data:`COMPACT_COLUMNS`, every step, as float32 (time float64, the waypoint index as it is; about 1.3 MB
for a 30-minute passage); ``full`` every column as float64 (about 4.6 MB); ``none`` no time series (the JSON still
holds the status, metrics, bins and decimated track: the statistics, the report and ``--resume`` need nothing
else).  The metrics and bins are computed from the float64 series in memory, the same in every mode."""
COMPACT_COLUMNS = ("time", "x", "y", "theta", "u", "v", "r", "theta_d", "u_d", "rudder_cmd", "propeller_cmd",
                   "rudder", "propeller", "cte", "cte_path", "waypoint", "sinkage_bow_m", "sinkage_stern_m", "ukc_m")
"""The columns of a ``compact`` stored time series: the true pose and velocities, what the pilot ordered and what
the actuators did, the path errors, the leg, and squat and under-keel clearance.  float32 keeps positions to
under a millimetre at 10 km and angles to 1e-7 rad."""


def timeseries_table(ts: pd.DataFrame, mode: str = "full") -> Any:
    """``ts`` as the Arrow table a study stores (``mode`` ``full`` or ``compact``, :data:`TIMESERIES_MODES`): the
    columns handed to Arrow as they are, or for ``compact`` those of :data:`COMPACT_COLUMNS` it has, float32 but
    the time and integer columns."""
    import pyarrow as pa

    if mode == "full":
        cols = [str(c) for c in ts.columns]
        return pa.Table.from_arrays([pa.array(ts[c].to_numpy()) for c in cols], names=cols)
    if mode != "compact":
        raise ValueError(f"timeseries mode must be one of {', '.join(TIMESERIES_MODES[:2])}, got {mode!r}")
    cols = [c for c in COMPACT_COLUMNS if c in ts.columns]
    arrays = [ts[c].to_numpy() if c == "time" or ts[c].dtype.kind in "iu" else ts[c].to_numpy(np.float32)
              for c in cols]
    return pa.Table.from_arrays([pa.array(a) for a in arrays], names=cols)


def write_timeseries(ts: pd.DataFrame, path: Path | Any, mode: str = "full") -> None:
    """A run's time series as Parquet (:func:`timeseries_table` of ``mode``) into ``path`` (a file, or a pyarrow
    output stream), written fast: no dictionaries or statistics (floats that hardly repeat), snappy compression
    (zstd at level 1 took 1.5 to 2 times as long as the whole uncompressed write here, for a fifth fewer bytes;
    float64 signals hardly compress)."""
    import pyarrow.parquet as pq

    pq.write_table(timeseries_table(ts, mode), path, compression="snappy", use_dictionary=False,
                   write_statistics=False)


def timeseries_bytes(ts: pd.DataFrame, mode: str) -> bytes:
    """:func:`write_timeseries` into memory: the Parquet file's bytes (what a Dask worker sends back)."""
    import pyarrow as pa

    buf = pa.BufferOutputStream()
    write_timeseries(ts, buf, mode)
    return bytes(buf.getvalue().to_pybytes())


def run_bins(study: Study, ts: pd.DataFrame, outline: np.ndarray) -> pd.DataFrame:
    """The per-bin swept-path figures (:data:`BIN_COLUMNS`) of a time series (true x, y, theta)."""
    cl = centreline(study.channel)
    edges = bin_edges(study.channel, study.bin_m)
    nb = edges.size - 1
    port = np.full(nb, -np.inf)
    stbd = np.full(nb, -np.inf)
    dt = float(ts["time"].iloc[1] - ts["time"].iloc[0]) if len(ts) > 1 else SWEPT_EVERY_S
    every = max(1, round(SWEPT_EVERY_S / dt))
    rows = np.arange(0, len(ts), every)
    if len(ts) and rows[-1] != len(ts) - 1:
        rows = np.append(rows, len(ts) - 1)
    swept_bins(ts["x"].to_numpy(np.float64)[rows], ts["y"].to_numpy(np.float64)[rows],
               ts["theta"].to_numpy(np.float64)[rows], outline, cl, float(study.bin_m), port, stbd)
    port[~np.isfinite(port)] = np.nan
    stbd[~np.isfinite(stbd)] = np.nan
    ukc = np.full(nb, np.inf)
    if "ukc_m" in ts.columns:
        ukc_bins(ts["x"].to_numpy(np.float64)[rows], ts["y"].to_numpy(np.float64)[rows],
                 ts["ukc_m"].to_numpy(np.float64)[rows], cl, float(study.bin_m), ukc)
    ukc[~np.isfinite(ukc)] = np.nan
    width = bin_widths(study.channel, edges)
    cp = 0.5 * width - port
    cs = 0.5 * width - stbd
    contact = (cp < 0.0) | (cs < 0.0)
    return pd.DataFrame({"chainage_m": edges[:-1], "port_m": port, "stbd_m": stbd, "width_m": port + stbd,
                         "channel_width_m": width, "clearance_port_m": cp, "clearance_stbd_m": cs,
                         "contact": contact, "ukc_min_m": ukc})


def decimated_track(ts: pd.DataFrame, every_s: float = TRACK_EVERY_S) -> pd.DataFrame:
    """time, x, y, theta every ``every_s`` seconds, and the last row."""
    if ts.empty:
        return pd.DataFrame({k: np.zeros(0) for k in ("time", "x", "y", "theta")})
    dt = float(ts["time"].iloc[1] - ts["time"].iloc[0]) if len(ts) > 1 else every_s
    step = max(1, round(every_s / dt))
    idx = sorted(set(range(0, len(ts), step)) | {len(ts) - 1})
    return ts.iloc[idx][["time", "x", "y", "theta"]].reset_index(drop=True)


def compute_run(study: Study, index: int) -> RunOutcome:
    """Run ``index`` of ``study``: the scenario of :func:`shipsim.studies.plan.run_scenario` in the compiled loop,
    and its swept path per chainage bin."""
    scenario, condition = run_scenario(study, index)
    with warnings.catch_warnings():  # they travel in the outcome, and the summary counts them
        warnings.simplefilter("ignore", ConfinedWaterWarning)
        result = run_closed_loop(scenario)
    outline = hull_outline(study.vessel)
    ts = result.timeseries
    return RunOutcome(index=index, condition=condition, seed=scenario.seed, status=result.status,
                      metrics=dict(result.metrics), bins=run_bins(study, ts, outline), track=decimated_track(ts),
                      timeseries=ts, message=result.message, warnings=list(result.warnings))


__all__ = [
    "BIN_COLUMNS",
    "COMPACT_COLUMNS",
    "OUTLINE_POINTS",
    "TIMESERIES_MODES",
    "RunOutcome",
    "compute_run",
    "decimated_track",
    "frame_columns",
    "run_bins",
    "timeseries_bytes",
    "timeseries_table",
    "write_timeseries",
]
