"""``NodeStatus``: the five statuses of BehaviorTree.CPP 4, as ints with names.

The values are the engine's own ints (:mod:`costbt_dsl.runtime.status`), so a ``NodeStatus`` compares
equal to them and is returned at no cost. It behaves like an :class:`enum.IntEnum` (``NodeStatus.SUCCESS``,
``NodeStatus(2)``, ``NodeStatus["SUCCESS"]``, ``list(NodeStatus)``, ``.name``, ``.value``; each status is
one object, so ``is`` works) but is a plain ``int`` subclass: on Python 3.10 and 3.11 reading an
attribute of an ``Enum`` class costs about 120 ns (``EnumType`` defines ``__getattr__``), more than
a whole leaf tick, and ``return NodeStatus.SUCCESS`` is what every node does.

What each kind of node may return is checked by the public base classes; anything else is a
located run-time error naming the node and where its type was registered.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import ClassVar

from costbt_dsl.runtime import status as _st

__all__ = ["NodeStatus", "describe_result"]


class _StatusType(type):
    """The metaclass of :class:`NodeStatus`: iteration, lookup by name, and ``NodeStatus(value)``."""

    _members: tuple[NodeStatus, ...]
    _by_name: dict[str, NodeStatus]

    def __iter__(cls) -> Iterator[NodeStatus]:
        return iter(cls._members)

    def __len__(cls) -> int:
        return len(cls._members)

    def __getitem__(cls, name: str) -> NodeStatus:
        return cls._by_name[name]

    def __call__(cls, value: object) -> NodeStatus:
        if isinstance(value, str):
            raise ValueError(f"{value!r} is not a valid NodeStatus (use NodeStatus[{value!r}] for a name)")
        if isinstance(value, int) and not isinstance(value, bool) and 0 <= value < len(cls._members):
            return cls._members[value]
        raise ValueError(f"{value!r} is not a valid NodeStatus")


class NodeStatus(int, metaclass=_StatusType):
    """A node's status, as BT.CPP's ``BT::NodeStatus``.

    >>> NodeStatus.SUCCESS == 2, NodeStatus["RUNNING"].name, NodeStatus(3)
    (True, 'RUNNING', <NodeStatus.FAILURE: 3>)
    """

    IDLE: ClassVar[NodeStatus]
    RUNNING: ClassVar[NodeStatus]
    SUCCESS: ClassVar[NodeStatus]
    FAILURE: ClassVar[NodeStatus]
    SKIPPED: ClassVar[NodeStatus]
    name: str

    @property
    def value(self) -> int:
        """The status as a plain int (the engine's value)."""
        return int(self)

    def is_completed(self) -> bool:
        """SUCCESS or FAILURE."""
        return self is NodeStatus.SUCCESS or self is NodeStatus.FAILURE

    def __repr__(self) -> str:
        return f"<NodeStatus.{self.name}: {int(self)}>"

    def __str__(self) -> str:
        return self.name

    def __format__(self, spec: str) -> str:
        return format(self.name, spec)

    def __reduce__(self) -> tuple[type[NodeStatus], tuple[int]]:
        return NodeStatus, (int(self),)

    def __copy__(self) -> NodeStatus:
        return self

    def __deepcopy__(self, memo: object) -> NodeStatus:
        return self


def _make() -> tuple[NodeStatus, ...]:
    members = []
    for value, name in enumerate(_st.STATUS_NAMES):
        member = int.__new__(NodeStatus, value)
        member.name = name
        setattr(NodeStatus, name, member)
        members.append(member)
    NodeStatus._members = tuple(members)
    NodeStatus._by_name = {m.name: m for m in members}
    return NodeStatus._members


_MEMBERS = _make()


def describe_result(value: object) -> str:
    """How a wrong result is named in an error: ``None``, ``'ok'`` (str), ``IDLE`` …"""
    if isinstance(value, int) and not isinstance(value, bool) and 0 <= value < len(_st.STATUS_NAMES):
        return _st.STATUS_NAMES[value]
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."
