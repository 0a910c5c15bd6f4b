"""Bugs found by the DSL's author, each pinned: task comments in XML, non-finite distances, DSL value positions."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from costbt_dsl.frontends import load_document
from costbt_dsl.frontends.cbt_frontend import parse_cbt_string
from costbt_dsl.frontends.writers import write_cbt, write_xml, write_yaml
from costbt_dsl.frontends.writers.compare import ir_difference
from costbt_dsl.frontends.xml import parse_xml_string
from costbt_dsl.frontends.yaml_frontend import parse_yaml_string
from costbt_dsl.ir.catalogue import Catalogue
from costbt_dsl.validate import validate

HEAD = '<root BTCPP_format="4" xmlns:costbt="https://costbt.dev/xml/1">\n'
TREE = '  <BehaviorTree ID="M"><AlwaysSuccess/></BehaviorTree>\n'
TASK = '    <costbt:Task id="{id}" position="0;0;0" weight="1" duration="1"{extra}/>\n'


def tasks_xml(*tasks: str) -> str:
    """A document whose ``<costbt:Tasks>`` holds ``tasks`` (raw lines)."""
    return HEAD + TREE + "  <costbt:Tasks>\n" + "".join(tasks) + "  </costbt:Tasks>\n</root>\n"


def test_comments_before_a_task_survive_xml_to_xml() -> None:
    text = tasks_xml(
        "    <!-- the first gear -->\n",
        TASK.format(id="a", extra=""),
        "    <!--two-->\n    <!-- lines -->\n",
        TASK.format(id="b", extra=""),
        TASK.format(id="c", extra=""),
    )
    doc, diagnostics = parse_xml_string(text, "t.xml")
    assert doc is not None and diagnostics == []
    assert [t.comments_before for t in doc.tasks] == [(" the first gear ",), ("two", " lines "), ()]
    written = write_xml(doc)
    assert "<!-- the first gear -->" in written and "<!--two-->" in written
    again, _ = parse_xml_string(written, "t.xml")
    assert again is not None and ir_difference(doc, again) is None
    for write, parse in ((write_yaml, parse_yaml_string), (write_cbt, parse_cbt_string)):
        other, problems = parse(write(doc), "t")
        assert (
            other is not None
            and problems == []
            and [t.comments_before for t in other.tasks] == [t.comments_before for t in doc.tasks]
        )


@pytest.mark.parametrize("value", ["inf", "-inf", "nan", "Infinity"])
def test_a_non_finite_horizontal_distance_is_refused_in_xml(value: str) -> None:
    doc, diagnostics = parse_xml_string(tasks_xml(TASK.format(id="a", extra=f' horizontal="{value}"')), "t.xml")
    assert [(d.code, d.span.line, d.span.column) for d in diagnostics] == [("TASK001", 4, 66)]
    assert "finite" in diagnostics[0].message
    assert doc is not None and doc.tasks == ()


def test_every_accepted_horizontal_value_can_be_written() -> None:
    for value in ("0.25", "1e300", "moderate", "far"):
        doc, diagnostics = parse_xml_string(tasks_xml(TASK.format(id="a", extra=f' horizontal="{value}"')), "t.xml")
        assert doc is not None and diagnostics == [], value
        h = doc.tasks[0].horizontal
        assert isinstance(h, str) or math.isfinite(h)
        for write in (write_xml, write_yaml, write_cbt):
            assert write(doc)


def _script_error(path: Path, text: str) -> tuple[int, int]:
    path.write_text(text, encoding="utf-8")
    doc, diagnostics = load_document(str(path))
    assert doc is not None and diagnostics == []
    (d,) = [d for d in validate(doc, Catalogue.builtin()) if d.code == "SCR401"]
    return d.span.line, d.span.column


@pytest.mark.parametrize(
    ("value", "bad"),
    [
        ("msg := 'a\\\"b'; x := := 1", ":= 1"),  # an escaped quote before the error
        ("msg := 'a&amp;b\\\\c'; x := := 1", ":= 1"),  # `&` is itself in the DSL, `\\` one character
        ("msg := '\\u{e9}t\\u{e9}'; x := := 1", ":= 1"),  # \\u{…} escapes
    ],
)
def test_a_script_error_inside_a_dsl_value_is_located_exactly(tmp_path: Path, value: str, bad: str) -> None:
    line = f'  Script code="{value}"'
    raw_column = line.rindex(bad) + 1
    assert _script_error(tmp_path / "s.cbt", f"tree T {{\n{line}\n}}\n") == (2, raw_column)


def test_a_script_error_after_an_entity_in_xml_is_still_located_exactly(tmp_path: Path) -> None:
    line = '  <BehaviorTree ID="T"><Script code="msg := \'a&amp;b\'; x := := 1"/></BehaviorTree>'
    text = f'<root BTCPP_format="4">\n{line}\n</root>\n'
    assert _script_error(tmp_path / "s.xml", text) == (2, line.rindex(":= 1") + 1)


@pytest.mark.parametrize("schedule", ["weights {\n  default {\n}\n}\n", 'weights {\n  default { name = "d" }\n}\n'])
def test_a_default_rule_written_without_fields_survives_every_writer(schedule: str) -> None:
    doc, diagnostics = parse_cbt_string('root BTCPP_format="4"\ntree T {\n  A\n}\n' + schedule, "w.cbt")
    assert doc is not None and diagnostics == [] and doc.schedule is not None
    for write, parse in ((write_cbt, parse_cbt_string), (write_xml, parse_xml_string), (write_yaml, parse_yaml_string)):
        again, problems = parse(write(doc), "w.cbt")
        assert again is not None and problems == [] and ir_difference(doc, again) is None, write.__name__
