"""The monograph's figure set from a run's time series (PNG files).

Figures: the path with the waypoints, acceptance circles and the ship's outline at intervals; surge and yaw
(real, sensor, filtered, desired); propeller rotation; rudder angle; cross-track and width errors.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

FIGURES = ("path", "surge", "yaw", "propeller", "rudder", "errors")


def save_figure(fig: plt.Figure, ax: plt.Axes, path: Path) -> Path:
    """Grid, legend and layout; write the figure to ``path`` (PNG, 110 dpi) and close it."""
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _outline_at(outline: np.ndarray, x: float, y: float, theta: float) -> np.ndarray:
    """Hull outline (body coords: forward, port) placed at (x, y) with yaw theta (earth frame)."""
    c, s = np.cos(theta), np.sin(theta)
    ex = x + c * outline[:, 0] - s * outline[:, 1]
    ey = y + s * outline[:, 0] + c * outline[:, 1]
    return np.column_stack([ex, ey])


def plot_path(
    ts: pd.DataFrame,
    waypoints: Sequence[tuple[float, float, float]],
    R_w: float,
    R_w_final: float,
    outline: np.ndarray | None,
    path: Path,
    outline_every_s: float = 120.0,
) -> Path:
    """Path figure: waypoint lines, start (green) and waypoints (red), circles, track, outlines."""
    wp = np.asarray(waypoints, dtype=float)
    fig, ax = plt.subplots(figsize=(7, 7))
    ax.plot(wp[:, 0], wp[:, 1], "-", color="goldenrod", lw=1.5, label="path")
    ax.plot(wp[0, 0], wp[0, 1], "o", color="green", ms=8, label="start")
    ax.plot(wp[1:, 0], wp[1:, 1], "o", color="red", ms=6, label="waypoints")
    for i, (x, y, _) in enumerate(wp[1:], start=1):
        radius = R_w_final if i == len(wp) - 1 else R_w
        ax.add_patch(plt.Circle((x, y), radius, fill=False, ls="--", color="red", lw=0.7))
    ax.plot(ts["x"], ts["y"], color="tab:blue", lw=1.0, label="track")
    if outline is not None and len(ts):
        t = ts["time"].to_numpy()
        marks = np.searchsorted(t, np.arange(t[0], t[-1] + 1e-9, outline_every_s))
        for k in sorted(set(int(m) for m in marks if m < len(t)) | {len(t) - 1}):
            hull = _outline_at(outline, ts["x"].iat[k], ts["y"].iat[k], ts["theta"].iat[k])
            ax.fill(hull[:, 0], hull[:, 1], color="tab:gray", alpha=0.6, lw=0)
    ax.set_aspect("equal")
    ax.set_xlabel("x (east) [m]")
    ax.set_ylabel("y (north) [m]")
    ax.set_title("Path following")
    return save_figure(fig, ax, path)


def _series(ts: pd.DataFrame, cols: Sequence[tuple[str, str]], ylabel: str, title: str, path: Path,
            scale: float = 1.0) -> Path:
    fig, ax = plt.subplots(figsize=(8, 3.6))
    for col, label in cols:
        if col in ts:
            ax.plot(ts["time"], ts[col] * scale, lw=0.9, label=label)
    ax.set_xlabel("t [s]")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    return save_figure(fig, ax, path)


def write_figures(
    ts: pd.DataFrame,
    waypoints: Sequence[tuple[float, float, float]],
    R_w: float,
    R_w_final: float,
    outline: np.ndarray | None,
    out_dir: Path,
) -> list[Path]:
    """Write the whole figure set into ``out_dir``; returns the files written."""
    out_dir.mkdir(parents=True, exist_ok=True)
    files = [plot_path(ts, waypoints, R_w, R_w_final, outline, out_dir / "path.png")]
    files.append(_series(ts, [("u", "real"), ("u_s", "sensor"), ("u_f", "filtered"), ("u_d", "desired")],
                         "u [m/s]", "Surge velocity", out_dir / "surge.png"))
    files.append(_series(ts, [("theta", "real"), ("theta_s", "sensor"), ("theta_f", "filtered"),
                              ("theta_d", "desired")],
                         "theta [rad, from east CCW]", "Yaw angle", out_dir / "yaw.png"))
    files.append(_series(ts, [("propeller_cmd", "command"), ("propeller", "achieved")],
                         "n [rev/s]", "Propeller rotation", out_dir / "propeller.png"))
    files.append(_series(ts, [("rudder_cmd", "command"), ("rudder", "achieved")],
                         "delta [deg, positive turns to port]", "Rudder angle", out_dir / "rudder.png",
                         scale=180.0 / np.pi))
    files.append(_series(ts, [("cte", "cross-track error"), ("we", "width error")],
                         "error [m]", "Cross-track and width errors", out_dir / "errors.png"))
    return files
