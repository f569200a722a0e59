"""GIS files in and out of a study: a channel read from a vector file (pyogrio/GDAL), its sailing CRS (pyproj),
and the study's GeoPackage (``study.gpkg``).

Reading (``[channel] file = ...``): any vector format GDAL reads (GeoPackage, GeoJSON, Shapefile, KML, ...).  The
centreline is the first line feature of ``layer`` (or of the features ``centreline_where`` selects, an OGR SQL
``WHERE`` clause), its vertices the track sailed from first to last; the channel polygon, when there is one, the
first polygon feature of ``polygon_layer`` (default: the same layer) or of ``polygon_where``.  The sailing CRS
is ``crs`` when given (it must be projected), else the file's own when projected, else the UTM zone of the
centreline's centroid (pyproj's database).  Each leg's width is the polygon's narrowest width across the leg
(measured on normals at 9 stations along it, the piece of each normal around the centreline), unless the study
gives ``width`` or ``widths``.  Every output keeps the sailing CRS's coordinates, and ``study.gpkg`` carries it.

Writing (:func:`write_geopackage`): layers ``centreline``, ``edges`` (port, starboard), ``tracks`` (one line per
run, decimated), ``envelopes`` (95 % and 99 %, port and starboard) and ``contacts`` (one point per run and bin
where the swept path left the channel, at that run's largest excursion there).
"""

from __future__ import annotations

import contextlib
import functools
import warnings
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from shipsim.errors import ConfigError

if TYPE_CHECKING:
    from shipsim.studies.stats import StudySummary

STATIONS = 9
"""Normals per leg on which the polygon's width is measured."""


def _read_layer(path: str, layer: str | None, where: str | None, key: str) -> tuple[list[Any], str | None]:
    import pyogrio
    import shapely

    try:
        meta, _, geometry, _ = pyogrio.raw.read(path, layer=layer, where=where)
    except Exception as exc:
        raise ConfigError(f"{key}: cannot read {path}" + (f" layer {layer!r}" if layer else "") +
                          (f" where {where!r}" if where else "") + f": {exc}") from exc
    geoms = [g for g in shapely.from_wkb(geometry) if g is not None and not g.is_empty] if geometry is not None else []
    return geoms, meta.get("crs")


def sailing_crs(file_crs: Any, lonlat_centroid: tuple[float, float] | None, crs: str | None) -> Any:
    """The projected CRS a channel is sailed in: ``crs`` if given, the file's when projected, else the UTM zone of
    the centroid (lon, lat)."""
    import pyproj
    from pyproj.aoi import AreaOfInterest
    from pyproj.database import query_utm_crs_info

    if crs is not None:
        return pyproj.CRS.from_user_input(crs)
    if file_crs.is_projected:
        return file_crs
    assert lonlat_centroid is not None
    lon, lat = lonlat_centroid
    info = query_utm_crs_info(datum_name="WGS 84", area_of_interest=AreaOfInterest(lon, lat, lon, lat))
    return pyproj.CRS.from_epsg(int(info[0].code))


