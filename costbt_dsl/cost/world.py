"""Reading the world state the cost model needs from the root blackboard (SPEC.md §5).

The backend keeps these entries current; this module only reads and checks them:

=================== ===================================================================
``robot_position``  ``[x, y, z]`` metres (a list, tuple or numpy array); ``[x, y]`` is also
                    accepted and then distances are measured in the floor plane.
``human_present``   a bool (also ``0``/``1`` and the strings ``true``/``false``/``1``/``0``);
                    missing means absent.
``human_position``  like ``robot_position``; needed only while the human is present.
``task_claims``     a mapping task id → agent id; missing means no claims.
``tasks_done``      a list (or any iterable) of task ids finished by anyone; ids that are not
                    tasks of the document are ignored.
``human_landmarks`` optional ``{"shoulder": 1.41, "waist": 1.03, "knee": 0.48}`` (metres; a
                    missing key keeps its default) or a sequence ``(shoulder, waist, knee)``;
                    read whether or not the human is present (E is a task's lifting risk for
                    a worker), missing or None means the defaults. While nobody is in
                    the cell a backend restores what it held before anyone entered (the
                    sim does), so E does not keep the landmarks of a worker who left.
=================== ===================================================================

A value of the wrong shape or type raises :class:`CostInputError` naming the key: that is a
backend bug. A missing entry is not an error (the run may not have set it yet); the term that
needs it is 0 and the key is listed in :attr:`CostResult.missing
<costbt_dsl.cost.model.CostResult.missing>` (``CostEvaluator(strict=True)`` raises instead).
"""

from __future__ import annotations

import copy
import math
from collections.abc import Iterable, Mapping, Sequence

import numpy as np

from costbt_dsl.cost.wisha import Landmarks
from costbt_dsl.runtime.blackboard import EMPTY, Blackboard

__all__ = [
    "MAX_COORDINATE_M",
    "MAX_LANDMARK_M",
    "CostInputError",
    "LastValue",
    "read_bool",
    "read_claims",
    "read_done",
    "read_landmarks",
    "read_position",
]

ROBOT_POSITION = "robot_position"
HUMAN_PRESENT = "human_present"
HUMAN_POSITION = "human_position"
TASK_CLAIMS = "task_claims"
TASKS_DONE = "tasks_done"
HUMAN_LANDMARKS = "human_landmarks"

MAX_COORDINATE_M = 1.0e6
"""The largest magnitude of a position coordinate, in metres (the document's task bound, COST003).

Beyond it distances overflow or lose every digit that matters, and costs become NaN."""

MAX_LANDMARK_M = 10.0
"""The highest body-landmark height accepted from ``human_landmarks``, in metres."""

_TRUE = frozenset({"true", "1", "yes", "on"})
_FALSE = frozenset({"false", "0", "no", "off", ""})


class CostInputError(ValueError):
    """A blackboard entry the cost model reads holds a value of the wrong shape or type.

    Attributes:
        key: the blackboard key.
        message: what is wrong.
    """

    def __init__(self, key: str, message: str) -> None:
        self.key = key
        self.message = message
        super().__init__(f"blackboard entry {key!r}: {message}")


def read_position(bb: Blackboard, key: str) -> np.ndarray | None:
    """The position stored under ``key`` as a float array of 2 or 3 numbers, or None if missing.

    Each coordinate is finite and within ±:data:`MAX_COORDINATE_M` metres.

    Raises:
        CostInputError: the value is not 2 or 3 such numbers.
    """
    return position_of(bb.get(key, None), key)


def position_of(value: object, key: str) -> np.ndarray | None:
    """``value`` (read from ``key``) as a position; see :func:`read_position`."""
    if value is None or value is EMPTY:
        return None
    if type(value) is list or type(value) is tuple:  # the common case, without the ABC checks below
        n = len(value)  # type: ignore[arg-type]
        if (n == 3 or n == 2) and all(type(v) is float or type(v) is int for v in value):  # type: ignore[union-attr]
            if all(-MAX_COORDINATE_M <= v <= MAX_COORDINATE_M for v in value):  # type: ignore[union-attr]
                return np.array(value, dtype=np.float64)
            raise _out_of_range(key, value)
    if isinstance(value, str | bytes) or not isinstance(value, Sequence | np.ndarray):
        raise CostInputError(key, f"expected [x, y, z] in metres, got {value!r}")
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise CostInputError(key, f"expected [x, y, z] in metres, got {value!r}") from None
    if arr.shape not in ((3,), (2,)):
        raise CostInputError(key, f"expected 3 (or 2) numbers, got {value!r}")
    if not (np.abs(arr) <= MAX_COORDINATE_M).all():  # also false for NaN
        raise _out_of_range(key, value)
    return arr


def _out_of_range(key: str, value: object) -> CostInputError:
    """The error for a position with a coordinate that is not finite or beyond ±MAX_COORDINATE_M."""
    return CostInputError(key, f"coordinates must be finite metres within ±{MAX_COORDINATE_M:g}, got {_short(value)}")


def _short(value: object, limit: int = 120) -> str:
    """``repr(value)`` cut to ``limit`` characters (a message never echoes an unbounded value)."""
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 1] + "…"


