"""ROS 2's RIHS01 type hashes of our messages and services, from their parsed definitions.

RIHS01 is rosidl's ``calculate_type_hash``: the type description (fields with type ids, capacities and nested
type names, no defaults) and every referenced type's description, ``json.dumps``, SHA-256.  ``char`` is hashed as
``uint8``, as rosidl does (rosbags' ``hash_rihs01`` gets it wrong).  A node puts the hash in its endpoints'
USER_DATA (``typehash=RIHS01_...;``) and a bag stores it per topic.
"""

from __future__ import annotations

import hashlib
import json

from shipsim.interfaces.msgdefs import FieldDef, MsgDef, Registry, load_registry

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
