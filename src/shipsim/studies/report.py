"""A study's outputs: tables (Parquet and CSV), figures (PNG) and ``report.html``, a self-contained page (the
figures embedded) that a designer can send on.

Figures: ``tracks.png`` (the channel with every run's track and the 95 % / 99 % envelopes), ``width.png`` (the
envelopes' width along chainage with the channel width and the PIANC concept width), ``excursions.png``
(histograms of the port and starboard excursions at the worst bin), ``contact.png`` (the probability of bank
contact along chainage with its 95 % Wilson interval).
"""

from __future__ import annotations

import base64
import html
import math
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.collections import LineCollection

from shipsim.plots import save_figure
from shipsim.studies.channel import centreline, channel_edges
from shipsim.studies.outcome import frame_columns
from shipsim.studies.stats import StudySummary

FIGURES = ("tracks", "width", "excursions", "contact")


def envelope_xy(summary: StudySummary, column: str, side: float) -> np.ndarray:
    """The envelope ``column`` (an offset, m) drawn at each bin's middle chainage, ``side`` +1 port / -1 stbd."""
    cl = centreline(summary.study.channel)
    b = summary.bins_table
    mid = b["chainage_m"].to_numpy() + 0.5 * summary.study.bin_m
    mid = np.minimum(mid, cl.chainage[-1])
    leg = np.clip(np.searchsorted(cl.chainage, mid, side="right") - 1, 0, cl.x.size - 2)
    tx = np.diff(cl.x)[leg] / np.diff(cl.chainage)[leg]
    ty = np.diff(cl.y)[leg] / np.diff(cl.chainage)[leg]
    a = mid - cl.chainage[leg]
    px, py = cl.x[leg] + a * tx, cl.y[leg] + a * ty
    off = side * b[column].to_numpy(np.float64)
    return np.column_stack([px - off * ty, py + off * tx])


def map_lines(summary: StudySummary) -> dict[str, Any]:
    """The lines of a map of the study as arrays (m, earth frame): ``centreline`` (n x 2), ``edges`` (``port``,
    ``starboard``: n x 2 each), ``tracks`` (per run: ``index``, ``condition``, ``status``, ``contact`` and its
    decimated track's ``x``, ``y``) and ``envelopes`` (``port_p95`` ... ``stbd_p99``: polylines at the bins'
    middle chainage, NaN where no run reached a bin)."""
    port_edge, stbd_edge = channel_edges(summary.study.channel)
    out: dict[str, Any] = {
        "centreline": np.asarray(summary.study.channel.centreline, dtype=np.float64),
        "edges": {"port": port_edge, "starboard": stbd_edge},
        "tracks": [{"index": o.index, "condition": o.condition, "status": o.status.value, "contact": o.contact,
                    "x": xy[:, 0].copy(), "y": xy[:, 1].copy()}
                   for o, xy in ((o, frame_columns(o.track, ("x", "y"))) for o in summary.outcomes)],
        "envelopes": {},
    }
    if not summary.bins_table.empty:
        out["envelopes"] = {f"{side}_p{q}": envelope_xy(summary, f"{side}_p{q}_m", sign)
                            for q in (95, 99) for side, sign in (("port", 1.0), ("stbd", -1.0))}
    return out


def geometry(summary: StudySummary) -> dict[str, object]:
    """What a map of the study draws, JSON-ready (m, earth frame): :func:`map_lines` as lists, and the bathymetry's
    depth contours and the current's arrows when the study has them."""
    from shipsim.jsonsafe import json_safe

    lines = map_lines(summary)
    out: dict[str, object] = {
        "centreline": summary.study.channel.centreline,
        "edges": {k: v.tolist() for k, v in lines["edges"].items()},
        "tracks": [{**t, "x": t["x"].tolist(), "y": t["y"].tolist()} for t in lines["tracks"]],
        "envelopes": {k: v.tolist() for k, v in lines["envelopes"].items()},
    }
    grid = _bathymetry_grid(summary)
    if grid is not None:
        import contourpy

        gx, gy, sub = grid
        gen = contourpy.contour_generator(gx, gy, np.where(np.isnan(sub), -1.0, sub))
        levels = [0.0, *np.arange(2.0, float(np.nanmax(sub)) + 1e-9, 2.0)]
        out["bathymetry"] = [{"depth_m": float(lv), "lines": [np.asarray(seg).tolist() for seg in gen.lines(lv)]}
                             for lv in levels]  # depth_m 0: the coastline (dry land on its other side)
    arrows = _current_grid(summary)
    if arrows is not None:
        gx, gy, u, v, name, k = arrows
        out["currents"] = {"file": name, "frame": k, "x": gx.ravel().tolist(), "y": gy.ravel().tolist(),
                           "u": u.ravel().tolist(), "v": v.ravel().tolist()}
    return json_safe(out)  # type: ignore[no-any-return]


