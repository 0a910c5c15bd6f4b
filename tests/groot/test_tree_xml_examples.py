"""The tree XML and numbering against the reference examples of BT.CPP 4.10.0 (§1.3 and §1.4's nested one)."""

from __future__ import annotations

from pathlib import Path

from costbt_dsl.groot.tree_xml import GrootTree, groot_tree
from costbt_dsl.loader import load

EXAMPLE = """<root BTCPP_format="4" main_tree_to_execute="MainTree">
  <BehaviorTree ID="MainTree">
    <Sequence>
      <Script code="x:=1"/>
      <SubTree ID="Child" name="c1" val="{x}"/>
      <SubTree ID="Child"/>
      <AlwaysSuccess name="tail"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Child">
    <Fallback>
      <AlwaysFailure/>
      <AlwaysSuccess name="ok" _skipIf="false"/>
    </Fallback>
  </BehaviorTree>
</root>
"""

EXAMPLE_XML = """<root BTCPP_format="4">
    <BehaviorTree ID="MainTree" _fullpath="">
        <Sequence name="Sequence" _uid="1">
            <Script name="Script" _uid="2" code="x:=1"/>
            <SubTree ID="Child" _fullpath="c1" _uid="3" val="{x}"/>
            <SubTree ID="Child" _fullpath="Child::7" _uid="7"/>
            <AlwaysSuccess name="tail" _uid="11"/>
        </Sequence>
    </BehaviorTree>
    <BehaviorTree ID="Child" _fullpath="c1">
        <Fallback name="Fallback" _uid="4">
            <AlwaysFailure name="AlwaysFailure" _uid="5"/>
            <AlwaysSuccess name="ok" _uid="6" _skipIf="false"/>
        </Fallback>
    </BehaviorTree>
    <BehaviorTree ID="Child" _fullpath="Child::7">
        <Fallback name="Fallback" _uid="8">
            <AlwaysFailure name="AlwaysFailure" _uid="9"/>
            <AlwaysSuccess name="ok" _uid="10" _skipIf="false"/>
        </Fallback>
    </BehaviorTree>
    <TreeNodesModel/>
</root>
"""

NESTED = """<root BTCPP_format="4" main_tree_to_execute="MainTree">
  <BehaviorTree ID="MainTree">
    <Sequence>
      <SubTree ID="Child" name="Child"/>
      <AlwaysSuccess/>
      <SubTree ID="Outer" name="o"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Outer">
    <Sequence>
      <SubTree ID="Child"/>
      <SubTree ID="Child" name="named"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Child"><AlwaysSuccess/></BehaviorTree>
</root>
"""


def _made(tmp_path: Path, text: str) -> GrootTree:
    path = tmp_path / "t.xml"
    path.write_text(text, encoding="utf-8")
    loaded = load(str(path))
    assert loaded.ok and loaded.document is not None and loaded.main_tree is not None, loaded.diagnostics
    return groot_tree(loaded.document.tree_map(), loaded.main_tree, loaded.catalogue, builtin_models=False)


def test_the_subtree_example(tmp_path: Path) -> None:
    made = _made(tmp_path, EXAMPLE)
    assert made.xml == EXAMPLE_XML
    paths = {n.uid: n.full_path for n in made.nodes}
    assert [paths[u] for u in (1, 2, 3, 4, 6, 7, 9, 11)] == [
        "Sequence::1", "Script::2", "c1", "c1/Fallback::4", "c1/ok", "Child::7", "Child::7/AlwaysFailure::9", "tail",
    ]  # fmt: skip


def test_the_nested_example_and_the_name_equals_id_quirk(tmp_path: Path) -> None:
    made = _made(tmp_path, NESTED)
    assert [(s.id, s.path, s.uids) for s in made.subtrees] == [
        ("MainTree", "", [1, 2, 4, 5]),
        ("Child", "Child", [3]),
        ("Outer", "o", [6, 7, 9]),
        ("Child", "o/Child::7", [8]),
        ("Child", "o/named", [10]),
    ]
    subtree_node = made.by_uid()[2]
    assert subtree_node.full_path == "Child::2"  # the SubTree node; the instance it opens is "Child"
    assert subtree_node.path == "Child"  # costbt's trace path keeps the written name
    assert '<SubTree ID="Child" _fullpath="Child::2" _uid="2"/>' in made.xml
    assert '<BehaviorTree ID="Child" _fullpath="Child">' in made.xml


def test_escaping_and_condition_order(tmp_path: Path) -> None:
    made = _made(
        tmp_path,
        '<root BTCPP_format="4"><BehaviorTree ID="M">'
        '<Script name="a&amp;b" code="msg:=\'hi &lt;x&gt;\'" _post="y:=1" _onSuccess="z:=2" _skipIf="false"/>'
        "</BehaviorTree></root>",
    )
    assert (
        '<Script name="a&amp;b" _uid="1" code="msg:=&apos;hi &lt;x&gt;&apos;" _skipIf="false" _onSuccess="z:=2" '
        '_post="y:=1"/>' in made.xml
    )


def test_a_custom_models_ports_and_metadata(tmp_path: Path) -> None:
    path = tmp_path / "m.xml"
    path.write_text(
        '<root BTCPP_format="4" main_tree_to_execute="M"><BehaviorTree ID="M"><Grasp obj="{o}"/></BehaviorTree>'
        '<TreeNodesModel><Action ID="Grasp"><input_port name="obj" type="std::string">what to grasp</input_port>'
        '<MetadataFields><Metadata category="arm"/></MetadataFields></Action></TreeNodesModel></root>',
        encoding="utf-8",
    )
    loaded = load(str(path))
    assert loaded.ok and loaded.document is not None and loaded.main_tree is not None, loaded.diagnostics
    xml = groot_tree(loaded.document.tree_map(), loaded.main_tree, loaded.catalogue).xml
    assert '<Grasp name="Grasp" _uid="1" obj="{o}"/>' in xml
    assert (
        '        <Action ID="Grasp">\n'
        '            <input_port name="obj" type="std::string">what to grasp</input_port>\n'
        "            <MetadataFields>\n"
        '                <Metadata category="arm"/>\n'
        "            </MetadataFields>\n"
        "        </Action>\n"
    ) in xml
