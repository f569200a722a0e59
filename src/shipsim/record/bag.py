"""rosbag2 bags through ``rosbags``: writing (MCAP or sqlite3, Jazzy or Humble-readable metadata), reading, CSV.

A bag holds, per topic, the message definition (``ros2msg`` text of the type and its nested types, from our
interface files) and the RIHS01 type hash, so ``ros2 bag info`` / ``play``, Foxglove and Lichtblick open it
without our package installed.  Timestamps are integer nanoseconds.
"""

from __future__ import annotations

import csv
import os
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path
from typing import Any

from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
from rosbags.rosbag2 import Reader, StoragePlugin, Writer

from shipsim.errors import ConfigError, InputError
from shipsim.interfaces.hashes import rihs01
from shipsim.interfaces.msgdefs import msgdef_text


class Storage(StrEnum):
    """Bag storage back-end."""

    MCAP = "mcap"
    SQLITE3 = "sqlite3"


class Distro(StrEnum):
    """Which rosbag2 metadata to write: ``jazzy`` (version 9, also Iron and later read it after conversion)
    or ``humble`` (version 8: the QoS profiles as a YAML string, as Humble's reader expects)."""

    JAZZY = "jazzy"
    HUMBLE = "humble"


_INFINITE = QosTime(9223372036, 854775807)
DEFAULT_QOS = Qos(
    QosHistory.KEEP_LAST, 10, QosReliability.RELIABLE, QosDurability.VOLATILE, _INFINITE, _INFINITE,
    QosLiveliness.AUTOMATIC, _INFINITE, False,
)
"""ROS 2's default QoS profile (rmw_qos_profile_default), offered by every node of the graph."""


class BagWriter:
    """Writes ROS 2 messages (CDR bytes) into a new bag directory.  Use as a context manager."""

    def __init__(self, path: str | os.PathLike[str], *, storage: Storage | str = Storage.MCAP,
                 distro: Distro | str = Distro.JAZZY) -> None:
        try:
            self.storage = Storage(storage)
            self.distro = Distro(distro)
        except ValueError as exc:
            raise InputError(f"bag storage must be one of {[s.value for s in Storage]} and distro one of "
                             f"{[d.value for d in Distro]}: {exc}") from exc
        self.path = Path(path)
        if self.path.exists():
            raise InputError(f"bag directory {self.path} already exists; choose a new path")
        plugin = StoragePlugin.MCAP if self.storage is Storage.MCAP else StoragePlugin.SQLITE3
        self._writer = Writer(self.path, version=9 if self.distro is Distro.JAZZY else 8, storage_plugin=plugin)
        self._conns: dict[str, Any] = {}
        self._types: dict[str, str] = {}
        self.count = 0

    def __enter__(self) -> BagWriter:
        self.open()
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def open(self) -> None:
        """Create the bag directory and its storage file."""
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._writer.open()

    def add_topic(self, topic: str, msgtype: str) -> None:
        """Declare a topic (``/state``) of a ROS type (``path_following_interfaces/msg/State``)."""
        if topic in self._conns:
            return
        self._conns[topic] = self._writer.add_connection(
            topic, msgtype, msgdef=msgdef_text(msgtype), rihs01=rihs01(msgtype),
            offered_qos_profiles=[DEFAULT_QOS],
        )
        self._types[topic] = msgtype

    def write(self, topic: str, t_ns: int, cdr: bytes) -> None:
        """Write one message's CDR bytes (with the 4-byte encapsulation header) at time ``t_ns`` (ns)."""
        self._writer.write(self._conns[topic], int(t_ns), cdr)
        self.count += 1

    def write_msg(self, topic: str, t_ns: int, msg: Any) -> None:
        """Write an IdlStruct message."""
        self.write(topic, t_ns, msg.serialize())

    def close(self) -> None:
        """Finish the bag (writes metadata.yaml).  Safe to call twice."""
        if self._writer is not None:
            self._writer.close()
            self._writer = None  # type: ignore[assignment]


# --- reading -------------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class TopicSummary:
    """One topic of a bag."""

    topic: str
    msgtype: str
    count: int
    rihs01: str


@dataclass(frozen=True)
class BagSummary:
    """What ``shipsim bag info`` prints."""

    path: str
    storage: str
    version: int
    count: int
    start_ns: int
    end_ns: int
    topics: tuple[TopicSummary, ...]

    @property
    def duration_s(self) -> float:
        """Time from the first to the last message, s."""
        return (self.end_ns - self.start_ns) / 1e9

    def to_dict(self) -> dict[str, Any]:
        """JSON-friendly form."""
        return {
            "path": self.path, "storage": self.storage, "version": self.version, "messages": self.count,
            "start_ns": self.start_ns, "end_ns": self.end_ns, "duration_s": self.duration_s,
            "topics": [t.__dict__ for t in self.topics],
        }


