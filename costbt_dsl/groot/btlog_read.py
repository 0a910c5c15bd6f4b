"""Reading a ``.btlog`` (BT.CPP's FileLogger2, or costbt's), and converting between it and costbt's JSONL trace.

:func:`parse_btlog` checks the header and splits the records (a trailing partial record, left by a
crash, is ignored). :func:`trace_events` turns a log into trace events; :func:`records_from_trace`
turns a costbt trace back into records for a tree's XML.

A ``.btlog`` has no tick boundaries: the import numbers each distinct timestamp as a root tick
call. For costbt's dry-run and sim logs that is one tick per root tick call in which some status
changed (every change of a tick has the tick's virtual time); BT.CPP's own logs have a timestamp
per change, so each change becomes a tick of its own. ``time`` is seconds since ``t0``.

Codes (one located line each, exit 1): see :data:`BTLOG_CODES`.
"""

from __future__ import annotations

import struct
import xml.etree.ElementTree as ET
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass
from typing import Any

from costbt_dsl.groot.btlog import HEADER_FIXED, MAGIC, RECORD_SIZE, VERSION

__all__ = ["BTLOG_CODES", "BtlogError", "BtlogFileContents", "parse_btlog", "records_from_trace", "trace_events"]

#: The codes of ``costbt trace import`` and ``costbt trace export``.
BTLOG_CODES = {
    "LOG001": "the .btlog cannot be read (not a regular file, an I/O error)",
    "LOG002": "not a FileLogger2 .btlog: wrong magic, format version or XML length",
    "LOG003": "the .btlog's XML is not a BT.CPP tree (not XML, no <BehaviorTree>, a record names no node of it)",
    "LOG004": "the trace to export names a node the tree has not, or is not a costbt trace",
}
_STATUS_NAMES = ("IDLE", "RUNNING", "SUCCESS", "FAILURE", "SKIPPED")
_HEADER = HEADER_FIXED


class BtlogError(Exception):
    """A log or trace that cannot be converted: ``code`` (:data:`BTLOG_CODES`) and a one-line ``message``."""

    def __init__(self, code: str, message: str) -> None:
        super().__init__(message)
        self.code = code
        self.message = message


@dataclass(frozen=True)
class BtlogFileContents:
    """A parsed log: the XML, ``t0`` (µs since the epoch), the whole records, how many bytes of a cut one followed."""

    xml: str
    t0: int
    records: tuple[tuple[int, int, int], ...]
    trailing: int


def parse_btlog(data: bytes) -> BtlogFileContents:
    """Split a FileLogger2 file (format version 1). Raises BtlogError (LOG002) for anything else."""
    if len(data) < _HEADER or data[: len(MAGIC)] != MAGIC:
        raise BtlogError("LOG002", "not a FileLogger2 .btlog (it does not start with BTCPP4-FileLogger2)")
    if data[len(MAGIC)] != VERSION:
        raise BtlogError("LOG002", f"format version {data[len(MAGIC)]}, not {VERSION} (BT.CPP 4.3 to 4.10)")
    (xml_len,) = struct.unpack_from("<i", data, len(MAGIC) + 1)
    if xml_len < 0 or _HEADER + xml_len + 8 > len(data):
        raise BtlogError("LOG002", f"the XML length ({xml_len} bytes) runs past the end of the file")
    try:
        xml = data[_HEADER : _HEADER + xml_len].decode("utf-8")
    except UnicodeDecodeError as exc:
        raise BtlogError("LOG003", f"the XML is not UTF-8 (byte {exc.start})") from None
    (t0,) = struct.unpack_from("<q", data, _HEADER + xml_len)
    body = memoryview(data)[_HEADER + xml_len + 8 :]
    whole = len(body) - len(body) % RECORD_SIZE
    records = tuple(
        (int.from_bytes(body[i : i + 6], "little"), *struct.unpack_from("<HB", body, i + 6))
        for i in range(0, whole, RECORD_SIZE)
    )
    return BtlogFileContents(xml, t0, records, len(body) % RECORD_SIZE)  # type: ignore[arg-type]


@dataclass(frozen=True)
class _XmlNode:
    path: str
    id: str


