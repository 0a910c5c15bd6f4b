"""Blackboards scoped per tree instance, as BehaviorTree.CPP 4 does (reference §A.6, §A.7).

One :class:`Blackboard` per tree instance: the root tree's, and one for every SubTree instance,
child of its caller's. A key is looked up in local storage, else through an explicit remapping to
the parent's key, else (with ``_autoremap``) under the same name in the parent unless it starts
with ``_``. ``@key`` always addresses the root blackboard. Every entry counts its writes
(``seq``), which ``WasEntryUpdated`` and friends compare.

There are no globals: the engine creates the root blackboard and passes it down.
"""

from __future__ import annotations

from collections.abc import Iterator


class _Empty:
    """The value of an entry that was declared (by a ``{key}`` port) but never written."""

    _instance: _Empty | None = None

    def __new__(cls) -> _Empty:
        if cls._instance is None:
            cls._instance = super().__new__(cls)
        return cls._instance

    def __repr__(self) -> str:
        return "EMPTY"

    def __bool__(self) -> bool:
        return False


EMPTY = _Empty()


class Entry:
    """One blackboard entry: its value (or EMPTY), the declared port type if any, and its write count."""

    __slots__ = ("value", "type", "seq")

    def __init__(self, value: object = EMPTY, type_name: str | None = None) -> None:
        self.value = value
        self.type = type_name
        self.seq = 0

    def __repr__(self) -> str:
        return f"Entry({self.value!r}, type={self.type}, seq={self.seq})"


class Blackboard:
    """Key → :class:`Entry` storage of one tree instance.

    Args:
        parent: the caller's blackboard (None for the root tree).
        remapping: internal key → parent key (``port="{outer}"`` on the SubTree element).
        autoremap: ``_autoremap``: unresolved non-``_`` keys fall through to the parent.
    """

    __slots__ = ("parent", "remapping", "autoremap", "root", "storage")

    def __init__(
        self,
        parent: Blackboard | None = None,
        remapping: dict[str, str] | None = None,
        autoremap: bool = False,
    ) -> None:
        self.parent = parent
        self.remapping: dict[str, str] = dict(remapping or {})
        self.autoremap = autoremap
        self.root: Blackboard = parent.root if parent is not None else self
        self.storage: dict[str, Entry] = {}

    def child(self, remapping: dict[str, str] | None = None, autoremap: bool = False) -> Blackboard:
        """A new blackboard for a SubTree instance called from this one."""
        return Blackboard(self, remapping, autoremap)

    def entry(self, key: str) -> Entry | None:
        """The entry ``key`` resolves to (following ``@``, remapping and autoremap), or None."""
        found = self.storage.get(key)
        if found is not None:
            return found
        if key[:1] == "@":
            return self.root.storage.get(key[1:])
        parent = self.parent
        if parent is not None:
            target = self.remapping.get(key)
            if target is not None:
                return parent.entry(target)
            if self.autoremap and key[:1] != "_":
                return parent.entry(key)
        return None

    def declare(self, key: str, type_name: str | None = None) -> Entry:
        """Return the entry ``key`` resolves to, creating it (empty) where BT.CPP would create it."""
        if key[:1] == "@":
            return self.root.declare(key[1:], type_name)
        found = self.storage.get(key)
        if found is not None:
            if found.type is None and type_name is not None and type_name != "any":
                found.type = type_name
            return found
        parent = self.parent
        if parent is not None:
            target = self.remapping.get(key)
            if target is not None:
                return parent.declare(target, type_name)
            if self.autoremap and key[:1] != "_":
                return parent.declare(key, type_name)
        created = Entry(EMPTY, type_name if type_name != "any" else None)
        self.storage[key] = created
        return created

    def get(self, key: str, default: object = None) -> object:
        """The value of ``key``, or ``default`` (None) when the entry is missing or empty, as ``dict.get``."""
        e = self.entry(key)
        if e is None or e.value is EMPTY:
            return default
        return e.value

    def set(self, key: str, value: object) -> Entry:
        """Write ``value`` (as is, no conversion) and bump the entry's write count."""
        e = self.declare(key)
        e.value = value
        e.seq += 1
        return e

    def unset(self, key: str) -> bool:
        """Remove ``key`` from this blackboard's own storage (``@key``: the root's); True if it existed."""
        if key[:1] == "@":
            return self.root.storage.pop(key[1:], None) is not None
        return self.storage.pop(key, None) is not None

    def keys(self) -> Iterator[str]:
        """Keys stored locally, in insertion order."""
        return iter(self.storage)

    def snapshot(self) -> dict[str, object]:
        """Local values as a plain dict (EMPTY → None), for the trace's ``blackboard`` event."""
        return {k: (None if e.value is EMPTY else e.value) for k, e in self.storage.items()}
