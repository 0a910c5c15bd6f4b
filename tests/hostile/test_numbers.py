"""Numbers from files (issue 13, item 17): converted with a diagnostic, never a crash; the trace is strict JSON."""

from __future__ import annotations

import io
import json
import math

import pytest

from costbt_dsl.runtime.controls_branch import switch_int
from costbt_dsl.runtime.convert import ConversionError, coerce, convert, typed_literal
from costbt_dsl.runtime.trace import TraceWriter, json_value, strict_json

BIG = "9" * 5000


@pytest.mark.parametrize(
    ("text", "port_type", "words"),
    [
        (BIG, "int", "out of range (an integer port holds at most 64 bits)"),
        ("-" + BIG, "int", "out of range"),
        ("0x" + "f" * 17, "int", "out of range"),
        ("9223372036854775808", "int", "an int port holds at most 9223372036854775807"),
        ("18446744073709551616", "unsigned", "out of range"),
        ("1e400", "double", "out of range (a double holds about ±1.8e308)"),
    ],
)
def test_out_of_range_port_text_is_a_conversion_error(text: str, port_type: str, words: str) -> None:
    with pytest.raises(ConversionError) as info:
        convert(text, port_type)
    assert words in str(info.value) and len(str(info.value)) < 200


def test_in_range_port_text_converts() -> None:
    assert convert("0" * 5000 + "7", "int") == 7
    assert convert("-9223372036854775808", "int") == -(2**63)
    assert convert("18446744073709551615", "unsigned") == 2**64 - 1
    assert convert("0xff", "int") == 255
    assert math.isinf(convert("inf", "double"))  # written as inf: BT.CPP reads it


@pytest.mark.parametrize(
    "value", [math.nan, math.inf, 1.5, 2**63, -1, 10**5000], ids=["nan", "inf", "1.5", "2**63", "-1", "10**5000"]
)
def test_blackboard_values_on_int_ports_are_checked(value: object) -> None:
    port_type = "unsigned" if value == -1 else "int"
    with pytest.raises(ConversionError):
        coerce(value, port_type)


def test_typed_literal_and_switch_do_not_crash_on_long_integers() -> None:
    assert typed_literal(BIG) == float(BIG)
    assert typed_literal("0" * 5000 + "12") == 12
    assert switch_int(BIG, None) is None
    assert switch_int("-" + "0" * 5000 + "12", None) == -12


# -- the trace never writes NaN or Infinity: a non-finite float is written as its text ----------------


def _trace(*steps: tuple[str, dict[str, object]]) -> list[str]:
    stream = io.StringIO()
    writer = TraceWriter(stream, "M", "dry-run", "once")
    writer.on_tick(1, math.nan)
    for event, fields in steps:
        writer.on_event(event, **fields)
    writer.flush()
    return stream.getvalue().splitlines()


def _strict(line: str) -> object:
    def refuse(constant: str) -> object:
        raise AssertionError(f"non-JSON constant {constant} in {line}")

    return json.loads(line, parse_constant=refuse)


def test_non_finite_floats_anywhere_in_an_event_are_strings() -> None:
    lines = _trace(("costs", {"costs": {"a": math.inf}, "terms": [1.0, -math.inf, (math.nan,)]}))
    events = [_strict(line) for line in lines]
    assert events[1] == {"event": "tick", "tick": 1, "time": "nan"}
    assert events[2] == {
        "event": "costs",
        "tick": 1,
        "time": "nan",
        "costs": {"a": "inf"},
        "terms": [1.0, "-inf", ["nan"]],
    }


def test_json_value_and_strict_json_agree() -> None:
    assert json_value([math.nan, math.inf, 2.5]) == ["nan", "inf", 2.5]
    deep: list[object] = [math.inf]
    for _ in range(10_000):  # no recursion: depth does not matter
        deep = [deep]
    out = strict_json({"x": deep})
    out = out["x"]
    for _ in range(10_000):
        out = out[0]
    assert out == ["inf"]


def test_an_integer_too_long_to_print_does_not_stop_the_trace() -> None:
    lines = _trace(("costs", {"n": 10**5000}))
    assert _strict(lines[2])["n"] == f"an integer of {(10**5000).bit_length()} bits"  # type: ignore[index]