def _bathymetry_grid(summary: StudySummary) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """(x nodes, y nodes, depth below the datum with NaN on land) of the bathymetry around the channel (1.5 km
    beyond its centreline's box), or None without one."""
    ch = summary.study.channel
    if ch.bathymetry is None:
        return None
    from shipsim.environment.bathymetry import read_raster

    data, (x0, y0, dx, dy), _ = read_raster(str(ch.bathymetry), ch.crs, "channel.bathymetry")
    cl = np.asarray(ch.centreline)
    lo, hi = cl.min(axis=0) - 1500.0, cl.max(axis=0) + 1500.0
    i0, i1 = (np.clip([(lo[0] - x0) / dx, (hi[0] - x0) / dx], 0, data.shape[1] - 1)).astype(int)
    j0, j1 = (np.clip([(lo[1] - y0) / dy, (hi[1] - y0) / dy], 0, data.shape[0] - 1)).astype(int)
    sub = data[j0:j1 + 1, i0:i1 + 1]
    if sub.shape[0] < 2 or sub.shape[1] < 2:
        return None
    return x0 + dx * np.arange(i0, i1 + 1), y0 + dy * np.arange(j0, j1 + 1), sub


def _current_grid(summary: StudySummary
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, str, int] | None:
    """About 25 x 25 arrows of the first current field around the channel at the frame of its strongest current
    there: (x, y, u east, v north, file name, frame), or None without a field."""
    cond = next((c for c in summary.study.conditions if c.current_field is not None), None)
    if cond is None:
        return None
    from shipsim.environment.current_field import load_current_field
    from shipsim.vessel import load_vessel

    cf, _ = load_current_field(str(cond.current_field), sail_crs=summary.study.channel.crs,
                               draft=load_vessel(summary.study.vessel).draft, start_time=None)
    cl = np.asarray(summary.study.channel.centreline)
    lo, hi = cl.min(axis=0) - 1000.0, cl.max(axis=0) + 1000.0
    step = float(max(hi - lo)) / 25.0
    gx, gy = np.meshgrid(np.arange(lo[0], hi[0] + step, step), np.arange(lo[1], hi[1] + step, step))
    i = np.clip(np.rint((gx - cf.x0) / cf.dx).astype(int), 0, cf.u.shape[2] - 1)
    j = np.clip(np.rint((gy - cf.y0) / cf.dy).astype(int), 0, cf.u.shape[1] - 1)
    k = int(np.argmax([np.max(np.hypot(cf.u[f][j, i], cf.v[f][j, i])) for f in range(cf.u.shape[0])]))
    return gx, gy, cf.u[k][j, i], cf.v[k][j, i], Path(str(cond.current_field)).name, k


