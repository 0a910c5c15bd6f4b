"""The located YAML reader that sim scenarios and dry-run scripts share (costbt_dsl.frontends.yaml_located)."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from costbt_dsl.diagnostics import DiagnosticError, render_concise
from costbt_dsl.frontends.yaml_located import TICK_MODES, LocatedYamlReader, is_number, read_located


class _Pairs(LocatedYamlReader[dict[str, object]]):
    """A toy format: a mapping of names to numbers (XYZ002 otherwise), with an optional tick_mode (XYZ003)."""

    def __init__(self, path: str) -> None:
        super().__init__(path, "XYZ001")

    def parse(self, root: yaml.Node | None) -> dict[str, object]:
        out: dict[str, object] = {}
        if not isinstance(root, yaml.MappingNode):
            return out
        for k, v in root.value:
            key = str(self.value(k))
            if key == "tick_mode":
                out[key] = self.tick_mode(v, "XYZ003")
            elif is_number(self.value(v)):
                out[key] = self.value(v)
            else:
                self.err("XYZ002", f"{key} must be a number", v)
        return out


def _problems(text: str) -> list[str]:
    with pytest.raises(DiagnosticError) as info:
        _Pairs("f.yaml").parse_text(text)
    return [render_concise(d) for d in info.value.diagnostics]


def test_values_are_read() -> None:
    assert _Pairs("f.yaml").parse_text("a: 1\nb: 2.5\ntick_mode: exactly-once\n") == {
        "a": 1,
        "b": 2.5,
        "tick_mode": "exactly-once",
    }
    assert _Pairs("f.yaml").parse_text("") == {}


def test_every_problem_is_reported_once_at_its_value() -> None:
    assert _problems("a: x\nb: 1\nc: [1]\ntick_mode: twice\n") == [
        "f.yaml:1:4: error[XYZ002]: a must be a number",
        "f.yaml:3:4: error[XYZ002]: c must be a number",
        "f.yaml:4:12: error[XYZ003]: tick_mode must be once or exactly-once, got 'twice'",
    ]


def test_invalid_yaml_is_the_formats_code_at_the_problem() -> None:
    assert _problems("a: [1, 2\n") == [
        "f.yaml:2:1: error[XYZ001]: invalid YAML: expected ',' or ']', but got '<stream end>'"
    ]


def test_numbers_are_finite_and_not_booleans() -> None:
    assert [is_number(v) for v in (0, -2, 1.5)] == [True, True, True]
    assert [is_number(v) for v in (True, float("inf"), float("nan"), "1", None)] == [False] * 5
    assert TICK_MODES == ("once", "exactly-once")


def test_read_located(tmp_path: Path) -> None:
    good = tmp_path / "good.yaml"
    good.write_text("a: 1\n", encoding="utf-8")
    assert read_located(str(good), "XYZ001", "the file") == "a: 1\n"
    bad = tmp_path / "latin1.yaml"
    bad.write_bytes(b"a: \xe9\n")
    for path in (bad, tmp_path / "missing.yaml"):
        with pytest.raises(DiagnosticError) as info:
            read_located(str(path), "XYZ001", "the file")
        (d,) = info.value.diagnostics
        assert render_concise(d).startswith(f"{path}:1:1: error[XYZ001]: cannot read the file: ")


# -- the reading policy (issue 13, item 16): what the document front end refuses, located ------------


@pytest.mark.parametrize(
    ("text", "where", "words"),
    [
        ("a: " + "[" * 100_000 + "]" * 100_000 + "\n", "1:103", "nested more than 100 levels deep"),
        (
            "a: !!python/object/apply:os.system [x]\n",
            "1:4",
            "the tag '!!python/object/apply:os.system' is not supported",
        ),
        ("a: !!python/name:os.system ''\n", "1:4", "the tag '!!python/name:os.system' is not supported"),
        ("a: !custom 3\n", "1:4", "the tag '!custom' is not supported"),
        ("a: !!binary aGk=\n", "1:4", "the tag '!!binary' is not supported"),
        ("a: " + "9" * 5000 + "\n", "1:4", "is out of range (at most 64 bits)"),
        ("a: 18446744073709551616\n", "1:4", "is out of range (at most 64 bits)"),
        ("a: -9223372036854775809\n", "1:4", "is out of range (at most 64 bits)"),
        ("a: " + "0" * 5000 + "1\n", "1:4", "is out of range (at most 64 bits)"),
        ("a: &x [1]\nb: *x\n", "2:4", "anchors and aliases (&name, *name) are not supported"),
        ("a: &a [*a]\n", "1:8", "anchors and aliases"),
        ("a: 1\nb: 2\na: 3\n", "3:1", "'a' is written twice in this mapping; keep one"),
        ("a: {x: 1, x: 2}\n", "1:11", "'x' is written twice"),
        ("? [1, 2]\n: 3\n", "1:3", "a key must be a single value (a name or a number), not a list"),
        ("a: .nan\n", "1:4", "the number '.nan' is not finite"),
        ("a: -.inf\n", "1:4", "the number '-.inf' is not finite"),
        ("a: 1.0e+999\n", "1:4", "the number '1.0e+999' is not finite"),
        ("a: !!int x\n", "1:4", "'x' is not an integer"),
        ("a: !!bool maybe\n", "1:4", "'maybe' is not true or false"),
        ("a: 1\n---\nb: 2\n", "2:1", "the file holds several YAML documents (---); keep one"),
        (
            "a: \x00\n",
            "1:4",
            "invalid YAML: character #x0000 is not allowed in YAML (special characters are not allowed)",
        ),
    ],
)
def test_the_policy_refuses_at_the_place(text: str, where: str, words: str) -> None:
    (problem,) = _problems(text)
    assert problem.startswith(f"f.yaml:{where}: error[XYZ001]: "), problem
    assert words in problem and "\n" not in problem


def test_the_policy_reports_every_refusal_in_order() -> None:
    assert _problems("a: .nan\nb: !!python/none ''\na: 2\n") == [
        "f.yaml:1:4: error[XYZ001]: the number '.nan' is not finite; write a finite number",
        "f.yaml:2:4: error[XYZ001]: the tag '!!python/none' is not supported: costbt reads plain values and "
        "constructs no tags",
        "f.yaml:3:1: error[XYZ001]: 'a' is written twice in this mapping; keep one",
    ]


def test_values_are_yaml_core_types_only() -> None:
    """Dates and merge keys are text; 64-bit integers, hex, octal and plain floats are numbers."""
    got = _Values("f.yaml").parse_text(
        "d: 2024-01-01\n'<<': x\nbig: 18446744073709551615\nneg: -9223372036854775808\nh: 0x1F\n"
        "f: 1.5e+3\nt: yes\nn: ~\nl: [1, {k: v}]\n"
    )
    assert got == {
        "d": "2024-01-01",
        "<<": "x",
        "big": 2**64 - 1,
        "neg": -(2**63),
        "h": 31,
        "f": 1500.0,
        "t": True,
        "n": None,
        "l": [1, {"k": "v"}],
    }


class _Values(LocatedYamlReader[object]):
    """A toy format that keeps the whole document's value."""

    def __init__(self, path: str) -> None:
        super().__init__(path, "XYZ001")

    def parse(self, root: yaml.Node | None) -> object:
        return None if root is None else self.value(root)


