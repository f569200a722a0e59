"""A study's statistics over its runs: per chainage bin, the envelopes, the widths they need, the probability of
bank contact; the same split by condition; and the PIANC concept width beside them.

Per bin, over the runs whose hull reached the bin: the quantiles 50 / 95 / 99 % and the maximum of the port and
starboard excursions (m from the centreline) and of the swept width; the width the 95 % (99 %) envelopes span,
``width_p95_m = port_p95_m + stbd_p95_m`` (what the channel must span there for 95 % of the runs to stay
inside, the "track envelope" of fast-time tools); ``contact_runs``, the runs whose swept path left the channel in
the bin; ``ukc_min_m``, the smallest under-keel clearance of any run in the bin (NaN in deep water).  Study-wide:
the bank-contact probability (runs with a contact anywhere over the completed runs) with its
95 % Wilson score interval.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from shipsim.jsonsafe import json_safe
from shipsim.studies.config import Study
from shipsim.studies.outcome import RunOutcome, frame_columns
from shipsim.studies.pianc import PiancWidth, pianc_width

Z95 = 1.959963984540054
"""The standard normal quantile of a two-sided 95 % interval."""
QUANTILES = (50, 95, 99)


def wilson_interval(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval of a proportion k / n (95 % by default); (0, 1) when n = 0."""
    if n <= 0:
        return 0.0, 1.0
    p = k / n
    den = 1.0 + z * z / n
    centre = (p + z * z / (2.0 * n)) / den
    half = z * math.sqrt(p * (1.0 - p) / n + z * z / (4.0 * n * n)) / den
    lo = 0.0 if k == 0 else max(0.0, centre - half)  # exact at the ends (centre - half is 0 up to rounding)
    hi = 1.0 if k == n else min(1.0, centre + half)
    return lo, hi


def _nanpercentiles(a: np.ndarray, q: tuple[int, ...]) -> np.ndarray:
    """``np.nanpercentile(a, q, axis=0)`` (one row per quantile of ``q``), the same numbers, faster: the columns
    without NaN (the bins every run reached) in one vectorized ``np.percentile`` (numpy takes the NaN path one column
    at a time), and every quantile in one call (each column partitioned once)."""
    full = ~np.isnan(a).any(axis=0)
    out = np.empty((len(q), a.shape[1]))
    out[:, full] = np.percentile(a[:, full], q, axis=0)
    if not full.all():
        out[:, ~full] = np.nanpercentile(a[:, ~full], q, axis=0)
    return out


