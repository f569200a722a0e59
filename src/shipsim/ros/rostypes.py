"""DDS types derived from the ROS 2 interface files, ROS 2 names, and RIHS01 type hashes.

Every type here is built from :mod:`shipsim.ros.msgdefs` (the ``.msg`` / ``.srv`` text), never written by hand:

* messages become ``cyclonedds`` ``IdlStruct`` dataclasses named as rmw_cyclonedds names them,
  ``pkg::msg::dds_::Type_``, so a ROS 2 node matches them by type name;
* a service becomes ``pkg::srv::dds_::Name_Request_`` / ``Name_Response_`` with rmw_cyclonedds' request
  header (``uint64 guid; int64 seq``, fields ``guid`` and ``seq``) in front of the ROS fields.  The names
  matter only between Python peers (which exchange XTypes type information, so member names must agree); they
  are those of ros2-interop.md's verified sketch.  A ``.srv`` field named ``guid`` or ``seq`` is rejected;
* :func:`rihs01` is ROS 2's type hash (rosidl ``calculate_type_hash``: the type description without defaults,
  ``json.dumps``, SHA-256), with ``char`` hashed as ``uint8`` as rosidl does.

``precise=True`` builds the float64 twins used by the lockstep graph (same layout with every ``float32``
widened to ``float64``, package ``shipsim_lockstep``): see docs/ros2.md for why.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import struct
from typing import Any

from cyclonedds.idl import IdlMeta, IdlStruct
from cyclonedds.idl import types as t

from shipsim.errors import ConfigError
from shipsim.ros.msgdefs import FieldDef, MsgDef, Registry, load_registry

_SEQUENCE: Any = t.sequence  # the cyclonedds generics, typed loosely (mypy cannot index them)
_ARRAY: Any = t.array
_BOUNDED_STR: Any = t.bounded_str

HEADER_FIELDS = ("guid", "seq")
"""Names of rmw_cyclonedds' request header fields in our service structs."""

PRECISE_PACKAGE = "shipsim_lockstep"

_PRIM: dict[str, Any] = {
    "bool": bool, "byte": t.byte, "char": t.uint8, "float32": t.float32, "float64": t.float64,
    "int8": t.int8, "uint8": t.uint8, "int16": t.int16, "uint16": t.uint16, "int32": t.int32,
    "uint32": t.uint32, "int64": t.int64, "uint64": t.uint64, "string": str, "wstring": str,
}
_ZERO: dict[str, object] = {"bool": False, "string": "", "wstring": "", "float32": 0.0, "float64": 0.0}


def dds_type_name(name: str, precise: bool = False) -> str:
    """``pkg/msg/Type`` -> ``pkg::msg::dds_::Type_`` (rmw_cyclonedds' mangling)."""
    pkg, kind, short = name.split("/")
    if precise:
        pkg = PRECISE_PACKAGE
    return f"{pkg}::{kind}::dds_::{short}_"


def ros_type_name(dds_name: str) -> str:
    """``pkg::msg::dds_::Type_`` -> ``pkg/msg/Type`` (the graph's demangling)."""
    pkg, kind, _dds, short = dds_name.split("::")
    return f"{pkg}/{kind}/{short[:-1]}"