def _open_reader(path: str | os.PathLike[str]) -> Reader:
    """A rosbags Reader, or ConfigError when ``path`` is not a bag directory."""
    p = Path(path)
    if not (p / "metadata.yaml").is_file():
        raise ConfigError(f"{p} is not a rosbag2 bag directory (no metadata.yaml)")
    return Reader(p)


def bag_info(path: str | os.PathLike[str]) -> BagSummary:
    """Summary of a bag: storage, version, message count, time span and the topics."""
    from ruamel.yaml import YAML

    _open_reader(path)  # checks that it is a bag
    meta = YAML(typ="safe").load((Path(path) / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    with _open_reader(path) as r:
        topics = tuple(sorted(
            (TopicSummary(c.topic, c.msgtype, c.msgcount, c.digest) for c in r.connections), key=lambda t: t.topic))
        return BagSummary(
            path=str(path), storage=str(meta["storage_identifier"]), version=int(meta["version"]),
            count=r.message_count, start_ns=r.start_time if r.message_count else 0,
            end_ns=r.end_time if r.message_count else 0, topics=topics,
        )


def read_messages(path: str | os.PathLike[str], topics: Iterable[str] | None = None
                  ) -> Iterator[tuple[str, int, dict[str, Any]]]:
    """Yield (topic, t_ns, message as nested dicts) in time order, decoded with the definitions stored in the
    bag (so bags written by ROS 2 itself read too)."""
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    with _open_reader(path) as r:
        ts = get_typestore(Stores.EMPTY)
        defs: dict[str, Any] = {}
        for c in r.connections:
            defs.update(_types_from_stored(c.msgdef.data, c.msgtype, get_types_from_msg))
        ts.register(defs)
        conns = list(r.connections)
        if topics:
            wanted = {t if t.startswith("/") else "/" + t for t in topics}  # `state` is /state, as on launch
            missing = sorted(wanted - {c.topic for c in conns})
            if missing:  # (rosbags would read every connection when given none)
                raise InputError(f"{path}: no topic(s) {missing} in this bag; it holds "
                                 f"{', '.join(sorted(c.topic for c in conns))}")
            conns = [c for c in conns if c.topic in wanted]
        for c, t_ns, raw in r.messages(connections=conns):
            yield c.topic, t_ns, _plain(ts.deserialize_cdr(raw, c.msgtype))


def _types_from_stored(text: str, msgtype: str, parse: Any) -> dict[str, Any]:
    """Split a stored ``ros2msg`` definition (main text, then ``MSG: name`` sections) into rosbags types."""
    sep = "=" * 80 + "\n"
    parts = text.split(sep)
    out = dict(parse(parts[0], msgtype))
    for part in parts[1:]:
        head, _, body = part.partition("\n")
        name = head.removeprefix("MSG: ").strip()
        if "/msg/" not in name and name.count("/") == 1:
            name = name.replace("/", "/msg/")
        out.update(parse(body, name))
    return out


def _plain(obj: Any) -> Any:
    if hasattr(obj, "__dataclass_fields__"):
        return {k: _plain(getattr(obj, k)) for k in obj.__dataclass_fields__ if k != "__msgtype__"}
    if hasattr(obj, "tolist"):
        return obj.tolist()
    if isinstance(obj, list):
        return [_plain(v) for v in obj]
    return obj


def _flatten(prefix: str, obj: Any, out: dict[str, Any]) -> None:
    if isinstance(obj, dict):
        for k, v in obj.items():
            _flatten(f"{prefix}.{k}" if prefix else k, v, out)
    elif isinstance(obj, list):
        out[prefix] = " ".join(repr(v) for v in obj)
    else:
        out[prefix] = obj


def export_csv(path: str | os.PathLike[str], out_dir: str | os.PathLike[str],
               topics: Iterable[str] | None = None) -> list[Path]:
    """Write one CSV per topic (``state.csv`` for ``/state``): a ``t_ns`` column, then the message fields
    flattened with dots (``position.x``); arrays as space-separated values.  Returns the files written."""
    out = Path(out_dir)
    writers: dict[str, tuple[Any, Any]] = {}
    files: list[Path] = []
    try:
        for topic, t_ns, msg in read_messages(path, topics):
            row: dict[str, Any] = {"t_ns": t_ns}
            _flatten("", msg, row)
            if topic not in writers:
                out.mkdir(parents=True, exist_ok=True)  # only once there is something to write
                f = (out / (topic.strip("/").replace("/", "__") + ".csv")).open("w", newline="")
                w = csv.DictWriter(f, fieldnames=list(row))
                w.writeheader()
                writers[topic] = (f, w)
                files.append(Path(f.name))
            writers[topic][1].writerow(row)
    finally:
        for f, _ in writers.values():
            f.close()
    return files