def plot_tracks(summary: StudySummary, path: Path) -> Path:
    """The channel, every run's track (thin), and the 95 % / 99 % envelopes of the swept path."""
    ch = summary.study.channel
    port_edge, stbd_edge = channel_edges(ch)
    fig, ax = plt.subplots(figsize=(10, 6))
    ax.plot(port_edge[:, 0], port_edge[:, 1], color="saddlebrown", lw=1.5, label="channel edges")
    ax.plot(stbd_edge[:, 0], stbd_edge[:, 1], color="saddlebrown", lw=1.5)
    cl = np.asarray(ch.centreline)
    ax.plot(cl[:, 0], cl[:, 1], "--", color="goldenrod", lw=1.0, label="centreline")
    tracks = [frame_columns(o.track, ("x", "y")) for o in summary.outcomes]
    ax.add_collection(LineCollection(tracks, colors="tab:blue", linewidths=0.4, alpha=0.25))  # one artist
    if not summary.bins_table.empty:
        for q, style in ((95, "-"), (99, ":")):
            for side, col in ((1.0, f"port_p{q}_m"), (-1.0, f"stbd_p{q}_m")):
                xy = envelope_xy(summary, col, side)
                ax.plot(xy[:, 0], xy[:, 1], style, color="crimson", lw=1.2,
                        label=f"{q} % envelope" if side > 0 else None)
    _bathymetry_contours(summary, ax)
    _current_arrows(summary, ax)
    ax.set_aspect("equal")
    ax.ticklabel_format(useOffset=False, style="plain")
    ax.set_xlabel("x (east) [m]" + (f", {ch.crs}" if ch.crs else ""))
    ax.set_ylabel("y (north) [m]")
    ax.set_title(f"{summary.study.name}: {len(summary.outcomes)} tracks of {summary.study.vessel}")
    return save_figure(fig, ax, path)


def _bathymetry_contours(summary: StudySummary, ax: plt.Axes) -> None:
    """Under the tracks, the bathymetry's depth contours (m below its datum) around the channel, dry land
    shaded."""
    grid = _bathymetry_grid(summary)
    if grid is None:
        return
    gx, gy, sub = grid
    ax.contourf(gx, gy, np.isnan(sub).astype(float), levels=[0.5, 1.5], colors=["#e8dcc0"], zorder=0)
    if np.isfinite(sub).any():
        levels = np.arange(2.0, float(np.nanmax(sub)) + 1e-9, 2.0)
        cs = ax.contour(gx, gy, sub, levels=levels, colors="slategray", linewidths=0.5, alpha=0.7, zorder=0)
        ax.clabel(cs, fontsize=6, fmt="%g m")


def _current_arrows(summary: StudySummary, ax: plt.Axes) -> None:
    """Under the tracks, the first current field's arrows at its strongest frame."""
    arrows = _current_grid(summary)
    if arrows is None:
        return
    gx, gy, u, v, name, k = arrows
    q = ax.quiver(gx, gy, u, v, color="steelblue", alpha=0.6, width=0.0015, zorder=0)
    ax.quiverkey(q, 0.9, 1.03, 1.0, f"1 m/s ({name}, frame {k})", labelpos="W", fontproperties={"size": 8})


def plot_width(summary: StudySummary, path: Path) -> Path:
    """The 95 % and 99 % envelopes' width along chainage, the channel width and the PIANC concept width."""
    b = summary.bins_table
    fig, ax = plt.subplots(figsize=(10, 4))
    x = b["chainage_m"] + 0.5 * summary.study.bin_m
    ax.step(x, b["channel_width_m"], where="mid", color="saddlebrown", lw=1.5, label="channel width")
    ax.plot(x, b["width_p95_m"], color="crimson", lw=1.2, label="95 % envelope width")
    ax.plot(x, b["width_p99_m"], ":", color="crimson", lw=1.2, label="99 % envelope width")
    ax.axhline(summary.pianc.width_m, color="tab:green", lw=1.2, label=f"PIANC 2014 concept width "
               f"{summary.pianc.width_m:.0f} m")
    ax.set_xlabel("chainage [m]")
    ax.set_ylabel("width [m]")
    ax.set_title("Width the swept paths need along the channel")
    return save_figure(fig, ax, path)


def worst_bin(summary: StudySummary) -> int | None:
    """The bin whose 95 % envelope width is largest (None when no run reached any bin)."""
    w = summary.bins_table["width_p95_m"].to_numpy(np.float64) if not summary.bins_table.empty else np.zeros(0)
    return int(np.nanargmax(w)) if np.isfinite(w).any() else None


