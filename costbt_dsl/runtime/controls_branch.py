"""BT.CPP 4.10's branching controls: IfThenElse, WhileDoElse, Switch2..Switch6, TryCatch (reference §B).

The child counts of IfThenElse, WhileDoElse and SwitchN are checked when the node is ticked, as
BT.CPP does (the validator reports them earlier, under their own code).
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from typing import ClassVar

from costbt_dsl.runtime.blackboard import EMPTY
from costbt_dsl.runtime.controls_base import BuiltinControl, read_bool_port_or
from costbt_dsl.runtime.node import Port
from costbt_dsl.runtime.status import FAILURE, IDLE, RUNNING, SKIPPED, SUCCESS

# --------------------------------------------------------------------------------------------
# IfThenElse / WhileDoElse
# --------------------------------------------------------------------------------------------


class IfThenElseNode(BuiltinControl):
    """``IfThenElse``: tick the condition (child 0) once, then the chosen branch until it completes.

    Condition SUCCESS chooses child 1, FAILURE child 2 (with only 2 children the node fails and
    the condition is left in FAILURE, not reset); RUNNING returns RUNNING. While the branch runs
    the condition is **not** re-ticked. When the branch completes every child is reset and the
    choice forgotten. A SKIPPED condition raises; ``halt()`` forgets the choice.
    """

    def setup(self) -> None:
        """Set up this node's own state."""
        super().setup()
        self._branch = 0
        self._arity_ok = self._n in (2, 3)

    def clear(self) -> None:
        """Forget the chosen branch."""
        self._branch = 0

    def execute_tick(self) -> int:
        """One tick (BT.CPP ``IfThenElseNode::tick``)."""
        if not self._arity_ok:
            raise self.fail(f"IfThenElse '{self.name}' must have 2 or 3 children, it has {self._n}")
        self.status = RUNNING
        branch = self._branch
        ticks = self._ticks
        if branch == 0:
            cond = ticks[0]()
            if cond == SUCCESS:
                branch = self._branch = 1
            elif cond == FAILURE:
                if self._n == 2:
                    self.status = FAILURE
                    return FAILURE
                branch = self._branch = 2
            elif cond == RUNNING:
                return RUNNING
            else:
                raise self.fail(
                    f"IfThenElse '{self.name}': the condition returned "
                    f"{'SKIPPED' if cond == SKIPPED else 'IDLE'}; it must return SUCCESS, FAILURE or RUNNING"
                )
        st = ticks[branch]()
        if st == RUNNING:
            return RUNNING
        self._reset_all()
        self._branch = 0
        if st == IDLE:
            raise self._bad_status(branch, st)
        if st != SKIPPED:
            self.status = st
        return st


class WhileDoElseNode(BuiltinControl):
    """``WhileDoElse``: a reactive if-then-else that re-ticks the condition (child 0) every tick.

    Condition SUCCESS halts the else-branch (child 2, if any) and ticks child 1; FAILURE halts
    child 1 and ticks child 2 (with only 2 children the result is FAILURE); RUNNING returns
    RUNNING. A RUNNING branch returns RUNNING; a completed one resets every child and its status
    is returned. A SKIPPED condition raises (BT.CPP ends up returning IDLE and throws).
    """

    def setup(self) -> None:
        """Set up this node's own state."""
        super().setup()
        self._arity_ok = self._n in (2, 3)

    def execute_tick(self) -> int:
        """One tick (BT.CPP ``WhileDoElseNode::tick``)."""
        if not self._arity_ok:
            raise self.fail(f"WhileDoElse '{self.name}' must have 2 or 3 children, it has {self._n}")
        self.status = RUNNING
        ticks = self._ticks
        cond = ticks[0]()
        if cond == SUCCESS:
            if self._n == 3:
                self._reset_child(2)
            st = ticks[1]()
        elif cond == FAILURE:
            if self._n == 3:
                self._reset_child(1)
                st = ticks[2]()
            else:
                st = FAILURE
        elif cond == RUNNING:
            return RUNNING
        else:
            self._reset_all()
            raise self.fail(
                f"WhileDoElse '{self.name}': the condition returned "
                f"{'SKIPPED' if cond == SKIPPED else 'IDLE'}; it must return SUCCESS, FAILURE or RUNNING"
            )
        if st == RUNNING:
            return RUNNING
        self._reset_all()
        if st == IDLE:
            raise self._bad_status(1 if cond == SUCCESS else 2, st)
        if st != SKIPPED:
            self.status = st
        return st


# --------------------------------------------------------------------------------------------
# SwitchN
# --------------------------------------------------------------------------------------------

#: ``std::numeric_limits<float>::epsilon()``, the tolerance of the numeric case match.
FLOAT_EPS = 1.1920928955078125e-07
_INT32_MIN = -(2**31)
_INT32_MAX = 2**31 - 1
# What std::from_chars accepts as a whole string: no leading '+', no spaces.
_FROM_CHARS_INT = re.compile(r"-?[0-9]+")
_FROM_CHARS_REAL = re.compile(
    r"-?(?:(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?|inf(?:inity)?|nan(?:\([0-9A-Za-z_]*\))?)",
    re.IGNORECASE,
)
_NONZERO_DIGIT = re.compile(r"[1-9]")
_UNSET: object = object()