@dataclass(frozen=True)
class BinStack:
    """The runs' per-bin figures stacked once (one row per run, one column per bin), so that every group of runs
    (the study, each condition) takes its statistics from rows of the same arrays."""

    chainage_m: np.ndarray
    channel_width_m: np.ndarray
    port_m: np.ndarray
    stbd_m: np.ndarray
    width_m: np.ndarray
    ukc_min_m: np.ndarray
    contact: np.ndarray

    @classmethod
    def of(cls, outcomes: list[RunOutcome]) -> BinStack:
        """Stack the bins of ``outcomes`` (all of the same study, at least one)."""
        first = outcomes[0].bins
        cols = ("port_m", "stbd_m", "width_m", "contact", "ukc_min_m")
        nan = np.full((len(first), 1), np.nan)
        a = np.stack([frame_columns(o.bins, cols) if "ukc_min_m" in o.bins else
                      np.hstack([frame_columns(o.bins, cols[:4]), nan]) for o in outcomes])
        return cls(chainage_m=first["chainage_m"].to_numpy(), channel_width_m=first["channel_width_m"].to_numpy(),
                   port_m=a[:, :, 0], stbd_m=a[:, :, 1], width_m=a[:, :, 2], ukc_min_m=a[:, :, 4],
                   contact=a[:, :, 3] != 0.0)

    def table(self, rows: np.ndarray | slice = slice(None)) -> pd.DataFrame:
        """The per-bin table over the runs ``rows`` of the stack, see the module docstring."""
        out = pd.DataFrame({"chainage_m": self.chainage_m, "channel_width_m": self.channel_width_m})
        stack = {"port_m": self.port_m[rows], "stbd_m": self.stbd_m[rows], "width_m": self.width_m[rows]}
        reached = np.isfinite(stack["width_m"])
        out["runs"] = reached.sum(axis=0)
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN bins give NaN, on purpose
            for name, col in (("port", "port_m"), ("stbd", "stbd_m"), ("swept_width", "width_m")):
                for q, row in zip(QUANTILES, _nanpercentiles(stack[col], QUANTILES), strict=True):
                    out[f"{name}_p{q}_m"] = row
                out[f"{name}_max_m"] = np.nanmax(stack[col], axis=0)
        for q in QUANTILES[1:]:
            out[f"width_p{q}_m"] = out[f"port_p{q}_m"] + out[f"stbd_p{q}_m"]
            out[f"symmetric_width_p{q}_m"] = 2.0 * np.maximum(out[f"port_p{q}_m"], out[f"stbd_p{q}_m"])
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN bins (deep water) give NaN, on purpose
            out["ukc_min_m"] = np.nanmin(self.ukc_min_m[rows], axis=0)
        contact = self.contact[rows]
        out["contact_runs"] = contact.sum(axis=0)
        n = contact.shape[0]
        out["contact_probability"] = out["contact_runs"] / max(n, 1)
        ci = [wilson_interval(int(k), n) for k in out["contact_runs"]]
        out["contact_ci95_low"] = [c[0] for c in ci]
        out["contact_ci95_high"] = [c[1] for c in ci]
        return out


def _finite_max(s: pd.Series) -> float | None:
    v = s.to_numpy(np.float64)
    v = v[np.isfinite(v)]
    return float(v.max()) if v.size else None


def _finite_min(s: pd.Series) -> float | None:
    v = s.to_numpy(np.float64)
    v = v[np.isfinite(v)]
    return float(v.min()) if v.size else None


def _group(label: str, outcomes: list[RunOutcome], stack: BinStack | None, rows: np.ndarray | slice
           ) -> tuple[dict[str, Any], pd.DataFrame | None]:
    """A group's figures and per-bin table: ``outcomes`` are the rows ``rows`` of ``stack``."""
    if not outcomes or stack is None:
        return {"name": label, "completed": 0}, None
    bins = stack.table(rows)
    k = sum(o.contact for o in outcomes)
    return {
        "name": label, "completed": len(outcomes), "contact_runs": k,
        "bank_contact_probability": k / len(outcomes), "bank_contact_ci95": list(wilson_interval(k, len(outcomes))),
        "max_width_p95_m": _finite_max(bins["width_p95_m"]), "max_width_p99_m": _finite_max(bins["width_p99_m"]),
        "statuses": pd.Series([o.status.value for o in outcomes]).value_counts().to_dict(),
        "limit_cycle_runs": sum(bool(o.metrics.get("limit_cycle")) for o in outcomes),
        "overspeed_runs": sum(bool(o.metrics.get("overspeed")) for o in outcomes),
    }, bins


