"""BehaviorTree.CPP's FileLogger2 ``.btlog`` file (format version 1, BT.CPP 4.3 – 4.10), written by a run observer.

Layout (every integer little-endian): the 18 ASCII bytes ``BTCPP4-FileLogger2``, the byte 1, the
XML's length in bytes (int32), the XML (:mod:`costbt_dsl.groot.tree_xml`), ``t0`` (int64, µs since
the Unix epoch), then one 9-byte record per status change up to the end of the file: ``dt`` (µs
since ``t0``, 48 bits), the node's UID (uint16) and its new status (0 IDLE, 1 RUNNING, 2 SUCCESS,
3 FAILURE, 4 SKIPPED). There is no footer: a file cut anywhere is valid up to its last whole record.

Time: ``t0`` is the wall clock at the run's first root tick; a record's ``dt`` is the backend's
clock at the change minus its reading at that first tick. Under dry-run and sim that clock is
virtual, so a replay shows simulated time (a 10-minute simulated run is 10 minutes long in Groot2,
however fast it ran); under ros2 it is the run's wall (monotonic) clock.

Writing: records are kept in memory and written, whole, after every root tick call (and when a
node raises, the tree is halted and the run ends), so a run that is killed leaves a file that
ends with the last tick it completed. An ``OSError`` while writing is kept in
:attr:`BtlogFile.error`, the file is cut back to its last whole record and the run goes on.
"""

from __future__ import annotations

import os
import stat
import struct
import time
from collections.abc import Callable
from typing import Protocol

from costbt_dsl.runtime.engine import Tree
from costbt_dsl.runtime.interrupt import signal_gate
from costbt_dsl.runtime.node import NodeRuntimeError, RuntimeNode
from costbt_dsl.runtime.runner import RunObserver

__all__ = ["MAGIC", "VERSION", "BtlogFile", "BtlogWriter", "encode_header", "encode_record"]

MAGIC = b"BTCPP4-FileLogger2"
VERSION = 1
#: The largest ``dt`` a record holds (48 bits of µs, about 8.9 years).
MAX_DT = (1 << 48) - 1
#: Bytes before the XML (magic, version, XML length) and the size of one record.
HEADER_FIXED = len(MAGIC) + 1 + 4
RECORD_SIZE = 9


def encode_header(xml: str, t0_us: int) -> bytes:
    """The file's header: magic, version, XML length and XML (UTF-8), ``t0``."""
    data = xml.encode("utf-8")
    return MAGIC + bytes([VERSION]) + struct.pack("<i", len(data)) + data + struct.pack("<q", t0_us)


def encode_record(dt_us: int, uid: int, status: int) -> bytes:
    """One 9-byte transition record (``dt`` clamped to 0 … 2⁴⁸−1)."""
    dt = min(max(dt_us, 0), MAX_DT)
    return dt.to_bytes(6, "little") + struct.pack("<HB", uid, status)


class Sink(Protocol):
    """Where the writer's bytes go (a :class:`BtlogFile`, or ``io.BytesIO`` in tests)."""

    def write(self, data: bytes) -> int:
        """Queue ``data``."""
        ...

    def flush(self) -> None:
        """Hand what was queued to the OS."""
        ...