def switch_int(text: str, enums: Mapping[str, int] | None) -> int | None:
    """``text`` as BT.CPP's Switch reads an int: a scripting enum name, else a full-string int32."""
    if enums and text in enums:
        return int(enums[text])
    if _FROM_CHARS_INT.fullmatch(text) is None:
        return None
    digits = text.lstrip("-").lstrip("0") or "0"
    if len(digits) > 10:
        return None  # more digits than an int32 has (and int() refuses more than 4300)
    value = -int(digits) if text[0] == "-" else int(digits)
    if value < _INT32_MIN or value > _INT32_MAX:
        return None
    return value


def switch_real(text: str, enums: Mapping[str, int] | None) -> float | None:
    """``text`` as BT.CPP's Switch reads a double: an enum name, else a full-string in-range double."""
    if enums and text in enums:
        return float(enums[text])
    m = _FROM_CHARS_REAL.fullmatch(text)
    if m is None:
        return None
    paren = text.find("(")
    value = float(text if paren < 0 else text[:paren])  # nan(chars) → nan
    if math.isinf(value) and "inf" not in text.lower():
        return None  # overflow: from_chars reports result_out_of_range
    if value == 0.0 and _NONZERO_DIGIT.search(text.split("e")[0].split("E")[0]):
        return None  # underflow to zero
    return value


def switch_match(
    var: str,
    var_int: int | None,
    var_real: float | None,
    case: str,
    case_int: int | None,
    case_real: float | None,
) -> bool:
    """BT.CPP's ``CheckStringEquality``: equal strings, else equal ints, else doubles within FLOAT_EPS."""
    if var == case:
        return True
    if var_int is not None and case_int is not None and var_int == case_int:
        return True
    return var_real is not None and case_real is not None and abs(var_real - case_real) <= FLOAT_EPS


def _value_text(value: object) -> str | None:
    """A blackboard value as ``getInput<std::string>`` converts it; None when it cannot."""
    if isinstance(value, str):
        return value
    if isinstance(value, bool):  # BT.CPP stores bools as integers
        return "1" if value else "0"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return f"{value:f}"
    return None


def _port_text(port: Port | None) -> str | None:
    """The text of a string port, or None where BT.CPP's ``getInput`` fails (unset, missing entry)."""
    if port is None:
        return None
    if port.key is None:
        value = port.value
        return None if value is EMPTY else _value_text(value)
    entry = port.bb.entry(port.key)
    if entry is None or entry.value is EMPTY:
        return None
    return _value_text(entry.value)


class SwitchNode(BuiltinControl):
    """``SwitchN``: every tick, tick the child of the first case that matches ``variable``, else the last.

    A case matches when the texts are equal, else both are full-string int32 (or scripting enum
    names) and equal, else both are full-string doubles within float epsilon. A missing or unset
    ``variable`` selects the default (last) child; an unset case never matches. If another child
    was RUNNING it is halted first. The selected child's SKIPPED is returned as is; RUNNING is
    remembered; a completed status resets every child and is returned.
    """

    #: The number of cases (children = cases + 1 default).
    cases: ClassVar[int] = 0

    def setup(self) -> None:
        """Set up this node's own state."""
        super().setup()
        self._running = -1
        self._arity_ok = self._n == self.cases + 1
        self._variable = self.ports.get("variable")
        self._case_ports = tuple(self.ports.get(f"case_{i}") for i in range(1, self.cases + 1))
        self._enums: Mapping[str, int] | None = None
        self._literal_cases: tuple[tuple[str, int | None, float | None] | None, ...] = ()
        self._parse_cases()

    def prepare(self) -> None:
        """Cache the children's ticks and pre-parse the literal cases with the tree's enums."""
        super().prepare()
        enums = self.ctx.services.get("enums")
        self._enums = enums if isinstance(enums, Mapping) and enums else None
        self._parse_cases()

    def _parse_cases(self) -> None:
        parsed: list[tuple[str, int | None, float | None] | None] = []
        for p in self._case_ports:
            text = _port_text(p) if p is not None and p.key is None else None
            if text is None:
                parsed.append(None)
            else:
                parsed.append((text, switch_int(text, self._enums), switch_real(text, self._enums)))
        self._literal_cases = tuple(parsed)

    def clear(self) -> None:
        """Forget the running child."""
        self._running = -1

    def _select(self) -> int:
        """The index of the child to tick (BT.CPP's case loop)."""
        var = _port_text(self._variable)
        if var is None:
            return self.cases
        enums = self._enums
        var_int: object = _UNSET
        var_real: object = _UNSET
        literal = self._literal_cases
        for k, port in enumerate(self._case_ports):
            parsed = literal[k]
            if parsed is None:
                if port is None or port.key is None:
                    continue  # an unset case: getInput fails, the case is skipped
                text = _port_text(port)
                if text is None:
                    continue
                parsed = (text, _UNSET, _UNSET)  # type: ignore[assignment]
            case, case_int, case_real = parsed  # type: ignore[misc]
            if var == case:
                return k
            if var_int is _UNSET:
                var_int = switch_int(var, enums)
                var_real = switch_real(var, enums)
            if case_int is _UNSET:
                case_int = switch_int(case, enums)
                case_real = switch_real(case, enums)
            if switch_match(var, var_int, var_real, case, case_int, case_real):  # type: ignore[arg-type]
                return k
        return self.cases

    def execute_tick(self) -> int:
        """One tick (BT.CPP ``SwitchNode<N>::tick``)."""
        if not self._arity_ok:
            raise self.fail(
                f"{self.id} '{self.name}' must have {self.cases + 1} children ({self.cases} cases + default), "
                f"it has {self._n}"
            )
        match = self._select()
        running = self._running
        if running != -1 and running != match:
            self._reset_child(running)
        st = self._ticks[match]()
        if st == SKIPPED:
            self._running = -1
            return SKIPPED
        if st == RUNNING:
            self._running = match
            self.status = RUNNING
            return RUNNING
        self._reset_all()
        self._running = -1
        if st == IDLE:
            raise self._bad_status(match, st)
        self.status = st
        return st