def read_bool(bb: Blackboard, key: str, default: bool = False) -> bool:
    """A bool entry; numbers are true when non-zero, strings ``true``/``false``/``1``/``0``.

    Raises:
        CostInputError: a string or value that is not a boolean.
    """
    value = bb.get(key, None)
    if value is None or value is EMPTY:
        return default
    if isinstance(value, bool | np.bool_):
        return bool(value)
    if isinstance(value, int | float | np.integer | np.floating):
        if isinstance(value, float | np.floating) and math.isnan(value):
            raise CostInputError(key, "NaN is not a boolean")
        return value != 0
    if isinstance(value, str):
        low = value.strip().lower()
        if low in _TRUE:
            return True
        if low in _FALSE:
            return False
    raise CostInputError(key, f"expected a boolean, got {value!r}")


def read_claims(bb: Blackboard) -> Mapping[str, str]:
    """``task_claims`` (task id → agent id), empty when missing.

    Raises:
        CostInputError: the value is not a mapping.
    """
    value = bb.get(TASK_CLAIMS, None)
    if value is None or value is EMPTY:
        return {}
    if not isinstance(value, Mapping):
        raise CostInputError(TASK_CLAIMS, f"expected a mapping task id -> agent id, got {value!r}")
    return value


def read_done(bb: Blackboard) -> Sequence[str] | Iterable[str]:
    """``tasks_done`` as stored (a list, tuple, set …), empty when missing.

    Raises:
        CostInputError: the value is a string or not iterable.
    """
    value = bb.get(TASKS_DONE, None)
    if value is None or value is EMPTY:
        return ()
    if isinstance(value, str | bytes) or not isinstance(value, Iterable):
        raise CostInputError(TASKS_DONE, f"expected a list of task ids, got {value!r}")
    return value


def _landmark_number(value: object, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise CostInputError(HUMAN_LANDMARKS, f"{name} must be a number of metres, got {value!r}")
    f = float(value)
    if not 0 <= f <= MAX_LANDMARK_M:  # also false for NaN
        raise CostInputError(HUMAN_LANDMARKS, f"{name} must be a height in [0, {MAX_LANDMARK_M:g}] m, got {value!r}")
    return f


def parse_landmarks(value: object, default: Landmarks) -> Landmarks:
    """Landmarks from a ``human_landmarks`` value (see the module docstring).

    Args:
        value: a mapping with any of ``shoulder``/``waist``/``knee``, a sequence of three
            numbers, or None (the default).
        default: the heights a missing key keeps.

    Raises:
        CostInputError: unknown keys, non-numbers, or not shoulder > waist > knee ≥ 0.
    """
    if value is None or value is EMPTY:
        return default
    if isinstance(value, Mapping):
        unknown = set(value) - set(Landmarks._fields)
        if unknown:
            raise CostInputError(HUMAN_LANDMARKS, f"unknown landmark(s) {sorted(map(str, unknown))}")
        got = Landmarks(
            *(
                _landmark_number(value[name], name) if name in value else getattr(default, name)
                for name in Landmarks._fields
            )
        )
    elif isinstance(value, Sequence | np.ndarray) and not isinstance(value, str | bytes):
        if len(value) != 3:
            raise CostInputError(HUMAN_LANDMARKS, f"expected (shoulder, waist, knee), got {value!r}")
        got = Landmarks(*(_landmark_number(v, n) for v, n in zip(value, Landmarks._fields, strict=True)))
    else:
        raise CostInputError(HUMAN_LANDMARKS, f"expected {{'shoulder': …, 'waist': …, 'knee': …}}, got {value!r}")
    if not got.shoulder > got.waist > got.knee:
        raise CostInputError(HUMAN_LANDMARKS, f"heights must satisfy shoulder > waist > knee, got {tuple(got)}")
    return got


class LastValue:
    """Remembers the last value read from one blackboard entry and what it was converted to.

    World-state entries such as ``human_landmarks`` change rarely while the cost model reads them
    every tick; a backend stores a new object when the value changes. The conversion is reused
    while the entry holds the same object with an equal value (a copy of the value is kept, so an
    object mutated in place is converted again).
    """

    __slots__ = ("_obj", "_copy", "_result", "_valid")

    def __init__(self) -> None:
        self._obj: object = None
        self._copy: object = None
        self._result: object = None
        self._valid = False

    def get(self, value: object) -> tuple[bool, object]:
        """(True, the cached conversion) when ``value`` is the remembered, unchanged object."""
        if self._valid and value is self._obj and value == self._copy:
            return True, self._result
        return False, None

    def remember(self, value: object, result: object) -> None:
        """Remember ``value`` (a shallow copy of it) and its conversion ``result``."""
        self._obj = value
        self._copy = copy.copy(value)
        self._result = result
        self._valid = True


def read_landmarks(bb: Blackboard, default: Landmarks) -> Landmarks:
    """``human_landmarks`` from the blackboard, ``default`` when missing.

    Raises:
        CostInputError: see :func:`parse_landmarks`.
    """
    return parse_landmarks(bb.get(HUMAN_LANDMARKS, None), default)
