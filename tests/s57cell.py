"""A minimal S-57 ENC cell writer for the tests: ISO/IEC 8211 records written byte by byte, read back by GDAL's own
S57 driver (through pyogrio), which is the oracle.

GDAL's S-57 writer cannot be driven through pyogrio (it pre-creates its object-class layers and refuses
CreateLayer), so the tests encode the few records a chart needs here: the data set's DSID/DSSI and DSPM records
(WGS 84, coordinates x 1e7, soundings x 10), connected nodes and edges (chain-node topology: each area one closed
edge from a node back to itself), isolated nodes with 3-D soundings, and feature records (FRID, FOID, ATTF, FSPT)
of any object class with attributes.  Codes (OBJL, ATTL) come from GDAL's S-57 dictionary beside pyogrio
(s57objectclasses.csv, s57attributes.csv).
"""

from __future__ import annotations

import csv
import os
import struct
from pathlib import Path

import pyogrio

UT = b"\x1f"
FT = b"\x1e"
COMF = 10_000_000
SOMF = 10

# tag, field name, data structure code, data type code, array descriptor, formats
FIELDS: list[tuple[str, str, str, str, str, str]] = [
    ("0000", "", "0", "0", "", ""),
    ("0001", "ISO 8211 Record Identifier", "0", "5", "", "(b12)"),
    ("DSID", "Data set identification field", "1", "6",
     "RCNM!RCID!EXPP!INTU!DSNM!EDTN!UPDN!UADT!ISDT!STED!PRSP!PSDN!PRED!PROF!AGEN!COMT",
     "(b11,b14,b11,b11,A,A,A,A(8),A(8),R(4),b11,A,A,b11,b12,A)"),
    ("DSSI", "Data set structure information field", "1", "6",
     "DSTR!AALL!NALL!NOMR!NOCR!NOGR!NOLR!NOIN!NOCN!NOED!NOFA", "(b11,b11,b11,b14,b14,b14,b14,b14,b14,b14,b14)"),
    ("DSPM", "Data set parameter field", "1", "6",
     "RCNM!RCID!HDAT!VDAT!SDAT!CSCL!DUNI!HUNI!PUNI!COUN!COMF!SOMF!COMT",
     "(b11,b14,b11,b11,b11,b14,b11,b11,b11,b11,b14,b14,A)"),
    ("VRID", "Vector record identifier field", "1", "6", "RCNM!RCID!RVER!RUIN", "(b11,b14,b12,b11)"),
    ("VRPT", "Vector record pointer field", "2", "6", "*NAME!ORNT!USAG!TOPI!MASK", "(B(40),b11,b11,b11,b11)"),
    ("SG2D", "2-D coordinate field", "2", "5", "*YCOO!XCOO", "(b24,b24)"),
    ("SG3D", "3-D coordinate (sounding array) field", "2", "5", "*YCOO!XCOO!VE3D", "(b24,b24,b24)"),
    ("FRID", "Feature record identifier field", "1", "6", "RCNM!RCID!PRIM!GRUP!OBJL!RVER!RUIN",
     "(b11,b14,b11,b11,b12,b12,b11)"),
    ("FOID", "Feature object identifier field", "1", "6", "AGEN!FIDN!FIDS", "(b12,b14,b12)"),
    ("ATTF", "Feature record attribute field", "2", "6", "*ATTL!ATVL", "(b12,A)"),
    ("FSPT", "Feature record to spatial record pointer field", "2", "6", "*NAME!ORNT!USAG!MASK", "(B(40),b11,b11,b11)"),
]
TAG_PAIRS = "0001DSID" "DSIDDSSI" "0001DSPM" "0001VRID" "VRIDVRPT" "VRIDSG2D" "VRIDSG3D" "0001FRID" "FRIDFOID" \
            "FRIDATTF" "FRIDFSPT"


def _codes(name: str) -> dict[str, int]:
    with open(os.path.join(pyogrio.get_gdal_data_path(), name), newline="", encoding="latin-1") as f:
        return {row[2]: int(row[0]) for row in csv.reader(f) if row and row[0].isdigit()}


def _record(fields: list[tuple[str, bytes]], leader_id: bytes, control_length: bytes = b"  ",
            extra: bytes = b" ! ") -> bytes:
    """One ISO 8211 record: leader, directory (tag, length 3-6 digits, position) and the field area."""
    area = b"".join(data for _, data in fields)
    size_len = max(3, len(str(max(len(d) for _, d in fields))))
    size_pos = max(4, len(str(len(area))))
    directory = b""
    pos = 0
    for tag, data in fields:
        directory += tag.encode() + str(len(data)).zfill(size_len).encode() + str(pos).zfill(size_pos).encode()
        pos += len(data)
    directory += FT
    base = 24 + len(directory)
    total = base + len(area)
    leader = (str(total).zfill(5).encode() + (b"3" if leader_id == b"L" else b" ") + leader_id
              + (b"E1 " if leader_id == b"L" else b"   ") + control_length + str(base).zfill(5).encode() + extra
              + str(size_len).encode() + str(size_pos).encode() + b"0" + b"4")
    assert len(leader) == 24
    return leader + directory + area