class TypeFactory:
    """Builds (and caches) the IdlStruct classes of a registry."""

    def __init__(self, registry: Registry | None = None, precise: bool = False) -> None:
        self.registry = registry or load_registry()
        self.precise = precise
        self._cache: dict[str, type[IdlStruct]] = {}

    def _elem(self, f: FieldDef) -> Any:
        if f.is_primitive:
            if self.precise and f.type == "float32":
                return t.float64
            if f.type in ("string", "wstring") and f.string_bound:
                return _BOUNDED_STR[f.string_bound]
            return _PRIM[f.type]
        return self.msg(f.type)

    def _annotation(self, f: FieldDef) -> Any:
        elem = self._elem(f)
        if f.array is None:
            return elem
        if f.array == 0:
            return _SEQUENCE[elem]
        if f.bounded:
            return _SEQUENCE[elem, f.array]
        return _ARRAY[elem, f.array]

    def _default(self, f: FieldDef) -> Any:
        if f.array is not None:
            if f.array > 0 and not f.bounded:
                fill = self._scalar_default(f, None)
                return dataclasses.field(default_factory=lambda: [fill] * (f.array or 0))
            values = list(f.default) if isinstance(f.default, list) else []
            return dataclasses.field(default_factory=lambda: list(values))
        if not f.is_primitive:
            cls = self.msg(f.type)
            return dataclasses.field(default_factory=cls)
        return self._scalar_default(f, f.default)

    @staticmethod
    def _scalar_default(f: FieldDef, value: object) -> object:
        if value is not None:
            return value
        return _ZERO.get(f.type, 0)

    def _build(self, m: MsgDef, header: bool) -> type[IdlStruct]:
        typename = dds_type_name(m.name, self.precise)
        class_name = m.short
        namespace: dict[str, Any] = dict(IdlMeta.__prepare__(class_name, (IdlStruct,), typename=typename))
        ann = namespace["__annotations__"]
        if header:
            clash = [f.name for f in m.fields if f.name in HEADER_FIELDS]
            if clash:
                raise ConfigError(f"{m.name}: field name(s) {clash} clash with the rmw_cyclonedds request header")
            ann[HEADER_FIELDS[0]] = t.uint64
            ann[HEADER_FIELDS[1]] = t.int64
            namespace[HEADER_FIELDS[0]] = 0
            namespace[HEADER_FIELDS[1]] = 0
        for f in m.fields:
            ann[f.name] = self._annotation(f)
            namespace[f.name] = self._default(f)
        namespace["__doc__"] = f"{m.name} (derived from its interface file)\n\n{m.text}"
        namespace["__module__"] = __name__
        cls: Any = IdlMeta(class_name, (IdlStruct,), namespace)
        built: type[IdlStruct] = dataclasses.dataclass(cls)
        return built

    def msg(self, name: str) -> Any:
        """The IdlStruct class of a message (``pkg/msg/Type``)."""
        if name not in self._cache:
            self._cache[name] = self._build(self.registry.msg(name), header=False)
        return self._cache[name]

    def srv(self, name: str) -> tuple[Any, Any]:
        """The (request, response) IdlStruct classes of a service (``pkg/srv/Name``), with the request header."""
        s = self.registry.srvs[name]
        key_req, key_resp = s.request.name + "#wire", s.response.name + "#wire"
        if key_req not in self._cache:
            self._cache[key_req] = self._build(s.request, header=True)
            self._cache[key_resp] = self._build(s.response, header=True)
        return self._cache[key_req], self._cache[key_resp]


_FACTORIES: dict[bool, TypeFactory] = {}


def factory(precise: bool = False) -> TypeFactory:
    """The shared type factory on the default registry."""
    if precise not in _FACTORIES:
        _FACTORIES[precise] = TypeFactory(precise=precise)
    return _FACTORIES[precise]


def msg_type(name: str, precise: bool = False) -> Any:
    """Shorthand: the IdlStruct of message ``name`` (``std_msgs/msg/Float32``, ``pkg/msg/State``)."""
    return factory(precise).msg(name)


def srv_types(name: str) -> tuple[Any, Any]:
    """Shorthand: the (request, response) IdlStructs of service ``name``."""
    return factory().srv(name)


# --- RIHS01 -------------------------------------------------------------------------------------------------

_TYPE_ID = {
    "int8": 2, "uint8": 3, "int16": 4, "uint16": 5, "int32": 6, "uint32": 7, "int64": 8, "uint64": 9,
    "float32": 10, "float64": 11, "char": 3,  # rosidl maps msg 'char' to uint8 before hashing
    "wchar": 14, "bool": 15, "byte": 16, "string": 17, "wstring": 18,
}
_NESTED, _BOUNDED_STRING, _BOUNDED_WSTRING = 1, 21, 22
_FIXED_ARRAY, _BOUNDED_SEQ, _UNBOUNDED_SEQ = 48, 96, 144


def _field_desc(f: FieldDef) -> dict[str, object]:
    if f.is_primitive:
        tid = _TYPE_ID[f.type]
        if f.string_bound:
            tid = _BOUNDED_STRING if f.type == "string" else _BOUNDED_WSTRING
        nested = ""
    else:
        tid, nested = _NESTED, f.type
    capacity = 0
    if f.array is not None:
        if f.array == 0:
            tid += _UNBOUNDED_SEQ
        elif f.bounded:
            tid += _BOUNDED_SEQ
            capacity = f.array
        else:
            tid += _FIXED_ARRAY
            capacity = f.array
    return {"name": f.name, "type": {
        "type_id": tid, "capacity": capacity, "string_capacity": f.string_bound, "nested_type_name": nested}}


def _struct_desc(m: MsgDef) -> dict[str, object]:
    fields = list(m.fields) or [FieldDef("structure_needs_at_least_one_member", "uint8")]
    return {"type_name": m.name, "fields": [_field_desc(f) for f in fields]}


def _digest(top: MsgDef, refs: list[MsgDef]) -> str:
    doc = {"type_description": _struct_desc(top),
           "referenced_type_descriptions": [_struct_desc(r) for r in sorted(refs, key=lambda r: r.name)]}
    return "RIHS01_" + hashlib.sha256(json.dumps(doc).encode("utf-8")).hexdigest()