@dataclass
class StudySummary:
    """Everything a study computed from its runs."""

    study: Study
    outcomes: list[RunOutcome]
    """The completed runs, by index."""
    failed: dict[int, str]
    """Runs that could not be computed, with the reason."""
    runs_table: pd.DataFrame
    bins_table: pd.DataFrame
    conditions: list[dict[str, Any]]
    bins_by_condition: pd.DataFrame
    pianc: PiancWidth
    out: str | None = None
    extra: dict[str, Any] = field(default_factory=dict)
    stack: BinStack | None = field(default=None, repr=False)
    """The completed runs' per-bin figures as arrays (one row per run in :attr:`outcomes`' order), None without
    runs."""

    def warnings(self) -> list[dict[str, Any]]:
        """The distinct range warnings of the completed runs, in the order first met, each with the number of runs
        that gave it: ``[{"message": ..., "runs": k}, ...]``."""
        counts: dict[str, int] = {}
        for o in self.outcomes:
            for w in dict.fromkeys(o.warnings):
                counts[w] = counts.get(w, 0) + 1
        return [{"message": m, "runs": k} for m, k in counts.items()]

    def to_json(self) -> dict[str, Any]:
        """The summary object of ``shipsim study --json`` (and ``GET /studies/{id}``)."""
        n = len(self.outcomes)
        k = sum(o.contact for o in self.outcomes)
        b = self.bins_table
        bins = [] if b.empty else [
            {"chainage_m": r.chainage_m, "runs": int(r.runs), "port_p95_m": r.port_p95_m, "stbd_p95_m": r.stbd_p95_m,
             "port_p99_m": r.port_p99_m, "stbd_p99_m": r.stbd_p99_m, "width_p95_m": r.width_p95_m,
             "width_p99_m": r.width_p99_m, "channel_width_m": r.channel_width_m, "contact_runs": int(r.contact_runs),
             "contact_probability": r.contact_probability, "ukc_min_m": r.ukc_min_m}
            for r in b.itertuples()]
        return json_safe({
            "name": self.study.name, "vessel": self.study.vessel, "autopilot": self.study.autopilot,
            "runs": self.study.runs, "completed": n, "failed": len(self.failed),
            "failures": {str(i): why for i, why in sorted(self.failed.items())},
            "statuses": pd.Series([o.status.value for o in self.outcomes], dtype=object).value_counts().to_dict(),
            "bank_contact_runs": k, "bank_contact_probability": (k / n) if n else None,
            "limit_cycle_runs": sum(bool(o.metrics.get("limit_cycle")) for o in self.outcomes),
            "overspeed_runs": sum(bool(o.metrics.get("overspeed")) for o in self.outcomes),
            "grounded_runs": sum(o.status.value == "grounded" for o in self.outcomes),
            "bank_contact_ci95": list(wilson_interval(k, n)),
            "pianc_width_m": self.pianc.width_m, "pianc_verified_width_m": self.pianc.verified_width_m,
            "pianc": self.pianc.to_dict(),
            "max_width_p95_m": _finite_max(b["width_p95_m"]) if not b.empty else None,
            "max_width_p99_m": _finite_max(b["width_p99_m"]) if not b.empty else None,
            "channel_width_m": _finite_max(b["channel_width_m"]) if not b.empty else None,
            "ukc_min_m": _finite_min(b["ukc_min_m"]) if not b.empty else None,
            "bin_m": self.study.bin_m, "bins": bins, "conditions": self.conditions,
            "warnings": self.warnings(), "out": self.out,
            **self.extra,
        })


def summarize(study: Study, outcomes: list[RunOutcome], failed: dict[int, str] | None = None) -> StudySummary:
    """The statistics of a study's completed ``outcomes`` (any order) and its ``failed`` runs."""
    runs = sorted(outcomes, key=lambda o: o.index)
    labels = [c.label(i) for i, c in enumerate(study.conditions)]
    runs_table = pd.DataFrame([{**o.summary(), "condition_name": labels[o.condition]} for o in runs])
    stack = BinStack.of(runs) if runs else None
    _, bins = _group("all", runs, stack, slice(None))
    conditions = []
    per_condition = []
    condition = np.array([o.condition for o in runs], dtype=np.int64)
    for ci, label in enumerate(labels):
        rows = np.flatnonzero(condition == ci)
        group, cbins = _group(label, [runs[i] for i in rows], stack, rows)
        conditions.append({"index": ci, "weight": study.conditions[ci].weight, **group})
        if cbins is not None:
            cbins.insert(0, "condition", ci)
            per_condition.append(cbins)
    return StudySummary(
        study=study, outcomes=runs, failed=dict(failed or {}), runs_table=runs_table,
        bins_table=bins if bins is not None else pd.DataFrame(), conditions=conditions,
        bins_by_condition=pd.concat(per_condition, ignore_index=True) if per_condition else pd.DataFrame(),
        pianc=pianc_width(study), stack=stack,
    )


__all__ = ["QUANTILES", "BinStack", "StudySummary", "summarize", "wilson_interval"]