def _ddr() -> bytes:
    fields = []
    for tag, name, struct_code, type_code, descr, fmt in FIELDS:
        body = (struct_code + type_code + "00;&   ").encode() + name.encode()
        if tag == "0000":
            body += UT + TAG_PAIRS.encode()
        else:
            body += UT + descr.encode() + UT + fmt.encode()
        fields.append((tag, body + FT))
    return _record(fields, b"L", b"09")


def _a(text: str) -> bytes:
    return text.encode("latin-1") + UT


def _name(rcnm: int, rcid: int) -> bytes:
    return struct.pack("<BI", rcnm, rcid)


def write_cell(path: str | Path, areas: list[tuple[str, list[tuple[float, float]], dict[str, str]]],
               soundings: list[tuple[float, float, float]] = ()) -> Path:
    """Write an S-57 cell: ``areas`` as (object class acronym, closed ring of (lon, lat), attributes by acronym),
    ``soundings`` as (lon, lat, depth m) in one SOUNDG feature."""
    objl, attl = _codes("s57objectclasses.csv"), _codes("s57attributes.csv")
    records = [_ddr()]
    index = [1]

    def rec(fields: list[tuple[str, bytes]]) -> None:
        records.append(_record([("0001", struct.pack("<H", index[0]) + FT), *fields], b"D"))
        index[0] += 1

    n_feat = len(areas) + (1 if soundings else 0)
    rec([("DSID", struct.pack("<BIBB", 10, 1, 1, 1) + _a(Path(path).name) + _a("1") + _a("0") + b"20261222"
          + b"20261222" + b"03.1" + struct.pack("<B", 1) + _a("") + _a("2.0") + struct.pack("<BH", 1, 550)
          + _a("shipsim test cell") + FT),
         ("DSSI", struct.pack("<BBB8I", 2, 1, 1, 0, 0, n_feat, 0, 1 if soundings else 0, len(areas), len(areas), 0)
          + FT)])
    rec([("DSPM", struct.pack("<BIBBBIBBBBII", 20, 1, 2, 17, 23, 10_000, 1, 1, 1, 1, COMF, SOMF) + _a("") + FT)])

    def xy(lon: float, lat: float) -> bytes:
        return struct.pack("<ii", round(lat * COMF), round(lon * COMF))

    for k, (_, ring, _) in enumerate(areas, start=1):
        pts = list(ring)
        if pts[0] == pts[-1]:
            pts = pts[:-1]
        rec([("VRID", struct.pack("<BIHB", 120, k, 1, 1) + FT), ("SG2D", xy(*pts[0]) + FT)])  # connected node
        rec([("VRID", struct.pack("<BIHB", 130, k, 1, 1) + FT),  # the edge from the node around and back
             ("VRPT", _name(120, k) + bytes([255, 255, 1, 255]) + _name(120, k) + bytes([255, 255, 2, 255]) + FT),
             ("SG2D", b"".join(xy(*p) for p in pts[1:]) + FT)])
    if soundings:
        rec([("VRID", struct.pack("<BIHB", 110, 1, 1, 1) + FT),
             ("SG3D", b"".join(xy(lon, lat) + struct.pack("<i", round(d * SOMF)) for lon, lat, d in soundings)
              + FT)])
    for k, (cls, _, attrs) in enumerate(areas, start=1):
        att = b"".join(struct.pack("<H", attl[a]) + _a(v) for a, v in attrs.items())
        fields = [("FRID", struct.pack("<BIBBHHB", 100, k, 3, 2, objl[cls], 1, 1) + FT),
                  ("FOID", struct.pack("<HIH", 550, 1000 + k, 1) + FT)]
        if att:
            fields.append(("ATTF", att + FT))
        fields.append(("FSPT", _name(130, k) + bytes([1, 1, 2]) + FT))
        rec(fields)
    if soundings:
        rec([("FRID", struct.pack("<BIBBHHB", 100, len(areas) + 1, 1, 2, objl["SOUNDG"], 1, 1) + FT),
             ("FOID", struct.pack("<HIH", 550, 2000, 1) + FT),
             ("FSPT", _name(110, 1) + bytes([255, 255, 255]) + FT)])
    out = Path(path)
    out.write_bytes(b"".join(records))
    return out