class Switch2Node(SwitchNode):
    """``Switch2``: two cases + default (see :class:`SwitchNode`)."""

    cases = 2


class Switch3Node(SwitchNode):
    """``Switch3``: three cases + default (see :class:`SwitchNode`)."""

    cases = 3


class Switch4Node(SwitchNode):
    """``Switch4``: four cases + default (see :class:`SwitchNode`)."""

    cases = 4


class Switch5Node(SwitchNode):
    """``Switch5``: five cases + default (see :class:`SwitchNode`)."""

    cases = 5


class Switch6Node(SwitchNode):
    """``Switch6``: six cases + default (see :class:`SwitchNode`)."""

    cases = 6


# --------------------------------------------------------------------------------------------
# TryCatch
# --------------------------------------------------------------------------------------------


class TryCatchNode(BuiltinControl):
    """``TryCatch``: children 0..N-2 are a try-block ticked like a Sequence (with memory of the index).

    A try-child FAILURE resets every child and enters catch mode: the last child is ticked at
    once and until it completes; then every child is reset and the result is **FAILURE** whatever
    the catch child returned. All try-children done → SUCCESS (SKIPPED if all were skipped).
    With ``catch_on_halt`` true, halting the node while it is in the try-block halts the
    try-children and ticks the catch child once, synchronously (halting it if it is RUNNING).
    """

    def setup(self) -> None:
        """Set up this node's own state."""
        super().setup()
        self._idx = 0
        self._skipped = 0
        self._in_catch = False
        self._catch_on_halt_port = self.ports.get("catch_on_halt")

    def clear(self) -> None:
        """Forget the try index, the skip count and catch mode."""
        self._idx = 0
        self._skipped = 0
        self._in_catch = False

    def halt(self) -> None:
        """Run the catch child first when ``catch_on_halt`` and halted in the try-block; then reset all."""
        n = self._n
        st = self.status
        if (
            not self._in_catch
            and st != IDLE
            and st != SKIPPED
            and n >= 2
            and read_bool_port_or(self._catch_on_halt_port, False)
        ):
            for i in range(n - 1):
                self._reset_child(i)
            if self._ticks[n - 1]() == RUNNING:
                self._reset_child(n - 1)
        self.clear()
        for c in self.children:
            c.reset()
        self.status = IDLE

    def _tick_catch(self) -> int:
        st = self._ticks[self._n - 1]()
        if st == RUNNING:
            return RUNNING
        self._reset_all()
        self._idx = 0
        self._in_catch = False
        self.status = FAILURE
        return FAILURE

    def execute_tick(self) -> int:
        """One tick (BT.CPP ``TryCatchNode::tick``)."""
        n = self._n
        if n < 2:
            raise self.fail(f"TryCatch '{self.name}' needs at least 2 children, it has {n}")
        prev = self.status
        if prev == IDLE or prev == SKIPPED:
            self._skipped = 0
            self._in_catch = False
        self.status = RUNNING
        if self._in_catch:
            return self._tick_catch()
        ticks = self._ticks
        try_count = n - 1
        i = self._idx
        skipped = self._skipped
        try:
            while i < try_count:
                st = ticks[i]()
                if st == SUCCESS:
                    i += 1
                elif st == RUNNING:
                    self._idx = i
                    self._skipped = skipped
                    return RUNNING
                elif st == FAILURE:
                    self._skipped = skipped
                    self._reset_all()
                    self._idx = 0
                    self._in_catch = True
                    return self._tick_catch()
                elif st == SKIPPED:
                    i += 1
                    skipped += 1
                else:
                    raise self._bad_status(i, st)
        except BaseException:
            if not self._in_catch:
                self._idx = i
                self._skipped = skipped
            raise
        self._reset_all()
        self._idx = 0
        self._skipped = 0
        if skipped == try_count:
            return SKIPPED
        self.status = SUCCESS
        return SUCCESS