def test_deep_but_allowed_nesting_reads() -> None:
    assert _Values("f.yaml").parse_text("a: " + "[" * 99 + "]" * 99 + "\n") is not None


def test_read_located_refuses_a_huge_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import costbt_dsl.frontends.text_input as text_input

    monkeypatch.setattr(text_input, "MAX_INPUT_BYTES", 4)
    big = tmp_path / "big.yaml"
    big.write_text("a: 12345\n", encoding="utf-8")
    with pytest.raises(DiagnosticError) as info:
        read_located(str(big), "XYZ001", "the file")
    assert [render_concise(d) for d in info.value.diagnostics] == [
        f"{big}:1:1: error[XYZ001]: cannot read the file: the file is too large (more than 4 bytes)"
    ]


_PIECES = st.sampled_from(
    ["a", ": ", "\n", "  ", "- ", "[", "]", "{", "}", ", ", "&x ", "*x", "!!python/none ", "!t ", "? ", "---\n"]
    + [".nan", ".inf", "1e999", "9" * 30, "0x1F", "'q'", '"\\x00"', "~", "yes", "2024-01-01", "#c", "\t", "\x00"]
)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(_PIECES, max_size=40).map("".join))
def test_any_text_is_a_value_or_located_one_line_problems(text: str) -> None:
    """Whatever the text, the reader returns or raises DiagnosticError: one line per problem, in the file."""
    try:
        _Values("f.yaml").parse_text(text)
    except DiagnosticError as exc:
        assert exc.diagnostics
        for d in exc.diagnostics:
            assert d.span.path == "f.yaml" and d.span.line >= 1 and d.span.column >= 1
            assert "\n" not in d.message and d.code == "XYZ001"