def plot_excursions(summary: StudySummary, path: Path) -> Path:
    """Histograms of the runs' port and starboard excursions at the worst bin."""
    k = worst_bin(summary)
    fig, ax = plt.subplots(figsize=(8, 4))
    if k is not None:
        stack = summary.stack
        assert stack is not None  # a worst bin means runs
        port, stbd = stack.port_m[:, k], stack.stbd_m[:, k]
        bins = max(5, min(40, int(math.sqrt(len(port)) * 2)))
        ax.hist(port[np.isfinite(port)], bins=bins, alpha=0.6, label="to port")
        ax.hist(stbd[np.isfinite(stbd)], bins=bins, alpha=0.6, label="to starboard")
        half = 0.5 * float(summary.bins_table["channel_width_m"].iat[k])
        ax.axvline(half, color="saddlebrown", lw=1.5, label=f"channel edge ({half:.0f} m)")
        ax.set_title(f"Excursions at the worst bin, chainage {summary.bins_table['chainage_m'].iat[k]:.0f} m")
    ax.set_xlabel("excursion from the centreline [m]")
    ax.set_ylabel("runs")
    return save_figure(fig, ax, path)


def plot_contact(summary: StudySummary, path: Path) -> Path:
    """The probability of bank contact per bin with its 95 % Wilson interval."""
    b = summary.bins_table
    fig, ax = plt.subplots(figsize=(10, 3.6))
    x = b["chainage_m"] + 0.5 * summary.study.bin_m
    ax.fill_between(x, b["contact_ci95_low"], b["contact_ci95_high"], color="tab:orange", alpha=0.25,
                    label="95 % interval (Wilson)")
    ax.plot(x, b["contact_probability"], color="tab:orange", lw=1.2, label="probability of bank contact")
    ax.set_ylim(0.0, 1.0)
    ax.set_xlabel("chainage [m]")
    ax.set_ylabel("probability")
    return save_figure(fig, ax, path)


def write_tables(summary: StudySummary, out_dir: Path) -> list[Path]:
    """The per-run, per-bin and per-condition tables as Parquet and CSV."""
    files = []
    for name, df in (("runs", summary.runs_table), ("bins", summary.bins_table),
                     ("bins_by_condition", summary.bins_by_condition)):
        if df is None or df.empty:
            continue
        df.to_parquet(out_dir / f"{name}.parquet", index=False)
        df.to_csv(out_dir / f"{name}.csv", index=False, float_format="%.6g")
        files += [out_dir / f"{name}.parquet", out_dir / f"{name}.csv"]
    return files


def _img(path: Path) -> str:
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    return f'<img alt="{html.escape(path.stem)}" src="data:image/png;base64,{data}">'


def _table(df: pd.DataFrame, float_format: str = "{:.1f}") -> str:
    return df.to_html(index=False, float_format=lambda v: float_format.format(v), na_rep="-", border=0,
                      classes="t")


