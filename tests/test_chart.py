"""ENC charts as a channel source (shipsim.environment.chart): a small S-57 cell written here (tests/s57cell.py) and
read back by GDAL's S57 driver; the channel's widths checked against the polygon it was drawn from, the depth grid
against the chart's own values."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyproj
import pytest
import shapely

from s57cell import write_cell
from shipsim.environment.bathymetry import depth_along
from shipsim.errors import ConfigError
from shipsim.studies.config import study_from_dict
from shipsim.studies.outcome import compute_run

UTM = "EPSG:32631"
X0, Y0 = 570_000.0, 5_758_000.0
CENTRE = [[X0, Y0], [X0 + 4000.0, Y0], [X0 + 6000.0, Y0 + 900.0]]
HALF = (110.0, 90.0)


def _lonlat(g: shapely.Geometry) -> list[tuple[float, float]]:
    tf = pyproj.Transformer.from_crs(UTM, "EPSG:4326", always_xy=True)
    return [tf.transform(x, y) for x, y in np.asarray(g.exterior.coords)]


def make_chart(path: Path) -> Path:
    """A cell with a depth area (10-20 m, land in its north-east corner) around a dredged channel (DRGARE
    'approach', 15 m, legs 220 and 180 m wide) and four soundings."""
    legs = [shapely.LineString([CENTRE[k], CENTRE[k + 1]]).buffer(h, cap_style="flat", join_style="mitre")
            for k, h in enumerate(HALF)]
    channel = shapely.union_all([*legs, shapely.Point(CENTRE[1]).buffer(min(HALF), 32)]).simplify(0.5)
    # the depth area: a box less its north-east corner (land there, inside the chart's grid)
    area = shapely.box(X0 - 1500.0, Y0 - 1500.0, X0 + 7500.0, Y0 + 2500.0).difference(
        shapely.box(X0 + 6800.0, Y0 + 1800.0, X0 + 7600.0, Y0 + 2600.0))
    tf = pyproj.Transformer.from_crs(UTM, "EPSG:4326", always_xy=True)
    soundings = [(*tf.transform(X0 + dx, Y0 + dy), d) for dx, dy, d in
                 ((-1000.0, -1000.0, 12.0), (7000.0, -1000.0, 18.0), (-1000.0, 2000.0, 14.0),
                  (3000.0, 2000.0, 25.0))]
    return write_cell(path, [("DEPARE", _lonlat(area), {"DRVAL1": "10.0", "DRVAL2": "20.0"}),
                             ("DRGARE", _lonlat(channel), {"DRVAL1": "15.0", "OBJNAM": "approach"})], soundings)


def _study(channel: dict) -> dict:
    return {"name": "chart", "runs": 1, "autopilot": "robust", "channel": {"speed": 4.0, **channel},
            "start": {"u": 4.0}, "conditions": [{"tide_m": 1.0}]}


def test_a_chart_gives_the_channels_widths_depth_and_bathymetry(tmp_path: Path) -> None:
    cell = make_chart(tmp_path / "TEST0001.000")
    s = study_from_dict(_study({"chart": str(cell), "dredged_area": "approach", "centreline": CENTRE, "crs": UTM}))
    # the dredged polygon's width across each leg (its vertices stored to 1e-7 deg, about a centimetre)
    assert s.channel.widths == pytest.approx([2 * HALF[0], 2 * HALF[1]], abs=0.05)
    assert s.channel.depth == 15.0 and s.channel.bathymetry == str(cell)
    # the grid: the dredged depth inside the channel, the soundings (clipped to the depth area's 10-20 m) outside
    along = depth_along(str(cell), UTM, np.array([[X0 + 1000.0, Y0], [X0 + 5000.0, Y0 + 450.0]]))
    assert np.allclose(along, 15.0)
    at = depth_along(str(cell), UTM, np.array([[X0 - 1000.0, Y0 - 1000.0], [X0 + 3000.0, Y0 + 2000.0]]))
    assert at[0] == pytest.approx(12.0, abs=0.05) and at[1] == pytest.approx(20.0)  # 25 m clipped to DRVAL2 20
    assert np.isnan(depth_along(str(cell), UTM, np.array([[X0 + 7200.0, Y0 + 2200.0]])))[0]  # land: no data
    out = compute_run(s, 0)
    assert 15.0 + 1.0 - 8.5 - 1.0 < float(out.bins["ukc_min_m"].min()) < 15.0 + 1.0 - 8.5  # UKC less the squat


def test_bad_chart_inputs_are_clear_errors(tmp_path: Path) -> None:
    cell = make_chart(tmp_path / "TEST0001.000")
    with pytest.raises(ConfigError, match=r"no dredged area 'outer' in .*approach \(LNAM"):
        study_from_dict(_study({"chart": str(cell), "dredged_area": "outer", "centreline": CENTRE, "crs": UTM}))
    with pytest.raises(ConfigError, match="give crs"):
        study_from_dict(_study({"chart": str(cell), "centreline": CENTRE}))
    with pytest.raises(ConfigError, match="no such file"):
        study_from_dict(_study({"chart": str(tmp_path / "none.000"), "centreline": CENTRE, "crs": UTM}))
    with pytest.raises(ConfigError, match="outside the channel polygon"):
        study_from_dict(_study({"chart": str(cell), "centreline": [[X0, Y0 + 3000.0], [X0 + 4000.0, Y0 + 3000.0]],
                                "crs": UTM}))
