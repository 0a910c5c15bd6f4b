"""The XML writer: parse(write(parse(x))) == parse(x), spans aside, for every tree and corpus file."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from syntax_corpus import corpus_files

from costbt_dsl.diagnostics import has_errors
from costbt_dsl.frontends import parse_xml_file, parse_xml_string
from costbt_dsl.frontends.writers import write_xml
from costbt_dsl.frontends.writers.compare import ir_difference, ir_equal
from costbt_dsl.ir.document import Document

REPO = Path(__file__).resolve().parents[2]
TREES = sorted(str(p) for p in [*REPO.glob("trees/*.xml"), *REPO.glob("trees/paper/*.xml")])


def clean(path: str) -> Document:
    """The document of ``path``, which must parse without errors."""
    doc, diagnostics = parse_xml_file(path)
    assert doc is not None and not has_errors(diagnostics), diagnostics
    return doc


def reparse(doc: Document, path: str) -> Document:
    """``write_xml(doc)`` read again as if it were ``path`` (so includes resolve the same way)."""
    again, diagnostics = parse_xml_string(write_xml(doc), path=path, base_dir=os.path.dirname(path) or ".")
    assert again is not None, diagnostics
    assert not has_errors(diagnostics), diagnostics
    return again


def check_round_trip(path: str) -> None:
    doc = clean(path)
    again = reparse(doc, path)
    assert ir_difference(doc, again) is None
    # The writer is stable: writing the re-read document gives the same text.
    assert write_xml(again) == write_xml(doc)


@pytest.mark.parametrize("path", TREES, ids=os.path.basename)
def test_trees_round_trip(path: str) -> None:
    check_round_trip(path)


def test_corpus_round_trips() -> None:
    files = corpus_files()
    checked = 0
    for path in files:
        doc, diagnostics = parse_xml_file(path)
        if doc is None or has_errors(diagnostics):
            continue
        again = reparse(doc, path)
        assert ir_difference(doc, again) is None, path
        checked += 1
    assert checked >= 50, f"only {checked} corpus files parse without errors"


KEEPS = """<?xml version="1.0"?>
<root BTCPP_format="4" main_tree_to_execute="Main" xmlns:costbt="https://costbt.dev/xml/1">
  <!-- an include -->
  <!-- two comments -->
  <BehaviorTree ID="Main" _description="the main one">
    <!-- before the sequence -->
    <Sequence name="seq" z="1" a="2" m="&quot;x&quot; &amp; &lt;y&gt;" nl="a&#10;b&#9;c">
      <Action ID="Say" message="hi"/>
      <SubTree ID="Sub" name="call" _autoremap="true" key="{value}"/>
      <!-- after the last child -->
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Sub">
    <Control ID="Fallback"><AlwaysSuccess/></Control>
  </BehaviorTree>
  <!-- models -->
  <TreeNodesModel>
    <Action ID="Say" editable="true">
      <input_port name="message" type="std::string" default="hello">what to say</input_port>
      <output_port name="said"/>
      <inout_port name="both" description="  padded "/>
      <MetadataFields><Metadata color="red"/></MetadataFields>
    </Action>
    <SubTree ID="Sub"/>
  </TreeNodesModel>
  <costbt:Tasks>
    <costbt:Task weight="1.5" id="gear1" position="0.6;0.2;0.9" duration="12" mean_duration="robot:14;human:10"
                 horizontal="0.35" twist="true" agents="robot"/>
  </costbt:Tasks>
  <costbt:CostModel ergonomics="niosh" terms="H;R"/>
  <costbt:WeightSchedule>
    <costbt:Rule name="worker" when="human_present" eta="0.51" rho="0.49" xi="0.6"/>
    <costbt:Default rho="1"/>
  </costbt:WeightSchedule>
  <!-- the end -->
</root>
"""


def test_everything_the_ir_keeps_is_written(tmp_path: Path) -> None:
    doc, diagnostics = parse_xml_string(KEEPS, path=str(tmp_path / "k.xml"))
    assert doc is not None and not has_errors(diagnostics), diagnostics
    text = write_xml(doc)
    again, diagnostics = parse_xml_string(text, path=str(tmp_path / "k.xml"))
    assert again is not None and diagnostics == []
    assert ir_difference(doc, again) is None
    # Attribute order, syntax and comments as written.
    assert '<Sequence name="seq" z="1" a="2" m="&quot;x&quot; &amp; &lt;y&gt;" nl="a&#10;b&#9;c">' in text
    assert '<Action ID="Say" message="hi"/>' in text and '<Control ID="Fallback">' in text
    assert 'main_tree_to_execute="Main"' in text and 'xmlns:costbt="https://costbt.dev/xml/1"' in text
    assert "<!-- after the last child -->" in text and "<!-- the end -->" in text
    assert '<costbt:Task weight="1.5" id="gear1"' in text
    assert '<costbt:CostModel ergonomics="niosh" terms="H;R"/>' in text


def test_v3_file_stays_v3() -> None:
    v3 = '<root><BehaviorTree ID="T"><SequenceStar><SubTree ID="S" a="b"/></SequenceStar></BehaviorTree>'
    v3 += '<BehaviorTree ID="S"><AlwaysSuccess/></BehaviorTree></root>'
    doc, _ = parse_xml_string(v3)
    assert doc is not None
    text = write_xml(doc)
    assert "BTCPP_format" not in text and "<SequenceStar>" in text
    again, _ = parse_xml_string(text)
    assert ir_equal(doc, again)


def test_a_schedule_without_default() -> None:
    src = '<root BTCPP_format="4" xmlns:costbt="https://costbt.dev/xml/1"><BehaviorTree ID="T"><AlwaysSuccess/>'
    src += '</BehaviorTree><costbt:WeightSchedule><costbt:Rule when="a" eta="1"/></costbt:WeightSchedule></root>'
    doc, diagnostics = parse_xml_string(src)
    assert doc is not None and diagnostics == []
    text = write_xml(doc)
    assert "costbt:Default" not in text
    again, _ = parse_xml_string(text)
    assert ir_equal(doc, again)


def test_an_implicit_tree_id_stays_implicit() -> None:
    doc, diagnostics = parse_xml_string('<root BTCPP_format="4"><BehaviorTree><AlwaysSuccess/></BehaviorTree></root>')
    assert doc is not None and diagnostics == []
    text = write_xml(doc)
    assert "<BehaviorTree>" in text
    again, _ = parse_xml_string(text)
    assert ir_equal(doc, again) and again is not None and again.trees[0].id == "BehaviorTree_0"


def test_ir_difference_names_the_place() -> None:
    a, _ = parse_xml_string('<root BTCPP_format="4"><BehaviorTree ID="T"><A x="1"/></BehaviorTree></root>')
    b, _ = parse_xml_string('<root BTCPP_format="4"><BehaviorTree ID="T"><A x="2"/></BehaviorTree></root>')
    assert ir_difference(a, b) == ".trees[0].root.attributes[0].value: '1' != '2'"
    assert not ir_equal(a, b)
