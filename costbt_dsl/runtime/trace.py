"""The trace writer: JSON Lines, version 1 (SPEC.md §7), an observer of nodes and runs.

One JSON object per line; the file is flushed after every root tick call, so a crash leaves a
valid prefix. Events inside a tick carry ``tick`` (1-based count of root tick calls) and ``time``
(the backend's clock).

Every line is strict JSON: a float that is not finite (NaN, ±infinity), wherever it is in an event,
is written as the string ``"nan"``, ``"inf"`` or ``"-inf"`` (never as ``NaN``/``Infinity``, which
JSON does not have), the same text a non-finite blackboard value has always been written as.
"""

from __future__ import annotations

import errno
import io
import json
import math
import os
import stat
from collections import deque
from collections.abc import Iterable, Mapping
from typing import IO, Any

from costbt_dsl.runtime.blackboard import EMPTY
from costbt_dsl.runtime.engine import Tree
from costbt_dsl.runtime.interrupt import signal_gate
from costbt_dsl.runtime.node import NodeRuntimeError, RuntimeNode
from costbt_dsl.runtime.runner import RunObserver
from costbt_dsl.runtime.status import IDLE, RUNNING, STATUS_NAMES

TRACE_VERSION = 1
#: Integers longer than this (about 4000 decimal digits) are written as a note: Python cannot print them.
_MAX_INT_BITS = 13_000


def _non_finite(value: float) -> str:
    """The trace's text for a float that is not finite: ``nan``, ``inf`` or ``-inf``."""
    return str(value)


def strict_json(value: Any) -> Any:
    """``value`` (made of dicts, lists, tuples and JSON scalars) with every non-finite float as its text.

    Used only when :func:`json.dumps` with ``allow_nan=False`` refuses an event: for such a float, or
    an integer too long to print (written as a note of its size); walks without recursion, so the
    depth of ``value`` does not matter.
    """
    root: list[Any] = [value]
    stack: list[tuple[Any, Any]] = [(root, 0)]
    seen: set[int] = set()  # a container met twice is left as it is (json.dumps then reports the cycle)
    while stack:
        parent, key = stack.pop()
        item = parent[key]
        if isinstance(item, float) and not math.isfinite(item):
            parent[key] = _non_finite(float(item))
        elif isinstance(item, int) and item.bit_length() > _MAX_INT_BITS:  # json.dumps refuses 4300 digits
            parent[key] = f"an integer of {item.bit_length()} bits"
        elif isinstance(item, dict | list | tuple) and id(item) not in seen:
            seen.add(id(item))
            copy: dict[Any, Any] | list[Any] = dict(item) if isinstance(item, dict) else list(item)
            parent[key] = copy
            stack.extend((copy, k) for k in (copy if isinstance(copy, dict) else range(len(copy))))
    return root[0]


def json_value(value: object) -> Any:
    """A JSON-ready form of a blackboard value (ints stay ints, floats floats, EMPTY → null).

    Exact built-in types take the fast branches; an object with a ``to_json()`` method (the cost
    model's :class:`~costbt_dsl.cost.model.CostView`) converts itself; any other mapping, sequence
    or numpy value is converted item by item; anything else becomes its ``str``.
    """
    t = type(value)
    if t is float:
        return value if math.isfinite(value) else _non_finite(value)  # type: ignore[arg-type]
    if t is str or t is int or t is bool:
        return value
    if value is EMPTY or value is None:
        return None
    if t is list or t is tuple:
        return [json_value(v) for v in value]  # type: ignore[attr-defined]
    if t is dict:
        return {k if type(k) is str else str(k): json_value(v) for k, v in value.items()}  # type: ignore[attr-defined]
    to_json = getattr(value, "to_json", None)
    if callable(to_json):
        return to_json()
    if isinstance(value, bool | int | str):
        return value
    if isinstance(value, float):
        return value if math.isfinite(value) else _non_finite(value)
    if isinstance(value, list | tuple | deque):
        return [json_value(v) for v in value]
    if isinstance(value, Mapping):
        return {str(k): json_value(v) for k, v in value.items()}
    tolist = getattr(value, "tolist", None)
    if callable(tolist):
        return json_value(tolist())
    return str(value)


