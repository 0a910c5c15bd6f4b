"""Conversion of port text to typed values, following BehaviorTree.CPP's ``convertFromString``.

Used by the validator (a literal on a strongly typed port is test-converted at load time) and by
the runtime when a port is read. Values are plain Python objects: ``int`` (int64 and unsigned),
``float`` (double), ``bool``, ``str``; a ``NodeStatus`` is its int code from :mod:`.status`.
"""

from __future__ import annotations

import math
import re

from costbt_dsl.runtime.status import STATUS_BY_NAME

_INT_RE = re.compile(r"[+-]?[0-9]+\Z")
_HEX_RE = re.compile(r"[+-]?0[xX][0-9a-fA-F]+\Z")
_FLOAT_RE = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?\Z|[+-]?(?:inf|nan|infinity)\Z", re.I)
_TRUE = frozenset({"true", "TRUE", "True", "1"})
_FALSE = frozenset({"false", "FALSE", "False", "0"})

INT64_MIN = -(2**63)
INT64_MAX = 2**63 - 1
UINT64_MAX = 2**64 - 1
#: Digits after the leading zeros that any 64-bit integer fits in (decimal 20, hex 16).
_MAX_DIGITS = {10: 20, 16: 16}


class ConversionError(ValueError):
    """A text cannot be converted to the requested type; the message says why."""


def _int_text(t: str, base: int) -> int | None:
    """The integer ``t`` (already matched, sign and ``0x`` included) or None when it is beyond 64 bits.

    Leading zeros are dropped first, so that neither a long run of them nor a 5000-digit number
    reaches :func:`int` (which refuses more than 4300 digits).
    """
    sign = -1 if t[0] == "-" else 1
    digits = t.lstrip("+-")
    if base == 16:
        digits = digits[2:]
    digits = digits.lstrip("0") or "0"
    if len(digits) > _MAX_DIGITS[base]:
        return None
    value = sign * int(digits, base)
    return value if INT64_MIN <= value <= UINT64_MAX else None


def parse_int(text: str) -> int:
    """Full-string integer parse (decimal or ``0x`` hex, at most 64 bits); raises ConversionError."""
    t = text.strip()
    base = 10 if _INT_RE.match(t) else 16 if _HEX_RE.match(t) else 0
    if not base:
        raise ConversionError(f"'{_shown(text)}' is not an integer")
    value = _int_text(t, base)
    if value is None:
        raise ConversionError(f"'{_shown(text)}' is out of range (an integer port holds at most 64 bits)")
    return value


def _shown(text: str) -> str:
    """``text`` for a message: at most about 30 characters."""
    return text if len(text) <= 30 else f"{text[:27]}... ({len(text)} characters)"


def parse_double(text: str) -> float:
    """Full-string floating-point parse; raises ConversionError."""
    t = text.strip()
    if _FLOAT_RE.match(t):
        value = float(t)
        if math.isinf(value) and "inf" not in t.lower():
            raise ConversionError(f"'{_shown(text)}' is out of range (a double holds about ±1.8e308)")
        return value
    raise ConversionError(f"'{_shown(text)}' is not a number")


def parse_bool(text: str) -> bool:
    """BT.CPP's bool texts: true/false/TRUE/FALSE/True/False/1/0."""
    t = text.strip()
    if t in _TRUE:
        return True
    if t in _FALSE:
        return False
    raise ConversionError(f"'{text}' is not a bool (use true or false)")


def parse_status(text: str) -> int:
    """A NodeStatus name (IDLE RUNNING SUCCESS FAILURE SKIPPED) to its code."""
    t = text.strip()
    if t in STATUS_BY_NAME:
        return STATUS_BY_NAME[t]
    raise ConversionError(f"'{text}' is not a NodeStatus (IDLE, RUNNING, SUCCESS, FAILURE, SKIPPED)")


def convert(text: str, port_type: str) -> object:
    """Convert ``text`` to ``port_type`` (a canonical type of :mod:`costbt_dsl.ir.catalogue`)."""
    if port_type == "int":
        value = parse_int(text)
        if value > INT64_MAX:
            raise ConversionError(f"'{_shown(text)}' is out of range (an int port holds at most {INT64_MAX})")
        return value
    if port_type == "unsigned":
        value = parse_int(text)
        if value < 0:
            raise ConversionError(f"'{_shown(text)}' is negative, the port takes an unsigned integer")
        return value
    if port_type == "double":
        return parse_double(text)
    if port_type == "bool":
        return parse_bool(text)
    if port_type == "NodeStatus":
        return parse_status(text)
    return text


def coerce(value: object, port_type: str) -> object:
    """Convert a blackboard value read through a port to ``port_type`` (strings are universal donors)."""
    if isinstance(value, str):
        return convert(value, port_type)
    if port_type in ("int", "unsigned"):
        if isinstance(value, bool):
            return int(value)
        if isinstance(value, float):
            if not math.isfinite(value) or value != math.floor(value):
                raise ConversionError(f"{value} is not an integer")
            value = int(value)
        if isinstance(value, int):
            low, high = (0, UINT64_MAX) if port_type == "unsigned" else (INT64_MIN, INT64_MAX)
            if not low <= value <= high:
                shown = str(value) if value.bit_length() <= 128 else f"an integer of {value.bit_length()} bits"
                raise ConversionError(f"{shown} is out of range for an {port_type} port")
        return value
    if port_type == "double" and isinstance(value, int):
        return float(value)
    if port_type == "bool" and isinstance(value, int | float) and not isinstance(value, bool):
        return value != 0
    if port_type == "string" and not isinstance(value, str):
        return typed_to_string(value)
    return value


def typed_literal(text: str) -> object:
    """BT.CPP 4.9.1+ typing of a literal SubTree remapping: integer text → int, number → float, else str."""
    t = text.strip()
    if _INT_RE.match(t):
        value = _int_text(t, 10)
        if value is not None and value <= INT64_MAX:
            return value
    try:
        if _FLOAT_RE.match(t):
            return float(t)
    except ValueError:
        pass
    return text


def typed_to_string(value: object) -> str:
    """How BT.CPP prints a value with ``to_string`` (doubles with six decimals)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return f"{value:f}"
    return str(value)