def rihs01(name: str, registry: Registry | None = None) -> str:
    """ROS 2's RIHS01 type hash of a message (``pkg/msg/Type``) or a service (``pkg/srv/Name``).

    A service's description, as rosidl builds it from Iron on, has the fields ``request_message``,
    ``response_message`` and ``event_message`` (``Name_Event``: ``service_msgs/ServiceEventInfo info``,
    ``Name_Request[<=1] request``, ``Name_Response[<=1] response``).
    """
    reg = registry or load_registry()
    if name in reg.srvs:
        s = reg.srvs[name]
        event = MsgDef(name=f"{name}_Event", text="", fields=(
            FieldDef("info", "service_msgs/msg/ServiceEventInfo"),
            FieldDef("request", s.request.name, array=1, bounded=True),
            FieldDef("response", s.response.name, array=1, bounded=True),
        ))
        top = MsgDef(name=name, text="", fields=(
            FieldDef("request_message", s.request.name), FieldDef("response_message", s.response.name),
            FieldDef("event_message", event.name),
        ))
        deps = {d for part in (s.request.name, s.response.name, "service_msgs/msg/ServiceEventInfo")
                for d in [*reg.dependencies(part), part]}
        refs = [reg.msg(d) for d in sorted(deps)] + [event]
        return _digest(top, refs)
    return _digest(reg.msg(name), [reg.msg(d) for d in reg.dependencies(name)])


def msgdef_text(name: str, registry: Registry | None = None) -> str:
    """The concatenated ``ros2msg`` definition rosbag2 stores for a message type (the type's own text, then
    every nested type's text after a ``====`` line and ``MSG: pkg/msg/Type``)."""
    reg = registry or load_registry()
    sep = "=" * 80
    parts = [reg.msg(name).text.rstrip("\n") + "\n"]
    for d in reg.dependencies(name):
        parts.append(f"{sep}\nMSG: {d}\n{reg.msg(d).text.rstrip(chr(10))}\n")
    return "".join(parts)


def to_plain(obj: Any) -> Any:
    """An IdlStruct instance -> nested dicts and lists (for JSON, CSV, comparisons)."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: to_plain(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, list | tuple):
        return [to_plain(v) for v in obj]
    return obj


# --- flat codecs (the hot path of the node graph) -------------------------------------------------------------

_STRUCT_CODE = {"bool": "?", "byte": "B", "char": "B", "int8": "b", "uint8": "B", "int16": "h", "uint16": "H",
                "int32": "i", "uint32": "I", "int64": "q", "uint64": "Q", "float32": "f", "float64": "d"}
CDR_LE_HEADER = b"\x00\x01\x00\x00"
"""Encapsulation of every sample: CDR little-endian, XCDR1 (what rmw_cyclonedds and cyclonedds write)."""


class FlatCodec:
    """CDR (XCDR1, little-endian) of a message whose fields, nested ones flattened, are all fixed-size
    primitives: one ``struct`` format with the CDR alignment, derived from the parsed definition.

    ``pack(values)`` gives the same bytes as the IdlStruct's ``serialize()`` (tested), padded to 4 bytes as the
    DataWriter pads; ``unpack(data)`` reads a received sample (with its header).  ``paths`` names the values
    (``position.x``, ...), in order.
    """

    def __init__(self, name: str, precise: bool = False, registry: Registry | None = None) -> None:
        reg = registry or load_registry()
        fmt = ["<"]
        paths: list[str] = []
        offset = 0

        def walk(msg: str, prefix: str) -> None:
            nonlocal offset
            for f in reg.msg(msg).fields:
                if f.array is not None or f.type in ("string", "wstring"):
                    raise ConfigError(f"{name} is not flat (field {prefix}{f.name})")
                if not f.is_primitive:
                    walk(f.type, f"{prefix}{f.name}.")
                    continue
                typ = "float64" if (precise and f.type == "float32") else f.type
                code = _STRUCT_CODE[typ]
                size = struct.calcsize("<" + code)
                pad = (-offset) % size
                if pad:
                    fmt.append(f"{pad}x")
                fmt.append(code)
                offset += pad + size
                paths.append(prefix + f.name)

        walk(name, "")
        tail = (-(offset + 4)) % 4
        self.struct = struct.Struct("".join(fmt) + (f"{tail}x" if tail else ""))
        self.paths = tuple(paths)
        self.name = name

    def pack(self, values: tuple[Any, ...] | list[Any]) -> bytes:
        """Header + body for ``values`` (in :attr:`paths` order)."""
        return CDR_LE_HEADER + self.struct.pack(*values)

    def unpack(self, data: bytes) -> tuple[Any, ...]:
        """Values of a received sample (header included)."""
        return self.struct.unpack_from(data, 4)


_CODECS: dict[tuple[str, bool], FlatCodec] = {}


def flat_codec(name: str, precise: bool = False) -> FlatCodec:
    """The cached :class:`FlatCodec` of a flat message type."""
    key = (name, precise)
    if key not in _CODECS:
        _CODECS[key] = FlatCodec(name, precise)
    return _CODECS[key]