class TraceWriter(RunObserver):
    """Writes every event of a run to ``stream`` as JSON Lines.

    Args:
        stream: a text stream opened for writing.
        tree_name: the main tree's ID (``start`` event).
        backend: the backend's name.
        tick_mode: ``once`` or ``exactly-once``.
    """

    def __init__(self, stream: IO[str], tree_name: str, backend: str, tick_mode: str) -> None:
        self.stream = stream
        self.tick = 0
        self.time = 0.0
        self._lines: list[str] = []
        self._write(
            {
                "event": "start",
                "version": TRACE_VERSION,
                "tree": tree_name,
                "backend": backend,
                "tick_mode": tick_mode,
            }
        )
        self.flush()

    def _write(self, obj: dict[str, Any]) -> None:
        try:
            line = json.dumps(obj, separators=(",", ":"), allow_nan=False)
        except ValueError:  # a NaN or infinity somewhere in the event: written as its text
            line = json.dumps(strict_json(obj), separators=(",", ":"), allow_nan=False)
        self._lines.append(line)

    def _event(self, event: str, **fields: Any) -> None:
        obj: dict[str, Any] = {"event": event, "tick": self.tick, "time": self.time}
        obj.update(fields)
        self._write(obj)

    def flush(self) -> None:
        """Write buffered lines and flush the stream, whole: a stop signal waits until they are out
        (raised in the middle, it lost the lines of the tick it interrupted)."""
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
        if self._lines:
            self.stream.write("\n".join(self._lines) + "\n")
            self._lines.clear()
        self.stream.flush()

    # -- node events ------------------------------------------------------------------------
    def on_leaf(self, node: RuntimeNode, status: int) -> None:
        """``leaf``; with ``precondition`` when a pre-condition decided the tick (the leaf's own tick did not run)."""
        fired = node.precondition_fired
        if fired is None:
            self._event("leaf", node=node.name, id=node.id, path=node.path, status=STATUS_NAMES[status])
        else:
            self._event(
                "leaf", node=node.name, id=node.id, path=node.path, status=STATUS_NAMES[status], precondition=fired
            )

    def on_halt(self, node: RuntimeNode) -> None:
        """``halt``; with ``precondition`` (``_while``) when the node's own ``_while`` turned false."""
        fired = node.precondition_fired
        if fired is None:
            self._event("halt", node=node.name, id=node.id, path=node.path, kind=node.kind)
        else:  # a RUNNING node's last tick was its own: set only by the _while halting it now
            self._event("halt", node=node.name, id=node.id, path=node.path, kind=node.kind, precondition=fired)

    def on_status(self, node: RuntimeNode, old: int, new: int) -> None:
        """``status``; with ``precondition`` when the change is the pre-condition's doing.

        That is IDLE → SUCCESS/FAILURE (``_failureIf``, ``_successIf``) and RUNNING → IDLE (a ``_while``
        halt); the later reset of a node a pre-condition completed (SUCCESS/FAILURE → IDLE) is its
        parent's doing, and is written without it.
        """
        fired = node.precondition_fired
        changed = {"from": STATUS_NAMES[old], "to": STATUS_NAMES[new]}
        if fired is not None and (old == IDLE or old == RUNNING):
            changed["precondition"] = fired
        self._event("status", path=node.path, **changed)

    # -- run events -------------------------------------------------------------------------
    def on_tick(self, tick: int, time: float) -> None:
        """``tick``."""
        self.tick = tick
        self.time = time
        self._event("tick")

    def on_root(self, status: int) -> None:
        """``root``."""
        self._event("root", status=STATUS_NAMES[status])

    def on_halt_tree(self) -> None:
        """``halt_tree``."""
        self._event("halt_tree")

    def on_blackboard(self, tree: Tree) -> None:
        """``blackboard`` (root blackboard), then flush."""
        values = {k: json_value(v) for k, v in tree.blackboard.snapshot().items()}
        self._event("blackboard", values=values)
        self.flush()

    def on_error(self, error: NodeRuntimeError, node: RuntimeNode | None) -> None:
        """``error`` (with ``source``, the user's file and line, when the node is Python code of theirs)."""
        span = node.span.to_json() if node is not None and node.span is not None else None
        fields: dict[str, Any] = {
            "message": error.message,
            "path": node.path if node is not None else None,
            "span": span,
        }
        source = getattr(error, "source", None)
        if source is not None:  # where in the user's own Python code (nodes written with the public API)
            fields["source"] = {"path": source.path, "line": source.line}
        self._event("error", **fields)
        self.flush()

    def on_end(self, ticks: int, status: int) -> None:
        """``end``, then flush."""
        self._write({"event": "end", "ticks": ticks, "status": STATUS_NAMES[status]})
        self.flush()

    def on_event(self, event: str, **fields: Any) -> None:
        """Another event inside the current tick (``costs``, ``plan``, ``task`` …)."""
        self._event(event, **{k: json_value(v) for k, v in fields.items()})


class TraceFileError(Exception):
    """The trace file cannot be used: it is an input of the run, another run writes it, or it cannot be opened.

    Attributes:
        code: ``RUN002`` (cannot be opened), ``RUN004`` (an input file), ``RUN005`` (locked by another run).
        message: one line saying why.
    """

    def __init__(self, code: str, message: str) -> None:
        super().__init__(message)
        self.code = code
        self.message = message


def _stat_key(st: os.stat_result) -> tuple[int, int]:
    return (st.st_dev, st.st_ino)