@functools.lru_cache(maxsize=16)
def read_channel_file(path: str, layer: str | None, centreline_where: str | None, polygon_layer: str | None,
                      polygon_where: str | None, crs: str | None) -> tuple[list[list[float]], list[float] | None, str]:
    """(centreline vertices [x, y] in the sailing CRS, each leg's width from the polygon or None, the sailing CRS
    as 'AUTHORITY:CODE' or WKT) of a channel file; ConfigError naming ``channel.file`` otherwise."""
    import pyproj
    import shapely

    key = "channel.file"
    if not Path(path).is_file():
        raise ConfigError(f"{key}: no such file: {path}")
    geoms, file_crs_text = _read_layer(path, layer, centreline_where, key)
    if not file_crs_text:
        raise ConfigError(f"{key}: {path} has no CRS (missing CRS): give the file one (a .prj beside a "
                          "Shapefile, the layer's SRS in a GeoPackage)")
    file_crs = pyproj.CRS.from_user_input(file_crs_text)
    lines = [g for g in geoms if g.geom_type in ("LineString", "MultiLineString")]
    if not lines:
        raise ConfigError(f"{key}: {path} has no line feature for the centreline" +
                          (f" in layer {layer!r}" if layer else "") +
                          (f" where {centreline_where!r}" if centreline_where else ""))
    line = lines[0] if lines[0].geom_type == "LineString" else shapely.line_merge(lines[0])
    if line.geom_type != "LineString":
        raise ConfigError(f"{key}: the centreline feature of {path} is not one connected line")
    polys: list[Any] = []
    if polygon_layer is not None or polygon_where is not None:
        pgeoms, _ = _read_layer(path, polygon_layer if polygon_layer is not None else layer, polygon_where, key)
        polys = [g for g in pgeoms if g.geom_type in ("Polygon", "MultiPolygon")]
        if not polys:
            raise ConfigError(f"{key}: no polygon feature in {path}" +
                              (f" layer {polygon_layer!r}" if polygon_layer else "") +
                              (f" where {polygon_where!r}" if polygon_where else ""))
    else:
        polys = [g for g in geoms if g.geom_type in ("Polygon", "MultiPolygon")]
    centroid = None
    if not file_crs.is_projected:
        c = line.centroid
        centroid = (float(c.x), float(c.y))
    target = sailing_crs(file_crs, centroid, crs)
    tf = pyproj.Transformer.from_crs(file_crs, target, always_xy=True)

    def project(g: Any) -> Any:
        return shapely.transform(g, lambda xy: np.column_stack(tf.transform(xy[:, 0], xy[:, 1])))

    line_m = project(line)
    pts = np.asarray(line_m.coords)[:, :2]
    widths = leg_widths(pts, project(polys[0])) if polys else None
    auth = target.to_authority()
    return pts.tolist(), widths, f"{auth[0]}:{auth[1]}" if auth else target.to_wkt()


def leg_widths(pts: np.ndarray, polygon: Any, key: str = "channel.file") -> list[float]:
    """Each leg's narrowest width (m) of ``polygon`` across the centreline ``pts`` (float64[n, 2]); errors name
    ``key``."""
    import shapely

    if not polygon.is_valid:
        polygon = shapely.make_valid(polygon)
    reach = 2.0 * float(np.hypot(*np.ptp(np.asarray(polygon.exterior.coords if polygon.geom_type == "Polygon"
                                                        else polygon.convex_hull.exterior.coords), axis=0)))
    out = []
    for k in range(pts.shape[0] - 1):
        a, b = pts[k], pts[k + 1]
        d = b - a
        length = float(np.hypot(*d))
        t = d / length
        nrm = np.array([-t[1], t[0]])
        best = np.inf
        for f in np.linspace(0.05, 0.95, STATIONS):
            p = a + f * d
            cut = shapely.intersection(shapely.LineString([p - reach * nrm, p + reach * nrm]), polygon)
            here = shapely.Point(p)
            pieces = [g for g in getattr(cut, "geoms", [cut]) if not g.is_empty and g.distance(here) < 1e-6]
            if pieces:
                best = min(best, float(pieces[0].length))
        if not np.isfinite(best):
            raise ConfigError(f"{key}: leg {k + 1} of the centreline lies outside the channel polygon")
        out.append(best)
    return out


@contextlib.contextmanager
def _written_whole(path: Path) -> Iterator[Path]:
    """A temporary name beside ``path`` to write a GeoPackage to, moved onto ``path`` once the block ends well and
    removed when it raises (a reader never sees half a file; GDAL wants the .gpkg extension, and the study folder
    clears the name when a killed study left it).  SQLite's syncs are off meanwhile: it syncs at every layer's
    commit, and a sync after a study has written hundreds of megabytes of time series waits for the disk to take
    them all (about a second here), for nothing, as the file is moved into place only once complete."""
    import pyogrio

    out = path.with_name(f".{path.stem}.tmp{path.suffix or '.gpkg'}")
    out.unlink(missing_ok=True)
    previous = pyogrio.get_gdal_config_option("OGR_SQLITE_SYNCHRONOUS")
    pyogrio.set_gdal_config_options({"OGR_SQLITE_SYNCHRONOUS": "OFF"})
    try:
        yield out
    except BaseException:
        out.unlink(missing_ok=True)
        raise
    finally:
        pyogrio.set_gdal_config_options({"OGR_SQLITE_SYNCHRONOUS": previous})
    out.replace(path)