def write_html(summary: StudySummary, figures: dict[str, Path], path: Path) -> Path:
    """``report.html``: the summary, the PIANC terms, the figures and the per-bin and per-condition tables."""
    j = summary.to_json()
    s = summary.study
    ci = j["bank_contact_ci95"]
    prob = j["bank_contact_probability"]
    def metres(v: float | None) -> str:
        return "-" if v is None else f"{v:.0f} m"

    head = [
        ("vessel", s.vessel), ("autopilot", s.autopilot), ("runs", f"{j['completed']} completed of {j['runs']}, "
                                                                   f"{j['failed']} failed"),
        ("statuses", ", ".join(f"{k} {v}" for k, v in j["statuses"].items())),
        ("limit cycles / overspeed", f"{j['limit_cycle_runs']} / {j['overspeed_runs']} runs (rudder hard over longer "
                                     "than the Nomoto T; above 115 % of the set speed after the first minute)"),
        ("channel", f"{s.channel.legs} legs, width {metres(max(s.channel.leg_widths()))}, "
                    f"depth {s.channel.nominal_depth:g} m"),
        ("bank contact", "-" if prob is None else f"{100 * prob:.1f} % of the runs (95 % interval "
                                                 f"{100 * ci[0]:.1f} to {100 * ci[1]:.1f} %)"),
        ("widest 95 % / 99 % envelope", f"{metres(j['max_width_p95_m'])} / {metres(j['max_width_p99_m'])}"),
        ("PIANC 2014 concept width", f"{j['pianc_width_m']:.0f} m ({j['pianc_verified_width_m']:.0f} m from the "
                                     "verified terms only)"),
    ]
    pianc = pd.DataFrame([{"factor": r["factor"], "class": r["class"], "B": r["beams"], "m": r["metres"],
                           "basis": r["basis"], "verified": "yes" if r["verified"] else "UNVERIFIED"}
                          for r in j["pianc"]["rows"]])
    bins = summary.bins_table[["chainage_m", "runs", "port_p95_m", "stbd_p95_m", "width_p95_m", "width_p99_m",
                               "channel_width_m", "contact_runs"]] if not summary.bins_table.empty else pd.DataFrame()
    conds = pd.DataFrame([{k: c.get(k) for k in ("index", "name", "weight", "completed", "contact_runs",
                                                  "bank_contact_probability", "max_width_p95_m", "max_width_p99_m")}
                          for c in j["conditions"]])
    body = [
        f"<h1>Channel study {html.escape(s.name)}</h1>",
        f"<p>{html.escape(s.description)}</p>" if s.description else "",
        "<table class='t'>" + "".join(f"<tr><th>{html.escape(k)}</th><td>{html.escape(str(v))}</td></tr>"
                                      for k, v in head) + "</table>",
        *(f"<h2>{html.escape(name)}</h2>{_img(p)}" for name, p in figures.items()),
        "<h2>PIANC 2014 concept width (one-way channel)</h2>", _table(pianc, "{:.2f}"),
        "<p>Terms marked UNVERIFIED come from a secondary source and are indicative only.</p>",
        "<h2>By condition</h2>", _table(conds, "{:.3g}"),
        ("<h2>Warnings</h2><p>Where the ship or the water leave a method's range (the runs that gave each).</p>"
         + _table(pd.DataFrame(j["warnings"]))) if j["warnings"] else "",
        ("<h2>Runs that could not be computed</h2>" + _table(pd.DataFrame(
            [{"run": int(i), "reason": why} for i, why in j["failures"].items()]))) if j["failures"] else "",
        "<h2>Per chainage bin</h2>", _table(bins),
        "<p>Excursions are measured from the centreline, port positive to the left of the direction of travel; the "
        "envelope width is the 95 % (99 %) port excursion plus the starboard one.  Made by shipsim.</p>",
    ]
    style = ("body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}"
             "img{max-width:100%}table.t{border-collapse:collapse;margin:1em 0}"
             "table.t td,table.t th{border:1px solid #ccc;padding:2px 6px;text-align:right}")
    path.write_text("<!doctype html><html><head><meta charset='utf-8'><title>shipsim study "
                    f"{html.escape(s.name)}</title><style>{style}</style></head><body>{''.join(body)}</body></html>",
                    encoding="utf-8")
    return path


def write_report(summary: StudySummary, out_dir: str | Path) -> list[Path]:
    """Write the tables, the figures and ``report.html`` into ``out_dir``; returns the files written."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    files = write_tables(summary, out)
    figures: dict[str, Path] = {}
    if summary.outcomes:
        figures = {
            "Tracks and envelopes": plot_tracks(summary, out / "tracks.png"),
            "Width along the channel": plot_width(summary, out / "width.png"),
            "Excursions at the worst bin": plot_excursions(summary, out / "excursions.png"),
            "Bank contact along the channel": plot_contact(summary, out / "contact.png"),
        }
    files += list(figures.values())
    files.append(write_html(summary, figures, out / "report.html"))
    return files


__all__ = ["FIGURES", "envelope_xy", "geometry", "map_lines", "plot_contact", "plot_excursions", "plot_tracks",
           "plot_width", "worst_bin", "write_html", "write_report", "write_tables"]