class TraceFile(io.TextIOBase):
    """A trace file written by one run at a time, that never truncates until asked and never raises on write.

    Opening (:meth:`open`) takes an exclusive ``flock`` on the file, without waiting: a second run
    on the same path is refused (``RUN005``) instead of interleaving its lines with the first's. A
    path that is one of the run's input files (the same file, through any link) is refused
    (``RUN004``) before anything is written. A FIFO without a reader is refused instead of blocking.

    With ``held``, the existing content is kept and what is written stays in memory until
    :meth:`begin` (the run has validated its input and ticks): a run refused before it starts
    leaves an existing trace as it was, and removes the empty file it created.

    Writes go out in whole lines at each :meth:`flush`. An ``OSError`` while writing (a full disk:
    ENOSPC, EIO) is not raised into the run: it is kept in :attr:`error`, the file is cut back to
    the last complete line (regular files), and later writes are dropped; the caller reports it.
    """

    def __init__(self, fd: int, path: str, created: bool, held: bool, strict: bool = False) -> None:
        super().__init__()
        self.path = path
        self.error: OSError | None = None
        self._strict = strict
        self._fd = fd
        self._created = created
        self._held = held
        self._pending: list[bytes] = []
        self._regular = stat.S_ISREG(os.fstat(fd).st_mode)
        self._good = 0  # bytes written in whole lines
        if not held:
            self._truncate()

    @classmethod
    def open(cls, path: str, inputs: Iterable[str] = (), held: bool = False, strict: bool = False) -> TraceFile:
        """Open ``path`` for one run's trace (see the class docstring).

        Args:
            path: the trace file; its folder must exist.
            inputs: the run's input files, which the trace must not be.
            held: keep the file's content and hold the output until :meth:`begin`.
            strict: also raise the first OSError of a write (after cutting the file back), for a
                caller that reports it where it happens.

        Raises:
            TraceFileError: RUN002, RUN004 or RUN005 (nothing has been written then).
        """
        keys: dict[tuple[int, int], str] = {}
        for name in inputs:
            try:
                keys.setdefault(_stat_key(os.stat(name)), name)
            except (OSError, ValueError):
                continue
        flags = os.O_WRONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0)
        created = False
        try:
            try:
                fd = os.open(path, flags | os.O_CREAT | os.O_EXCL, 0o666)
                created = True
            except FileExistsError:
                fd = os.open(path, flags)
        except OSError as exc:
            reason = "a FIFO that no program reads" if exc.errno == errno.ENXIO else (exc.strerror or str(exc))
            raise TraceFileError("RUN002", f"cannot write the trace: {reason}") from None
        try:
            same = keys.get(_stat_key(os.fstat(fd)))
            if same is not None:
                message = f"the trace would overwrite '{same}', an input of this run; write the trace elsewhere"
                raise TraceFileError("RUN004", message)
            if stat.S_ISREG(os.fstat(fd).st_mode):  # a device (/dev/null, a tty) is shared: never locked
                _lock(fd)
            os.set_blocking(fd, True)
            return cls(fd, path, created, held, strict)
        except BaseException:
            os.close(fd)
            if created:
                _unlink(path)
            raise

    # -- the run's side ---------------------------------------------------------------------
    def begin(self) -> None:
        """The run has started: empty the file and write what was held."""
        if self._held:
            self._held = False
            self._truncate()
            self.flush()

    def writable(self) -> bool:
        """True: a trace is written."""
        return True

    def write(self, text: str) -> int:
        """Queue ``text`` (whole lines); it goes out at the next :meth:`flush`."""
        if self.error is None:
            self._pending.append(text.encode("utf-8"))
        return len(text)

    def flush(self) -> None:
        """Write the queued lines (unless held); an OSError is kept in :attr:`error`, never raised."""
        if self._held or self.error is not None or not self._pending or self.closed:
            return
        data = b"".join(self._pending)
        self._pending.clear()
        view = memoryview(data)
        try:
            while view:
                view = view[os.write(self._fd, view) :]
        except OSError as exc:
            self._fail(exc)
            if self._strict:
                raise
            return
        self._good += len(data)

    def close(self) -> None:
        """Flush and close; a run that never began leaves the file as it was (and removes one it created)."""
        if self.closed:
            return
        try:
            self.flush()
        finally:
            never_began = self._held
            os.close(self._fd)
            super().close()
            if never_began and self._created:
                _unlink(self.path)

    # -- helpers ------------------------------------------------------------------------------
    def _truncate(self) -> None:
        if self._regular:
            try:
                os.ftruncate(self._fd, 0)
                os.lseek(self._fd, 0, os.SEEK_SET)
            except OSError as exc:
                self._fail(exc)

    def _fail(self, exc: OSError) -> None:
        self.error = exc
        self._pending.clear()
        if self._regular:  # cut a partly written line: the trace ends after its last whole line
            try:
                os.ftruncate(self._fd, self._good)
            except OSError:
                pass


def _lock(fd: int) -> None:
    """An exclusive lock on ``fd`` without waiting; RUN005 when another process holds one."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX: no locking
        return
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        raise TraceFileError(
            "RUN005", "another run is writing this trace (it is locked); wait for it or write elsewhere"
        ) from None
    except OSError:  # a file system without locks (some network mounts): write unlocked
        return


def _unlink(path: str) -> None:
    try:
        os.unlink(path)
    except OSError:
        pass
