"""Flat CDR codecs: the bytes of a per-step message from a tuple of values (and back), without message objects.

The node graph's hot path and the bags write the messages whose fields, nested ones flattened, are all
fixed-size primitives (State, Control, Float32, Bool) with one ``struct`` format that follows the CDR alignment,
derived from the parsed definition.  Tests check the bytes against cyclonedds' and rosbags' serialisers.
"""

from __future__ import annotations

import struct
from collections import namedtuple
from typing import Any

from shipsim.errors import ConfigError
from shipsim.interfaces.msgdefs import Registry, load_registry

_STRUCT_CODE = {"bool": "?", "byte": "B", "char": "B", "int8": "b", "uint8": "B", "int16": "h", "uint16": "H",
                "int32": "i", "uint32": "I", "int64": "q", "uint64": "Q", "float32": "f", "float64": "d"}
CDR_LE_HEADER = b"\x00\x01\x00\x00"
"""Encapsulation of every sample: CDR little-endian, XCDR1 (what rmw_cyclonedds and cyclonedds write)."""


class FlatCodec:
    """CDR (XCDR1, little-endian) of a message whose fields, nested ones flattened, are all fixed-size
    primitives: one ``struct`` format with the CDR alignment, derived from the parsed definition.

    ``pack(values)`` gives the same bytes as the IdlStruct's ``serialize()`` (tested), padded to 4 bytes as the
    DataWriter pads; ``unpack(data)`` reads a received sample (with its header) into a named tuple whose fields
    are the paths with dots as underscores (``m.position_theta``, ``m.time``, ``m.data``).  ``paths`` names the
    values (``position.x``, ...), in order, and ``types`` gives the primitive type of each as it is on the wire
    (``float64`` for a ``float32`` field when ``precise``: the lockstep graph's float64 twins).
    """

    def __init__(self, name: str, precise: bool = False, registry: Registry | None = None) -> None:
        reg = registry or load_registry()
        fmt = ["<"]
        paths: list[str] = []
        types: list[str] = []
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
                types.append(typ)

        walk(name, "")
        tail = (-(offset + 4)) % 4
        self.struct = struct.Struct("".join(fmt) + (f"{tail}x" if tail else ""))
        self.paths = tuple(paths)
        self.types = tuple(types)
        self.name = name
        fields = [p.replace(".", "_") for p in paths]
        self.values: Any = namedtuple(f"{name.rsplit('/', 1)[-1]}Values", fields)  # type: ignore[misc]
        """The named tuple :meth:`unpack` returns (fields: :attr:`paths` with ``.`` as ``_``)."""

    def pack(self, values: tuple[Any, ...] | list[Any]) -> bytes:
        """Header + body for ``values`` (in :attr:`paths` order)."""
        return CDR_LE_HEADER + self.struct.pack(*values)

    def unpack(self, data: bytes) -> Any:
        """Values of a received sample (header included), as a :attr:`values` named tuple."""
        return self.values._make(self.struct.unpack_from(data, 4))


_CODECS: dict[tuple[str, bool], FlatCodec] = {}


def flat_codec(name: str, precise: bool = False) -> FlatCodec:
    """The cached :class:`FlatCodec` of a flat message type."""
    key = (name, precise)
    if key not in _CODECS:
        _CODECS[key] = FlatCodec(name, precise)
    return _CODECS[key]