class BtlogWriter(RunObserver):
    """A run observer that writes the ``.btlog`` of a run (see the module docstring).

    Args:
        sink: where the bytes go; flushed after every root tick call.
        xml: the tree XML (:func:`costbt_dsl.groot.tree_xml.tree_xml` of the tree that runs).
        wall_us: the wall clock in µs since the epoch (``t0``); a test passes a fixed one.
        on_begin: called once, when the header is written (a held file is emptied then).
    """

    def __init__(
        self,
        sink: Sink,
        xml: str,
        wall_us: Callable[[], int] | None = None,
        on_begin: Callable[[], None] | None = None,
    ) -> None:
        self.sink = sink
        self.xml = xml
        self._wall_us = wall_us or (lambda: time.time_ns() // 1000)
        self._on_begin = on_begin
        self._origin: float | None = None
        self._pending = bytearray()
        self.records = 0

    def begin(self, clock_now: float) -> None:
        """Write the header with ``t0`` now; ``clock_now`` (the backend's clock) is ``dt`` 0. Idempotent."""
        if self._origin is not None:
            return
        self._origin = clock_now
        if self._on_begin is not None:
            self._on_begin()
        self.sink.write(encode_header(self.xml, self._wall_us()))
        self._flush()

    # -- node events ----------------------------------------------------------------------------
    def on_leaf(self, node: RuntimeNode, status: int) -> None:
        """Nothing: the status change (if any) comes as ``on_status``."""

    def on_halt(self, node: RuntimeNode) -> None:
        """Nothing: the halt's change to IDLE comes as ``on_status``."""

    def on_status(self, node: RuntimeNode, old: int, new: int) -> None:
        """One record: the node's UID, its new status, the clock's time since the first tick."""
        now = node.ctx.clock.now()
        if self._origin is None:
            self.begin(now)
        assert self._origin is not None
        self.record(round((now - self._origin) * 1_000_000), node.uid, new)

    def record(self, dt_us: int, uid: int, status: int) -> None:
        """Queue one record (written at the next flush)."""
        self._pending += encode_record(dt_us, uid, status)
        self.records += 1

    # -- run events -----------------------------------------------------------------------------
    def on_tick(self, tick: int, time: float) -> None:
        """The first root tick call writes the header."""
        if self._origin is None:
            self.begin(time)

    def on_blackboard(self, tree: Tree) -> None:
        """A root tick call (or a halt of the tree) is over: write its records."""
        self.flush()

    def on_error(self, error: NodeRuntimeError, node: RuntimeNode | None) -> None:
        """A node raised: write what it did so far."""
        self.flush()

    def on_end(self, ticks: int, status: int) -> None:
        """The run is over: write the last records."""
        self.flush()

    def flush(self) -> None:
        """Write the queued records, whole: a stop signal waits until they are out."""
        if self._origin is None:
            return
        gate = signal_gate()
        if gate is None:
            self._flush()
            return
        gate.defer()
        try:
            self._flush()
        finally:
            gate.release()

    def _flush(self) -> None:
        if self._pending:
            self.sink.write(bytes(self._pending))
            self._pending.clear()
        self.sink.flush()


class BtlogFile:
    """A ``.btlog`` output file: opened (checked) before the run, emptied only when the run begins.

    Writes are raw ``os.write`` calls at each :meth:`flush`. An ``OSError`` (a full disk) is kept in
    :attr:`error`, the file is cut back to what was written whole, and later writes are dropped.
    A run that never began leaves an existing file as it was, and removes one it created.
    """

    def __init__(self, fd: int, path: str, created: bool) -> None:
        self.path = path
        self.error: OSError | None = None
        self._fd = fd
        self._created = created
        self._begun = False
        self._closed = False
        self._pending: list[bytes] = []
        self._good = 0

    @classmethod
    def open(cls, path: str) -> BtlogFile:
        """Open ``path`` without blocking or truncating; refuse anything but a regular file.

        Raises:
            OSError: it cannot be opened (ENXIO: a FIFO without a reader).
            IsADirectoryError: it is not a regular file (a FIFO, a device …): never written.
        """
        flags = os.O_WRONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0)
        created = False
        try:
            fd = os.open(path, flags | os.O_CREAT | os.O_EXCL, 0o666)
            created = True
        except FileExistsError:
            fd = os.open(path, flags)
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            os.close(fd)
            raise IsADirectoryError(f"'{path}' is not a regular file")
        os.set_blocking(fd, True)
        return cls(fd, path, created)

    def begin(self) -> None:
        """The run has begun: empty the file (what is written next is the new log)."""
        if self._begun or self._closed:
            return
        self._begun = True
        try:
            os.ftruncate(self._fd, 0)
            os.lseek(self._fd, 0, os.SEEK_SET)
        except OSError as exc:
            self.error = exc

    def write(self, data: bytes) -> int:
        """Queue ``data`` (whole records); it goes out at the next :meth:`flush`."""
        if self.error is None:
            self._pending.append(data)
        return len(data)

    def flush(self) -> None:
        """Write what was queued; an OSError is kept in :attr:`error`, never raised."""
        if self.error is not None or not self._pending or self._closed:
            return
        data = b"".join(self._pending)
        self._pending.clear()
        view = memoryview(data)
        try:
            while view:
                view = view[os.write(self._fd, view) :]
        except OSError as exc:
            self.error = exc
            try:
                os.ftruncate(self._fd, self._good)
            except OSError:
                pass
            return
        self._good += len(data)

    def close(self) -> None:
        """Flush and close; a run that never began removes the file it created."""
        if self._closed:
            return
        try:
            self.flush()
        finally:
            self._closed = True
            os.close(self._fd)
            if not self._begun and self._created:
                try:
                    os.unlink(self.path)
                except OSError:
                    pass
