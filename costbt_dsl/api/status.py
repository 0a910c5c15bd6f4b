"""``NodeStatus``: the five statuses of BehaviorTree.CPP 4 as an :class:`enum.IntEnum`.

The values are the engine's own ints (:mod:`costbt_dsl.runtime.status`), so a ``NodeStatus`` compares
equal to them and costs nothing to return. What each kind of node may return is checked by the
public base classes with the tables below; anything else is a located run-time error naming the node
and where its type was registered.
"""

from __future__ import annotations

from enum import IntEnum

from costbt_dsl.runtime import status as _st


class NodeStatus(IntEnum):
    """A node's status, as BT.CPP's ``BT::NodeStatus``.

    >>> NodeStatus.SUCCESS == 2, NodeStatus["RUNNING"].name
    (True, 'RUNNING')
    """

    IDLE = _st.IDLE
    RUNNING = _st.RUNNING
    SUCCESS = _st.SUCCESS
    FAILURE = _st.FAILURE
    SKIPPED = _st.SKIPPED

    def is_completed(self) -> bool:
        """SUCCESS or FAILURE."""
        return self == NodeStatus.SUCCESS or self == NodeStatus.FAILURE

    def __str__(self) -> str:
        return self.name


def _table(*allowed: int) -> dict[object, int]:
    # Keys are statuses only: True == 1 and False == 0 would collide with RUNNING and IDLE, so the
    # nodes test ``r is True`` / ``r is False`` before looking a result up here.
    return {s: s for s in allowed}


#: Results a synchronous action may return (BT.CPP's SyncActionNode must never return RUNNING).
SYNC_RESULTS = _table(_st.SUCCESS, _st.FAILURE)
#: Results a condition may return (BT.CPP does not forbid RUNNING from a condition).
CONDITION_RESULTS = _table(_st.SUCCESS, _st.FAILURE, _st.RUNNING)
#: Results of ``on_start``/``on_running`` of a stateful action.
STATEFUL_RESULTS = _table(_st.SUCCESS, _st.FAILURE, _st.RUNNING)
#: Results an async action's coroutine may return.
ASYNC_RESULTS = _table(_st.SUCCESS, _st.FAILURE)
#: Results of a custom control's or decorator's ``tick`` (never IDLE).
CONTROL_RESULTS = _table(_st.SUCCESS, _st.FAILURE, _st.RUNNING, _st.SKIPPED)


def describe_result(value: object) -> str:
    """How a wrong result is named in an error: ``None``, ``'ok'`` (str), ``IDLE`` …"""
    if isinstance(value, int) and not isinstance(value, bool) and 0 <= value < len(_st.STATUS_NAMES):
        return _st.STATUS_NAMES[value]
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."