def write_geopackage(summary: StudySummary, path: str | Path) -> Path:
    """Write the study's geometry (see the module docstring) to a GeoPackage in the channel's CRS (none: the
    study's own metres, written without a CRS)."""
    import pyogrio.raw
    import shapely

    from shipsim.studies.channel import centreline as centreline_of
    from shipsim.studies.report import map_lines

    final = Path(path)
    g = map_lines(summary)
    crs = summary.study.channel.crs
    with _written_whole(final) as out:

        def layer(name: str, geoms: Any, fields: dict[str, np.ndarray], kind: str) -> None:
            if len(geoms) == 0:
                return
            names = list(fields)
            with warnings.catch_warnings():  # a channel in local metres has no CRS, on purpose
                warnings.filterwarnings("ignore", message="'crs' was not provided")
                pyogrio.raw.write(str(out), shapely.to_wkb(np.asarray(geoms, dtype=object)),
                                  [np.asarray(fields[n]) for n in names], names, layer=name, driver="GPKG",
                                  geometry_type=kind, crs=crs, append=out.exists())

        layer("centreline", [shapely.LineString(g["centreline"])], {"name": np.array([summary.study.name])},
              "LineString")
        edges = g["edges"]
        layer("edges", [shapely.LineString(edges["port"]), shapely.LineString(edges["starboard"])],
              {"side": np.array(["port", "starboard"])}, "LineString")
        tracks = [t for t in g["tracks"] if len(t["x"]) >= 2]
        layer("tracks", [shapely.LineString(np.column_stack([t["x"], t["y"]])) for t in tracks],
              {"run": np.array([t["index"] for t in tracks], dtype=np.int64),
               "condition": np.array([t["condition"] for t in tracks], dtype=np.int64),
               "status": np.array([t["status"] for t in tracks]),
               "contact": np.array([int(bool(t["contact"])) for t in tracks], dtype=np.int64)}, "LineString")
        env = [(k, np.asarray(v, dtype=float)) for k, v in g["envelopes"].items()]
        env = [(k, v[np.all(np.isfinite(v), axis=1)]) for k, v in env]
        env = [(k, v) for k, v in env if v.shape[0] >= 2]
        layer("envelopes", [shapely.LineString(v) for _, v in env],
              {"side": np.array([k.split("_")[0] for k, _ in env]),
               "quantile": np.array([int(k.split("_p")[1]) for k, _ in env], dtype=np.int64)}, "LineString")
        # contacts: per run and contact bin, the point of its largest excursion on the side that left the channel
        cl = centreline_of(summary.study.channel)
        px, py, runs, sides, chain = [], [], [], [], []
        for o in summary.outcomes:
            b = o.bins
            hit = b["contact"].to_numpy(bool)
            if not hit.any():
                continue
            half = 0.5 * b["channel_width_m"].to_numpy(np.float64)[hit]
            port = b["port_m"].to_numpy(np.float64)[hit]
            on_port = port > half
            off = np.where(on_port, port, -b["stbd_m"].to_numpy(np.float64)[hit])
            ch = b["chainage_m"].to_numpy(np.float64)[hit]
            s = np.minimum(ch + 0.5 * summary.study.bin_m, float(cl.chainage[-1]))
            leg = np.clip(np.searchsorted(cl.chainage, s, side="right") - 1, 0, cl.x.size - 2)
            a = s - cl.chainage[leg]
            x, y = cl.x[leg] + a * cl.tx[leg], cl.y[leg] + a * cl.ty[leg]
            px.append(x - off * cl.ty[leg])
            py.append(y + off * cl.tx[leg])
            runs.append(np.full(ch.size, o.index, dtype=np.int64))
            sides.append(np.where(on_port, "port", "starboard"))
            chain.append(ch)
        if px:
            layer("contacts", shapely.points(np.concatenate(px), np.concatenate(py)),
                  {"run": np.concatenate(runs), "side": np.concatenate(sides),
                   "chainage_m": np.concatenate(chain)}, "Point")
    return final


__all__ = ["STATIONS", "leg_widths", "read_channel_file", "sailing_crs", "write_geopackage"]
