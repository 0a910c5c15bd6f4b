"""JSON that Python's decoder cannot take, located: nesting too deep, integers too long.

``json.loads`` recurses (a text nested some thousand levels deep raises RecursionError) and refuses
integers of more than 4300 digits with a bare ValueError. Readers of JSON files (``graph.json``,
trace lines) call :func:`loads_located`, which turns both into :class:`JsonLimit` with the line and
column of the bracket or the number; the scans that find them run only then, never on good input.
"""

from __future__ import annotations

import json
import re
from typing import Any

__all__ = ["MAX_JSON_DEPTH", "JsonLimit", "loads_located"]

#: The depth a too-deep text is reported at (the decoder itself stops somewhat below the recursion limit).
MAX_JSON_DEPTH = 500
_BRACKETS = re.compile(r'"(?:[^"\\]|\\.)*"|[\[\]{}]')
_LONG_INT = re.compile(r'"(?:[^"\\]|\\.)*"|-?[0-9]{4301,}')


class JsonLimit(ValueError):
    """A JSON text the decoder cannot take; ``line`` and ``column`` (1-based) are where, ``str()`` is why."""

    def __init__(self, message: str, text: str, offset: int) -> None:
        super().__init__(message)
        self.line = text.count("\n", 0, offset) + 1
        self.column = offset - (text.rfind("\n", 0, offset) + 1) + 1


def _too_deep(text: str) -> JsonLimit:
    """The problem at the first bracket nested deeper than :data:`MAX_JSON_DEPTH` (brackets in strings do not count)."""
    depth = 0
    for m in _BRACKETS.finditer(text):
        token = m.group(0)
        if token in "[{":
            depth += 1
            if depth > MAX_JSON_DEPTH:
                return JsonLimit(f"it nests deeper than {MAX_JSON_DEPTH} levels", text, m.start())
        elif token in "]}":
            depth -= 1
    return JsonLimit("it nests too deeply", text, 0)  # pragma: no cover - the decoder stops later


def _too_long(text: str, exc: ValueError) -> JsonLimit:
    """The problem at the first integer too long for :func:`int` (one outside a string)."""
    for m in _LONG_INT.finditer(text):
        if m.group(0)[0] != '"':
            digits = len(m.group(0).lstrip("-"))
            return JsonLimit(f"it holds an integer of {digits} digits (at most 4300 can be read)", text, m.start())
    return JsonLimit(" ".join(str(exc).split()), text, 0)


def loads_located(text: str) -> Any:
    """``json.loads(text)``, with the decoder's limits as :class:`JsonLimit` at their place.

    Raises:
        json.JSONDecodeError: the text is not JSON.
        JsonLimit: the text nests too deeply or holds an integer too long to convert.
    """
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        raise
    except RecursionError:
        raise _too_deep(text) from None
    except ValueError as exc:  # int() refuses more than 4300 digits
        raise _too_long(text, exc) from None
