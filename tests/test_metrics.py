"""Metrics: cross-track sign, leg switching (inside/after areas), width error, success.

Oracles: hand-made tracks with answers by plane geometry, and a line-by-line port of the monograph's own
E.4 functions (``calc_intercept`` and ``get_current_width_error``, slow and obviously faithful) compared on
random configurations.  Tolerance 1e-9 m (double precision on coordinates of order 1e3 m).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from shipsim.metrics import (
    MetricSample,
    PathErrorMeter,
    centreline_points,
    metric_step,
    signed_cross_track,
    summarize,
    track_errors,
)

L = 186.4
B = 32.2


def _e4_calc_intercept(x, y, wx1, wy1, wx2, wy2):
    """Port of E.4 LosGuidance.calc_intercept (check=False): signed cross-track error."""
    if (wy1 - wy2) == 0:
        xi, yi = x, wy2
        positive = y > wy1
    elif (wx1 - wx2) == 0:
        xi, yi = wx2, y
        positive = x < wx1
    else:
        c = (wy1 - wy2) / (wx1 - wx2)
        d = wy1 - c * wx1
        a = -1 / c
        b = y - a * x
        xi = (b - d) / (c - a)
        yi = c * xi + d
        positive = y > yi
    e = math.hypot(x - xi, y - yi)
    return e if positive else -e


def _e4_width_error(cte, theta, alpha):
    """Port of E.4 LosGuidance.get_current_width_error (alpha: the leg direction atan2)."""
    r90 = math.radians(90)
    if r90 < theta < math.radians(180) or math.radians(270) < theta < math.radians(360):
        zeta = r90 - alpha
        beta = r90 - zeta
        alfa = beta - (theta - r90)
    else:
        chi = theta - alpha
        alfa = r90 - chi
    ext = abs((L / 2) * np.cos(alfa))
    return cte + ext if cte > 0 else cte - ext


def _one(wps, x, y, theta=0.0, idx=1, hull=None) -> MetricSample:
    h = centreline_points(L) if hull is None else hull
    out = metric_step(np.asarray(wps, dtype=float), h, x, y, theta, float(idx))
    assert isinstance(out, MetricSample)
    return out


@pytest.mark.parametrize(
    ("leg", "point", "expected"),
    [
        (((0, 0), (1000, 0)), (100, 20), 20.0),  # east-going, north of it: positive
        (((0, 0), (1000, 0)), (100, -20), -20.0),
        (((1000, 0), (0, 0)), (500, 20), 20.0),  # west-going: still "above" -> positive
        (((0, 0), (0, 1000)), (-30, 500), 30.0),  # north-going: west is positive
        (((0, 1000), (0, 0)), (30, 500), -30.0),  # south-going: east is negative
        (((0, 0), (1000, 1000)), (0, 100), 100 / math.sqrt(2)),  # NE leg, north-west of it
        (((1000, 1000), (0, 0)), (100, 0), -100 / math.sqrt(2)),  # SW leg, south-east of it
    ],
)
def test_cross_track_sign_on_hand_made_tracks(leg, point, expected):
    (x0, y0), (x1, y1) = leg
    assert signed_cross_track(point[0], point[1], x0, y0, x1, y1) == pytest.approx(expected, abs=1e-9)


def test_cross_track_matches_the_monographs_code():
    rng = np.random.default_rng(11)
    for _ in range(300):
        w = rng.uniform(-2000, 2000, size=4)
        if rng.random() < 0.2:
            w[2] = w[0]  # exactly vertical legs
        elif rng.random() < 0.2:
            w[3] = w[1]  # exactly horizontal legs
        x, y = rng.uniform(-2000, 2000, size=2)
        ours = signed_cross_track(x, y, *w)
        ref = _e4_calc_intercept(x, y, *w)
        assert ours == pytest.approx(ref, abs=1e-6)  # E.4 intersects two lines: ~1e-9 relative rounding


def test_width_error_with_centreline_points_is_the_monographs():
    rng = np.random.default_rng(12)
    wps = np.array([[0.0, 0.0, 2.0], [0.0, 0.0, 3.0]])
    for _ in range(300):
        a = rng.uniform(-math.pi, math.pi)
        wps[1, :2] = [1000 * math.cos(a), 1000 * math.sin(a)]
        x, y = rng.uniform(-300, 300, size=2)
        theta = rng.uniform(0, 2 * math.pi)
        out = _one(wps, x, y, theta)
        assert out.we == pytest.approx(_e4_width_error(out.cte, theta, a), abs=1e-9)


def test_width_error_uses_the_hull_point_farthest_from_the_line():
    rect = np.array([[L / 2, B / 2], [L / 2, -B / 2], [-L / 2, -B / 2], [-L / 2, B / 2]])
    wps = [[0.0, 0.0, 2.0], [2000.0, 0.0, 3.0]]
    out = _one(wps, 500.0, 10.0, 0.0, hull=rect)  # parallel to the line, 10 m north of it
    assert out.we == pytest.approx(10.0 + B / 2)
    out = _one(wps, 500.0, -10.0, math.pi / 2, hull=rect)  # across it, centre 10 m south: bow at +83.2
    assert out.cte == pytest.approx(-10.0)
    assert out.we == pytest.approx(-10.0 - L / 2)  # stern at -103.2 is farther than the bow at +83.2


def test_leg_switching_inside_and_after_areas():
    wps = [[0.0, 0.0, 2.0], [500.0, 0.0, 3.0], [500.0, 500.0, 4.0]]
    # switched early (inside R_w of waypoint 1) but not yet past it: measured against the first leg
    out = _one(wps, 470.0, 10.0, idx=2)
    assert out.leg == 1 and out.cte == pytest.approx(10.0)
    # past the orthogonal line through waypoint 1: the current (north-going) leg, east of it is negative
    out = _one(wps, 505.0, 50.0, idx=2)
    assert out.leg == 2 and out.cte == pytest.approx(-5.0)
    # after area (missed waypoint): far beyond waypoint 1 and east of the second leg
    out = _one(wps, 520.0, 100.0, idx=2)
    assert out.leg == 2 and out.cte == pytest.approx(-20.0)
    # first leg: never looks back
    out = _one(wps, -20.0, 5.0, idx=1)
    assert out.leg == 1 and out.cte == pytest.approx(5.0)
    assert out.distance_to_final == pytest.approx(math.hypot(520.0, 495.0))


def test_leg_rule_after_a_sharp_turn_measures_against_the_new_leg():
    """Review fix.  E.4's rule (previous leg while the ship has not passed the orthogonal line through the
    corner waypoint) was written for the monograph's gentle turns (at most ~25 deg).  After a turn of 90 deg
    or more a ship sailing the new leg on the inside of the corner never passes that line, and its cte was
    measured against the previous leg: 490 m for a ship 10 m from its path below, up to 1.4 km on a U-turn
    path.  Rule now: in that region the previous leg is kept unless the ship is already along the new leg
    (past the corner's orthogonal to the new leg) and nearer to the new leg's line.  Oracle: plane geometry."""
    square = [[0.0, 0.0, 2.0], [1000.0, 0.0, 3.0], [1000.0, 1000.0, 3.0], [0.0, 1000.0, 3.0]]
    out = _one(square, 510.0, 990.0, idx=3)  # on the west-going leg, 10 m south of it (inside the corner)
    assert out.leg == 3 and out.cte == pytest.approx(-10.0)
    out = _one(square, 960.0, 240.0, idx=2)  # on the north-going leg, 40 m west of it
    assert out.leg == 2 and out.cte == pytest.approx(40.0)
    hairpin = [[0.0, 0.0, 2.0], [1000.0, 0.0, 3.0], [0.0, 300.0, 3.0]]  # a 163 deg turn
    out = _one(hairpin, 500.0, 160.0, idx=2)  # 10 m north of the return leg y = 300 - 0.3 x
    assert out.leg == 2 and out.cte == pytest.approx(10.0 / math.hypot(1.0, 0.3))
    # still the previous leg while the ship is nearer to it, as E.4 (switched early inside R_w)
    out = _one(square, 985.0, -3.0, idx=2)
    assert out.leg == 1 and out.cte == pytest.approx(-3.0)


def test_meter_and_batch_agree():
    wps = np.array([[0.0, 0.0, 2.0], [500.0, 500.0, 3.0], [1000.0, 1000.0, 4.0]])
    rng = np.random.default_rng(3)
    n = 200
    xs = np.linspace(0, 1000, n) + rng.normal(0, 10, n)
    ys = np.linspace(0, 1000, n) + rng.normal(0, 10, n)
    th = np.full(n, 0.8)
    idx = np.where(xs < 480, 1.0, 2.0)
    cte, we = np.zeros(n), np.zeros(n)
    track_errors(wps, centreline_points(L), xs, ys, th, idx, cte, we)
    m = PathErrorMeter(wps, centreline_points(L))
    for i in range(n):
        c, w = m.step(xs[i], ys[i], th[i], idx[i])
        assert (c, w) == (cte[i], we[i])
    assert m.cte_mean == pytest.approx(np.abs(cte).mean())
    assert m.we_max == pytest.approx(np.abs(we).max())
    assert m.ate == pytest.approx(math.hypot(xs[-1] - 1000, ys[-1] - 1000))


def test_summary_and_success_rule():
    cte = np.array([-10.0, 20.0, 5.0])
    we = np.array([30.0, -40.0, 10.0])
    s = summarize(cte, we, ate=20.0, R_w_final=50.0, beam=B, finish_time_s=812.3)
    assert s["cte_mean"] == pytest.approx(35 / 3) and s["cte_max"] == 20.0
    assert s["we_mean"] == pytest.approx(80 / 3) and s["we_max"] == 40.0
    assert s["reached_final"] and s["success"] and s["finish_time_s"] == 812.3
    assert not summarize(cte * 2, we, ate=20.0, R_w_final=50.0, beam=B)["success"]  # 23.3 m >= 16.1 m
    far = summarize(cte, we, ate=60.0, R_w_final=50.0, beam=B, finish_time_s=900.0)
    assert not far["reached_final"] and not far["success"] and far["finish_time_s"] is None