def _xml_nodes(xml: str) -> tuple[str, dict[int, _XmlNode]]:
    """The main tree's ID and every node by UID, with costbt's trace path (``name``, or ``ID::uid`` when name = ID)."""
    try:
        root = ET.fromstring(xml)
    except ET.ParseError as exc:
        raise BtlogError("LOG003", f"the embedded XML is not well-formed: {exc}") from None
    blocks = root.findall("BehaviorTree")
    if not blocks:
        raise BtlogError("LOG003", "the embedded XML has no <BehaviorTree>")
    opened: dict[int, str] = {}  # an instance's first UID → its path: the path costbt gives its SubTree node
    for block in blocks[1:]:
        first = next((e.attrib["_uid"] for e in block.iter() if e.attrib.get("_uid", "").isdigit()), None)
        if first is not None:
            opened[int(first) - 1] = block.attrib.get("_fullpath", "")
    nodes: dict[int, _XmlNode] = {}
    for block in blocks:
        instance = block.attrib.get("_fullpath", "")
        prefix = f"{instance}/" if instance else ""
        for e in block.iter():
            text = e.attrib.get("_uid")
            if text is None or not text.isdigit():
                continue
            uid = int(text)
            if e.tag == "SubTree":
                nodes[uid] = _XmlNode(opened.get(uid, e.attrib.get("_fullpath", f"SubTree::{uid}")), "SubTree")
                continue
            name = e.attrib.get("name", e.tag)
            nodes[uid] = _XmlNode(prefix + (f"{e.tag}::{uid}" if name == e.tag else name), e.tag)
    return blocks[0].attrib.get("ID", ""), nodes


def trace_events(log: BtlogFileContents) -> Iterator[dict[str, Any]]:
    """The log as costbt trace events: ``start``, per distinct timestamp a ``tick``, its ``status`` events and
    ``root`` (the root's status then), then ``end``. Raises BtlogError (LOG003)."""
    tree, nodes = _xml_nodes(log.xml)
    root_uid = min(nodes) if nodes else 1
    yield {"event": "start", "version": 1, "tree": tree, "backend": "btlog", "tick_mode": "once"}
    status: dict[int, int] = {}
    tick = 0
    last_dt: int | None = None
    last_time = 0.0
    for dt, uid, new in log.records:
        node = nodes.get(uid)
        if node is None:
            raise BtlogError("LOG003", f"a record names UID {uid}, which no node of the embedded XML has")
        if new >= len(_STATUS_NAMES):
            raise BtlogError("LOG003", f"a record of UID {uid} has status {new}, which is not 0 to 4")
        time = dt / 1_000_000
        if dt != last_dt:
            if tick:
                yield {
                    "event": "root",
                    "tick": tick,
                    "time": last_time,
                    "status": _STATUS_NAMES[status.get(root_uid, 0)],
                }
            tick += 1
            last_dt, last_time = dt, time
            yield {"event": "tick", "tick": tick, "time": time}
        old = status.get(uid, 0)
        status[uid] = new
        yield {"event": "status", "tick": tick, "time": time, "path": node.path,
               "from": _STATUS_NAMES[old], "to": _STATUS_NAMES[new]}  # fmt: skip
    if tick:
        yield {"event": "root", "tick": tick, "time": last_time, "status": _STATUS_NAMES[status.get(root_uid, 0)]}
    yield {"event": "end", "ticks": tick, "status": _STATUS_NAMES[_last_root(log, root_uid)]}


def _last_root(log: BtlogFileContents, root_uid: int) -> int:
    """The root's last completed status (SUCCESS/FAILURE) if it ever completed, else its last status."""
    last = 0
    for _dt, uid, st in log.records:
        if uid == root_uid and st != 0:
            last = st
    return last


def records_from_trace(events: Iterable[Mapping[str, Any]], uids: Mapping[str, int]) -> Iterator[tuple[int, int, int]]:
    """A costbt trace's ``status`` events as records (µs since the first tick, uid, status).

    ``uids`` maps costbt trace paths to UIDs (:attr:`costbt_dsl.groot.tree_xml.GrootNode.path`).
    Raises BtlogError (LOG004) for a path the tree has not.
    """
    origin: float | None = None
    for ev in events:
        kind = ev.get("event")
        if kind == "tick" and origin is None and isinstance(ev.get("time"), int | float):
            origin = float(ev["time"])
        if kind != "status":
            continue
        path, to, time = ev.get("path"), ev.get("to"), ev.get("time")
        if not isinstance(path, str) or to not in _STATUS_NAMES or not isinstance(time, int | float):
            raise BtlogError("LOG004", "a 'status' event lacks its path, time or status")
        uid = uids.get(path)
        if uid is None:
            raise BtlogError("LOG004", f"the trace names node '{path}', which the tree has not")
        if origin is None:
            origin = float(time)
        yield round((float(time) - origin) * 1_000_000), uid, _STATUS_NAMES.index(to)
