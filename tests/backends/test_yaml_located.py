"""The located YAML reader that sim scenarios and dry-run scripts share (costbt_dsl.frontends.yaml_located)."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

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
