"""The ``.btlog`` writer's bytes against the annotated 380-byte example of BT.CPP 4.10.0's FileLogger2.

The tree is ``ReactiveSequence`` (uid 1) with ``AlwaysSuccess name="check"`` (2) and ``Sleep
name="wait" msec="5000"`` (3); ``t0`` is 1 700 000 000 000 000 µs; the four records are +361 µs uid 1
RUNNING, +392 uid 2 SUCCESS, +402 uid 3 RUNNING, +416 uid 2 IDLE. The XML is the variant without
built-in models (313 bytes). The expected bytes below are the example's, typed from its dump.
"""

from __future__ import annotations

import io
from pathlib import Path

from btlog_reader import read_log

from costbt_dsl.groot.btlog import BtlogWriter, encode_header, encode_record
from costbt_dsl.groot.tree_xml import groot_tree
from costbt_dsl.loader import load

SOURCE = """<root BTCPP_format="4" main_tree_to_execute="MainTree">
  <BehaviorTree ID="MainTree">
    <ReactiveSequence>
      <AlwaysSuccess name="check"/>
      <Sleep name="wait" msec="5000"/>
    </ReactiveSequence>
  </BehaviorTree>
</root>
"""

EXPECTED_XML = (
    '<root BTCPP_format="4">\n'
    '    <BehaviorTree ID="MainTree" _fullpath="">\n'
    '        <ReactiveSequence name="ReactiveSequence" _uid="1">\n'
    '            <AlwaysSuccess name="check" _uid="2"/>\n'
    '            <Sleep name="wait" _uid="3" msec="5000"/>\n'
    "        </ReactiveSequence>\n"
    "    </BehaviorTree>\n"
    "    <TreeNodesModel/>\n"
    "</root>\n"
)

#: Offsets 0x000–0x01F and 0x140–0x17B of the example's dump.
DUMP_HEAD = bytes.fromhex(
    "4254 4350 5034 2d46 696c 654c 6f67 6765 7232 0139 0100 003c 726f 6f74 2042 5443".replace(" ", "")
)
DUMP_TAIL = bytes.fromhex(
    (
        "4d6f 6465 6c2f 3e0a 3c2f 726f 6f74 3e0a"
        "0040 1e18 240a 0600 6901 0000 0000 0100"
        "0188 0100 0000 0002 0002 9201 0000 0000"
        "0300 01a0 0100 0000 0002 0000"
    ).replace(" ", "")
)
T0 = 1_700_000_000_000_000
RECORDS = [(361, 1, 1), (392, 2, 2), (402, 3, 1), (416, 2, 0)]


def _xml(tmp_path: Path, builtin_models: bool = False) -> str:
    path = tmp_path / "example.xml"
    path.write_text(SOURCE, encoding="utf-8")
    loaded = load(str(path))
    assert loaded.ok and loaded.document is not None and loaded.main_tree is not None, loaded.diagnostics
    return groot_tree(loaded.document.tree_map(), loaded.main_tree, loaded.catalogue, builtin_models=builtin_models).xml


def test_xml_is_the_examples(tmp_path: Path) -> None:
    xml = _xml(tmp_path)
    assert xml == EXPECTED_XML
    assert len(xml.encode("utf-8")) == 313


def test_file_bytes_are_the_examples(tmp_path: Path) -> None:
    sink = io.BytesIO()
    writer = BtlogWriter(sink, _xml(tmp_path), wall_us=lambda: T0)
    writer.begin(0.0)
    for dt, uid, status in RECORDS:
        writer.record(dt, uid, status)
    writer.on_end(1, 1)
    data = sink.getvalue()
    assert len(data) == 380 == 23 + 313 + 8 + 4 * 9
    assert data[:0x20] == DUMP_HEAD
    assert data[0x140:] == DUMP_TAIL
    assert data == encode_header(EXPECTED_XML, T0) + b"".join(encode_record(*r) for r in RECORDS)
    log = read_log(data)
    assert (log.xml, log.t0, log.records, log.trailing) == (EXPECTED_XML, T0, RECORDS, 0)


def test_record_encoding() -> None:
    assert encode_record(361, 1, 1).hex() == "690100000000010001"
    assert encode_record(-5, 2, 0) == encode_record(0, 2, 0)  # a clock that went back is clamped, never wrapped
    assert encode_record(1 << 60, 3, 2)[:6] == b"\xff" * 6


def test_models_are_listed_sorted_with_ports(tmp_path: Path) -> None:
    xml = _xml(tmp_path, builtin_models=True)
    import xml.etree.ElementTree as ET

    models = ET.fromstring(xml).find("TreeNodesModel")
    assert models is not None
    ids = [m.attrib["ID"] for m in models]
    assert ids == sorted(ids)
    for builtin in ("AlwaysFailure", "Sequence", "Sleep", "SubTree", "ReactiveSequence", "Script"):
        assert builtin in ids
    assert "SequenceCosts" in ids  # costbt's own types, so Groot2 knows their kind
    sleep = next(m for m in models if m.attrib["ID"] == "Sleep")
    assert sleep.tag == "Action"
    assert [p.attrib["name"] for p in sleep] == ["msec"]
    assert xml.endswith("    </TreeNodesModel>\n</root>\n")
