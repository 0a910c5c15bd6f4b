"""One table of broken inputs: each case asserts the exact code and line:col of what costbt reports.

The last tests check the table itself: every code of ``costbt_dsl.diagnostic_codes.CODES`` is emitted by
at least one case, every emitted code is listed there, and each code always has the severity its
summary announces.
"""

from __future__ import annotations

import sys
import textwrap
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from costbt_dsl.diagnostic_codes import CODES
from costbt_dsl.diagnostics import Diagnostic, Severity, SourceSpan
from costbt_dsl.frontends import parse_xml_string
from costbt_dsl.frontends.writers import write_xml
from costbt_dsl.ir.catalogue import Catalogue
from costbt_dsl.ir.document import Document, Node, TreeDef
from costbt_dsl.loader import load
from costbt_dsl.validate import validate


def v4(body: str, root: str = '<root BTCPP_format="4">') -> str:
    """A document: line 1 is ``root``, the dedented body starts on line 2."""
    return root + "\n" + textwrap.dedent(body).strip("\n") + "\n</root>\n"


def v3(body: str) -> str:
    """A v3 document (no BTCPP_format)."""
    return v4(body, root="<root>")


def tree(body: str, tree_id: str = "T") -> str:
    """A one-tree v4 document: line 2 is ``<BehaviorTree>``, the body starts on line 3."""
    inner = textwrap.indent(textwrap.dedent(body).strip("\n"), "  ")
    return v4(f'<BehaviorTree ID="{tree_id}">\n{inner}\n</BehaviorTree>')


def _deep_document() -> Document:
    span = SourceSpan("<ir>", 1, 1)
    node = Node("AlwaysSuccess", None, (), (), SourceSpan("<ir>", 300, 1))
    for depth in range(299, 0, -1):
        node = Node("Inverter", None, (), (node,), SourceSpan("<ir>", depth, 1))
    return Document("<ir>", "4", None, (TreeDef("Deep", node, span),), (), (), span)


def _subtree_chain(n: int) -> str:
    trees = [f'<BehaviorTree ID="T{i}"><SubTree ID="T{i + 1}"/></BehaviorTree>' for i in range(n)]
    trees.append(f'<BehaviorTree ID="T{n}"><AlwaysSuccess/></BehaviorTree>')
    return v4("\n".join(trees), root='<root BTCPP_format="4" main_tree_to_execute="T0">')


def _subtree_fan(levels: int) -> str:
    """``levels`` trees, each but the last calling the next four times: 4^(levels-1) leaf instances."""
    trees = []
    for i in range(levels - 1):
        calls = "".join(f'<SubTree ID="T{i + 1}" name="c{j}"/>' for j in range(4))
        trees.append(f'<BehaviorTree ID="T{i}"><Sequence>{calls}</Sequence></BehaviorTree>')
    trees.append(f'<BehaviorTree ID="T{levels - 1}"><AlwaysSuccess/></BehaviorTree>')
    return v4("\n".join(trees), root='<root BTCPP_format="4" main_tree_to_execute="T0">')


def _explode(monkeypatch: pytest.MonkeyPatch) -> None:
    def boom(self: object) -> None:
        raise RuntimeError("boom")

    monkeypatch.setattr("costbt_dsl.frontends._xmlbuild.DocumentBuilder.build", boom)


def _tiny_limit(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr("costbt_dsl.frontends._xmlsafe.MAX_INPUT_BYTES", 64)


BILLION_LAUGHS = """<?xml version="1.0"?>
<!DOCTYPE lolz [
  <!ENTITY lol "lol">
  <!ENTITY lol2 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">
  <!ENTITY lol3 "&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;">
]>
<root BTCPP_format="4"><BehaviorTree ID="T"><Script code="&lol3;"/></BehaviorTree></root>
"""


def _no_type_checks(monkeypatch: pytest.MonkeyPatch) -> None:
    """The ros2 backend's type checks off: its ROS2xx codes are its own (tests/ros2), not this table's."""
    monkeypatch.setitem(sys.modules, "costbt_backends.ros2.declared", None)


def ros_document(leaves: str) -> str:
    """A document whose line 4 starts ``leaves`` inside ``<costbt:RosNodes>`` (an unclosed leaf is closed)."""
    body = leaves
    if "><costbt:" in leaves:  # the leaf has a port element: close the leaf
        tag = leaves.split()[0][1:]
        body = f"{leaves}</{tag}>"
    return (
        '<root BTCPP_format="4" xmlns:costbt="https://costbt.dev/xml/1">\n'
        '<BehaviorTree ID="T"><AlwaysSuccess/></BehaviorTree>\n'
        "<costbt:RosNodes>\n"
        f"{body}\n"
        "</costbt:RosNodes>\n"
        "</root>\n"
    )


@dataclass
class Case:
    """One input and the (code, line, column[, file]) diagnostics it must produce."""

    id: str
    files: dict[str, str | bytes]
    expect: list[tuple[str, int, int] | tuple[str, int, int, str]]
    main: str = "main.xml"
    allow_unknown: bool = False
    document: Callable[[], Document] | None = None
    setup: Callable[[pytest.MonkeyPatch], None] | None = None
    extra: dict[str, str] = field(default_factory=dict)


CASES: list[Case] = [
    # ------------------------------------------------------------------ reading
    Case("missing-file", {}, [("SRC001", 1, 1)], main="nope.xml"),
    Case("unknown-file-type", {"t.txt": "hello\n"}, [("SRC002", 1, 1)], main="t.txt"),
    Case("unclosed-tag", {"main.xml": tree("<Sequence>\n  <AlwaysSuccess/>")}, [("XML001", 5, 16)]),
    Case("premature-end", {"main.xml": '<root BTCPP_format="4">\n  <BehaviorTree ID="T">\n'}, [("XML001", 3, 1)]),
    Case("mismatch-after-utf8", {"main.xml": tree('<Sequence name="Größe"></Sequenz>')}, [("XML001", 3, 36)]),
    Case("garbage", {"main.xml": "hello <root/>"}, [("XML001", 1, 1)]),
    Case("undefined-entity", {"main.xml": tree('<Script code="&foo;"/>')}, [("XML001", 3, 22)]),
    Case("invalid-utf8", {"main.xml": b'<root BTCPP_format="4">\n  <!-- caf\xe9 -->\n</root>\n'}, [("XML002", 2, 11)]),
    Case("utf16", {"main.xml": "<root/>".encode("utf-16")}, [("XML002", 1, 1)]),
    Case("empty-file", {"main.xml": ""}, [("XML003", 1, 1)]),
    Case("blank-file", {"main.xml": "  \n\n"}, [("XML003", 1, 1)]),
    Case("too-large", {"main.xml": tree("<AlwaysSuccess/>" * 10)}, [("XML004", 1, 1)], setup=_tiny_limit),
    Case("billion-laughs", {"main.xml": BILLION_LAUGHS}, [("XML005", 2, 1)]),
    Case(
        "external-entity",
        {"main.xml": '<!DOCTYPE r [<!ENTITY x SYSTEM "file:///etc/passwd">]>\n<root>&x;</root>\n'},
        [("XML005", 1, 1)],
    ),
    Case("not-root", {"main.xml": '<BehaviorTree ID="T"><AlwaysSuccess/></BehaviorTree>\n'}, [("XML006", 1, 1)]),
    Case(
        "v3-no-format",
        {"main.xml": v3('<BehaviorTree ID="T">\n  <AlwaysSuccess/>\n</BehaviorTree>')},
        [("XML007", 1, 1)],
    ),
    Case(
        "format-3",
        {"main.xml": v4('<BehaviorTree ID="T"><AlwaysSuccess/></BehaviorTree>', root='<root BTCPP_format="3">')},
        [("XML008", 1, 7)],
    ),
    Case(
        "two-models",
        {"main.xml": tree("<AlwaysSuccess/>").replace("</root>", "  <TreeNodesModel/>\n  <TreeNodesModel/>\n</root>")},
        [("XML009", 6, 3)],
    ),
    Case(
        "unknown-root-child",
        {"main.xml": v4('<Foo/>\n<BehaviorTree ID="T"><AlwaysSuccess/></BehaviorTree>')},
        [("XML010", 2, 1)],
    ),
    Case("stray-text", {"main.xml": tree("<Sequence>hello<AlwaysSuccess/></Sequence>")}, [("XML011", 3, 3)]),
    # ------------------------------------------------------------------ includes
    Case(
        "include-no-path",
        {"main.xml": v4('<include/>\n<BehaviorTree ID="T"><AlwaysSuccess/></BehaviorTree>')},
        [("XML020", 2, 1)],
    ),
    Case(
        "include-missing",
        {"main.xml": v4('  <include path="nope.xml"/>\n<BehaviorTree ID="T"><AlwaysSuccess/></BehaviorTree>')},
        [("XML021", 2, 12)],
    ),
    Case(
        "include-cycle",
        {
            "main.xml": v4('<include path="b.xml"/>\n<BehaviorTree ID="T"><AlwaysSuccess/></BehaviorTree>'),
            "b.xml": v4('<include path="main.xml"/>\n<BehaviorTree ID="B"><AlwaysSuccess/></BehaviorTree>'),
        },
        [("XML022", 2, 10, "b.xml")],
    ),
    Case(
        "include-ros-pkg",
        {
            "main.xml": v4(
                '<include ros_pkg="my_pkg" path="t.xml"/>\n<BehaviorTree ID="T"><AlwaysSuccess/></BehaviorTree>'
            )
        },
        [("XML023", 2, 10)],
    ),
    Case(
        "include-ros-pkg-absolute",
        {
            "main.xml": v4(
                '<include path="@ABS@/b.xml" ros_pkg="p"/>\n<BehaviorTree ID="T"><AlwaysSuccess/></BehaviorTree>'
            ),
            "b.xml": v4('<BehaviorTree ID="B"><AlwaysSuccess/></BehaviorTree>'),
        },
        [("XML024", 2, -1)],
    ),
    # ------------------------------------------------------------------ elements
    Case(
        "tree-without-id",
        {"main.xml": v4("<BehaviorTree>\n  <AlwaysSuccess/>\n</BehaviorTree>\n<TreeNodesModel/>")},
        [("XML030", 2, 1)],
    ),
    Case("tree-two-children", {"main.xml": tree("<AlwaysSuccess/>\n<AlwaysFailure/>")}, [("XML031", 2, 1)]),
    Case("tree-empty", {"main.xml": v4('<BehaviorTree ID="T">\n</BehaviorTree>')}, [("XML031", 2, 1)]),
    Case("explicit-without-id", {"main.xml": tree('<Action name="x"/>')}, [("XML032", 3, 3)]),
    Case("compact-with-id", {"main.xml": tree('<AlwaysSuccess ID="AlwaysSuccess"/>')}, [("XML033", 3, 18)]),
    Case(
        "model-without-id",
        {
            "main.xml": tree("<AlwaysSuccess/>").replace(
                "</root>", "  <TreeNodesModel>\n    <Action/>\n  </TreeNodesModel>\n</root>"
            )
        },
        [("XML040", 6, 5)],
    ),
    Case(
        "model-unknown-element",
        {
            "main.xml": tree("<AlwaysSuccess/>").replace(
                "</root>", "  <TreeNodesModel>\n    <Widget/>\n  </TreeNodesModel>\n</root>"
            )
        },
        [("XML041", 6, 5)],
    ),
    Case(
        "model-port-without-name",
        {
            "main.xml": tree("<AlwaysSuccess/>").replace(
                "</root>",
                (
                    '  <TreeNodesModel>\n    <Action ID="A">\n      <input_port type="int"/>\n    </Action>\n'
                    "  </TreeNodesModel>\n</root>"
                ),
            )
        },
        [("XML042", 7, 7)],
    ),
    Case(
        "v3-sequence-star",
        {
            "main.xml": v3(
                '<BehaviorTree ID="T">\n  <SequenceStar>\n    <AlwaysSuccess/>\n  </SequenceStar>\n</BehaviorTree>'
            )
        },
        [("XML007", 1, 1), ("XML050", 3, 3)],
    ),
    Case(
        "v3-shared-blackboard",
        {
            "main.xml": v3(
                '<BehaviorTree ID="T">\n  <SubTree ID="S" __shared_blackboard="true"/>\n</BehaviorTree>\n'
                '<BehaviorTree ID="S"><AlwaysSuccess/></BehaviorTree>'
            )
        },
        [("XML051", 3, 19), ("BT125", 1, 1)],
    ),
    Case(
        "v3-raw-remapping",
        {
            "main.xml": v3(
                '<BehaviorTree ID="T">\n  <SubTree ID="S" goal="target"/>\n</BehaviorTree>\n'
                '<BehaviorTree ID="S"><AlwaysSuccess/></BehaviorTree>'
            )
        },
        [("XML052", 3, 3)],
    ),
    # ------------------------------------------------------------------ structure
    Case(
        "leaf-with-child",
        {"main.xml": tree("<AlwaysSuccess>\n  <AlwaysFailure/>\n</AlwaysSuccess>")},
        [("BT101", 3, 3)],
    ),
    Case("decorator-without-child", {"main.xml": tree("<Inverter/>")}, [("BT101", 3, 3)]),
    Case(
        "decorator-two-children",
        {"main.xml": tree("<Inverter><AlwaysSuccess/><AlwaysFailure/></Inverter>")},
        [("BT101", 3, 3)],
    ),
    Case("control-without-child", {"main.xml": tree("<Sequence/>")}, [("BT101", 3, 3)]),
    Case("trycatch-one-child", {"main.xml": tree("<TryCatch><AlwaysSuccess/></TryCatch>")}, [("BT101", 3, 3)]),
    Case(
        "subtree-with-child",
        {
            "main.xml": v4(
                (
                    '<BehaviorTree ID="T">\n  <SubTree ID="S"><AlwaysSuccess/></SubTree>\n</BehaviorTree>\n'
                    '<BehaviorTree ID="S"><AlwaysSuccess/></BehaviorTree>'
                ),
                root='<root BTCPP_format="4" main_tree_to_execute="T">',
            )
        },
        [("BT101", 3, 3)],
    ),
    Case("if-then-else-one-child", {"main.xml": tree("<IfThenElse><AlwaysSuccess/></IfThenElse>")}, [("BT102", 3, 3)]),
    Case(
        "switch2-two-children",
        {"main.xml": tree('<Switch2 variable="{v}" case_1="a" case_2="b"><AlwaysSuccess/><AlwaysFailure/></Switch2>')},
        [("BT102", 3, 3)],
    ),
    Case("unknown-node", {"main.xml": tree("<Sequense>\n  <AlwaysSuccess/>\n</Sequense>")}, [("BT103", 3, 3)]),
    Case(
        "removed-v3-node",
        {"main.xml": tree('<BlackboardCheckInt value_A="1" value_B="1"><AlwaysSuccess/></BlackboardCheckInt>')},
        [("BT103", 3, 3)],
    ),
    Case("v3-name-in-v4", {"main.xml": tree("<SequenceStar><AlwaysSuccess/></SequenceStar>")}, [("BT103", 3, 3)]),
    Case(
        "allow-unknown",
        {"main.xml": tree('<Sequence>\n  <MoveBase goal="{g}"/>\n</Sequence>')},
        [("BT104", 4, 5)],
        allow_unknown=True,
    ),
    Case(
        "tree-id-as-element",
        {
            "main.xml": v4(
                (
                    '<BehaviorTree ID="T">\n  <Sub/>\n</BehaviorTree>\n'
                    '<BehaviorTree ID="Sub"><AlwaysSuccess/></BehaviorTree>'
                ),
                root='<root BTCPP_format="4" main_tree_to_execute="T">',
            )
        },
        [("BT105", 3, 3)],
    ),
    Case(
        "explicit-under-reactive-sequence",
        {"main.xml": tree('<ReactiveSequence>\n  <Action ID="AlwaysSuccess"/>\n</ReactiveSequence>')},
        [("BT106", 4, 5)],
    ),
    Case(
        "two-async-under-reactive",
        {
            "main.xml": tree(
                "<ReactiveSequence>\n  <AsyncSequence><AlwaysSuccess/></AsyncSequence>\n"
                "  <AsyncSequence><AlwaysSuccess/></AsyncSequence>\n</ReactiveSequence>"
            )
        },
        [("BT107", 3, 3)],
    ),
    Case("nesting-too-deep", {}, [("BT108", 257, 1)], document=_deep_document),
    Case("invalid-type-name", {"main.xml": tree("<my.node/>")}, [("BT109", 3, 3)], allow_unknown=True),
    # ------------------------------------------------------------------ trees
    Case(
        "duplicate-tree",
        {
            "main.xml": v4(
                (
                    '<BehaviorTree ID="T"><AlwaysSuccess/></BehaviorTree>\n'
                    '<BehaviorTree ID="T"><AlwaysFailure/></BehaviorTree>'
                ),
                root='<root BTCPP_format="4" main_tree_to_execute="T">',
            )
        },
        [("BT120", 3, 1)],
    ),
    Case("invalid-tree-id", {"main.xml": tree("<AlwaysSuccess/>", tree_id="a/b")}, [("BT121", 2, 1)]),
    Case("reserved-tree-id", {"main.xml": tree("<AlwaysSuccess/>", tree_id="Root")}, [("BT121", 2, 1)]),
    Case("tree-id-with-spaces", {"main.xml": tree("<AlwaysSuccess/>", tree_id="Pick and Place")}, [("BT122", 2, 1)]),
    Case("tree-id-is-node-type", {"main.xml": tree("<AlwaysSuccess/>", tree_id="Sequence")}, [("BT123", 2, 1)]),
    Case(
        "main-tree-unknown",
        {
            "main.xml": v4(
                '<BehaviorTree ID="Main"><AlwaysSuccess/></BehaviorTree>',
                root='<root BTCPP_format="4" main_tree_to_execute="Mian">',
            )
        },
        [("BT124", 1, 24)],
    ),
    Case(
        "main-tree-ambiguous",
        {
            "main.xml": v4(
                '<BehaviorTree ID="A"><AlwaysSuccess/></BehaviorTree>\n'
                '<BehaviorTree ID="B"><AlwaysSuccess/></BehaviorTree>'
            )
        },
        [("BT125", 1, 1)],
    ),
    # ------------------------------------------------------------------ ports
    Case(
        "unknown-port",
        {"main.xml": tree('<Repeat num_cycle="3">\n  <AlwaysSuccess/>\n</Repeat>')},
        [("PORT201", 3, 11)],
    ),
    Case("missing-required-port", {"main.xml": tree("<Repeat>\n  <AlwaysSuccess/>\n</Repeat>")}, [("PORT202", 3, 3)]),
    Case(
        "unconvertible-int",
        {"main.xml": tree('<Repeat num_cycles="abc">\n  <AlwaysSuccess/>\n</Repeat>')},
        [("PORT203", 3, 11)],
    ),
    Case(
        "unconvertible-bool",
        {"main.xml": tree('<RunOnce then_skip="yes">\n  <AlwaysSuccess/>\n</RunOnce>')},
        [("PORT203", 3, 12)],
    ),
    Case(
        "unconvertible-status",
        {"main.xml": tree('<Precondition if="true" else="OK">\n  <AlwaysSuccess/>\n</Precondition>')},
        [("PORT203", 3, 27)],
    ),
    Case("spaced-reference-typed", {"main.xml": tree('<Sleep msec=" {t}"/>')}, [("PORT203", 3, 10)]),
    Case("negative-unsigned", {"main.xml": tree('<Sleep msec="-5"/>')}, [("PORT203", 3, 10)]),
    Case(
        "reference-inner-spaces",
        {"main.xml": tree('<SetBlackboard output_key="k" value="{ key }"/>')},
        [("PORT204", 3, 33)],
    ),
    Case("empty-reference", {"main.xml": tree('<SetBlackboard output_key="k" value="{}"/>')}, [("PORT204", 3, 33)]),
    Case(
        "unbalanced-reference", {"main.xml": tree('<SetBlackboard output_key="k" value="{key"/>')}, [("PORT204", 3, 33)]
    ),
    Case(
        "root-key-without-braces",
        {"main.xml": tree('<SetBlackboard output_key="k" value="@key"/>')},
        [("PORT205", 3, 33)],
    ),
    Case(
        "type-conflict",
        {
            "main.xml": tree(
                '<Sequence>\n  <Sleep msec="{n}"/>\n  <Repeat num_cycles="{n}"><AlwaysSuccess/></Repeat>\n</Sequence>'
            )
        },
        [("PORT206", 5, 13)],
    ),
    Case("invalid-attribute-name", {"main.xml": tree('<AlwaysSuccess my.attr="1"/>')}, [("PORT207", 3, 18)]),
    Case(
        "autoremap-outside-subtree",
        {"main.xml": tree('<Sequence _autoremap="true">\n  <AlwaysSuccess/>\n</Sequence>')},
        [("PORT208", 3, 13)],
    ),
    Case(
        "subtree-model-bad-port",
        {
            "main.xml": tree("<AlwaysSuccess/>").replace(
                "</root>",
                (
                    '  <TreeNodesModel>\n    <SubTree ID="S">\n      <input_port name="a.b"/>\n    </SubTree>\n'
                    "  </TreeNodesModel>\n</root>"
                ),
            )
        },
        [("PORT209", 7, 7)],
    ),
    Case(
        "node-model-bad-port",
        {
            "main.xml": tree("<AlwaysSuccess/>").replace(
                "</root>",
                (
                    '  <TreeNodesModel>\n    <Action ID="A">\n      <input_port name="bad name"/>\n    </Action>\n'
                    "  </TreeNodesModel>\n</root>"
                ),
            )
        },
        [("PORT210", 7, 7)],
    ),
    # ------------------------------------------------------------------ subtrees
    Case(
        "undefined-subtree",
        {
            "main.xml": v4(
                (
                    '<BehaviorTree ID="Main">\n  <SubTree ID="DoorClosd"/>\n</BehaviorTree>\n'
                    '<BehaviorTree ID="DoorClosed"><AlwaysSuccess/></BehaviorTree>'
                ),
                root='<root BTCPP_format="4" main_tree_to_execute="Main">',
            )
        },
        [("SUB301", 3, 3)],
    ),
    Case(
        "recursive-subtree",
        {
            "main.xml": v4(
                (
                    '<BehaviorTree ID="A">\n  <SubTree ID="B"/>\n</BehaviorTree>\n<BehaviorTree ID="B">\n'
                    '  <SubTree ID="A"/>\n</BehaviorTree>'
                ),
                root='<root BTCPP_format="4" main_tree_to_execute="A">',
            )
        },
        [("SUB302", 6, 3)],
    ),
    Case("self-recursive-subtree", {"main.xml": tree('<SubTree ID="T"/>')}, [("SUB302", 3, 3)]),
    Case("subtree-chain-too-deep", {"main.xml": _subtree_chain(257)}, [("SUB303", 2, 1)]),
    # 31 trees calling the next 4 times: T22 (174,761 instances) is the innermost past 100,000; its 3rd call crosses.
    Case("subtree-fan-too-many-instances", {"main.xml": _subtree_fan(31)}, [("SUB309", 24, 92)]),
    Case(
        "bad-remapping-name",
        {
            "main.xml": v4(
                (
                    '<BehaviorTree ID="T">\n  <SubTree ID="S" a.b="{x}"/>\n</BehaviorTree>\n'
                    '<BehaviorTree ID="S"><AlwaysSuccess/></BehaviorTree>'
                ),
                root='<root BTCPP_format="4" main_tree_to_execute="T">',
            )
        },
        [("SUB304", 3, 19)],
    ),
    Case(
        "autoremap-not-bool",
        {
            "main.xml": v4(
                (
                    '<BehaviorTree ID="T">\n  <SubTree ID="S" _autoremap="maybe"/>\n</BehaviorTree>\n'
                    '<BehaviorTree ID="S"><AlwaysSuccess/></BehaviorTree>'
                ),
                root='<root BTCPP_format="4" main_tree_to_execute="T">',
            )
        },
        [("SUB305", 3, 19)],
    ),
    Case(
        "mandatory-model-port",
        {
            "main.xml": v4(
                '<BehaviorTree ID="T">\n  <SubTree ID="S" target="{goal}"/>\n</BehaviorTree>\n'
                '<BehaviorTree ID="S"><AlwaysSuccess/></BehaviorTree>\n'
                '<TreeNodesModel>\n  <SubTree ID="S">\n    <input_port name="target"/>\n'
                '    <output_port name="result"/>\n  </SubTree>\n</TreeNodesModel>',
                root='<root BTCPP_format="4" main_tree_to_execute="T">',
            )
        },
        [("SUB306", 3, 3)],
    ),
    Case(
        "duplicate-subtree-path",
        {
            "main.xml": v4(
                (
                    '<BehaviorTree ID="T">\n  <Sequence>\n    <SubTree ID="S" name="x"/>\n'
                    '    <SubTree ID="S" name="x"/>\n  </Sequence>\n</BehaviorTree>\n'
                    '<BehaviorTree ID="S"><AlwaysSuccess/></BehaviorTree>'
                ),
                root='<root BTCPP_format="4" main_tree_to_execute="T">',
            )
        },
        [("SUB307", 5, 5)],
    ),
    Case("subtree-names-node-type", {"main.xml": tree('<SubTree ID="Sequence"/>')}, [("SUB308", 3, 3)]),
    # ------------------------------------------------------------------ scripts
    Case("script-syntax", {"main.xml": tree('<AlwaysSuccess _skipIf="1 &lt; * 2"/>')}, [("SCR401", 3, 34)]),
    Case("script-node-syntax", {"main.xml": tree('<Script code="a :=\n   * 2"/>')}, [("SCR401", 4, 6)]),
    Case("script-missing", {"main.xml": tree("<Script/>")}, [("SCR402", 3, 3)]),
    Case("script-empty", {"main.xml": tree('<Script code=""/>')}, [("SCR403", 3, 11)]),
    Case(
        "script-too-long",
        {"main.xml": tree('<Script code="' + "; ".join(f"x := {i}" for i in range(20_000)) + '"/>')},
        [("SCR404", 3, 17)],
    ),
    Case("precondition-empty", {"main.xml": tree('<AlwaysSuccess _while="  "/>')}, [("SCR403", 3, 18)]),
    # ------------------------------------------------------------------ cost-ordered nodes
    Case(
        "cost-tasks-count",
        {"main.xml": tree('<SequenceCosts tasks="a;b">\n  <AlwaysSuccess/>\n</SequenceCosts>')},
        [("COST041", 3, 18)],
    ),
    Case(
        "cost-unknown-task",
        {
            "main.xml": '<root BTCPP_format="4" xmlns:costbt="https://costbt.dev/xml/1">\n'
            '<BehaviorTree ID="T">\n'
            '  <SequenceCosts tasks="a;bb"><AlwaysSuccess/><AlwaysSuccess/></SequenceCosts>\n'
            "</BehaviorTree>\n"
            '<costbt:Tasks><costbt:Task id="a" position="0;0;0" weight="1" duration="1"/>'
            '<costbt:Task id="b" position="0;0;0" weight="1" duration="1"/></costbt:Tasks>\n'
            "</root>\n"
        },
        [("COST040", 3, 18)],
    ),
    Case(
        "costbt-elements-lost",
        {"main.xml": write_xml(parse_xml_string(tree('<SequenceCosts tasks="a"><AlwaysSuccess/></SequenceCosts>'))[0])},
        [("XML053", 4, 5)],
    ),
    # ------------------------------------------------------------------ declared ROS leaves
    *[
        Case(f"ros-{code.lower()}", {"main.xml": ros_document(leaf)}, [(code, 4, column)], setup=_no_type_checks)
        for code, leaf, column in [
            ("ROS401", '<costbt:Client ID="N" action_name="a" type="p/action/A"/>', 1),
            ("ROS402", '<costbt:Action ID="Root" action_name="a" type="p/action/A"/>', 16),
            ("ROS404", '<costbt:Action ID="Sequence" action_name="a" type="p/action/A"/>', 16),
            ("ROS405", '<costbt:Action ID="N" action_name="a//b" type="p/action/A"/>', 23),
            ("ROS406", '<costbt:Action ID="N" action_name="a" type="p/srv/A"/>', 39),
            ("ROS407", '<costbt:Action ID="N" action_name="a" type="p/action/A" timeout="1"/>', 57),
            ("ROS408", '<costbt:Action ID="N" action_name="a" type="p/action/A" result_timeout="-1"/>', 57),
            (
                "ROS409",
                '<costbt:Action ID="N" action_name="a" type="p/action/A"><costbt:Input port="a b" field="x"/>',
                71,
            ),
            (
                "ROS410",
                '<costbt:Action ID="N" action_name="a" type="p/action/A"><costbt:Input port="action_name" field="x"/>',
                71,
            ),
            (
                "ROS411",
                '<costbt:Service ID="N" service_name="a" type="p/srv/A"><costbt:Feedback port="f" field="x"/>',
                56,
            ),
            (
                "ROS412",
                '<costbt:Action ID="N" action_name="a" type="p/action/A"><costbt:Input port="p" field="x..y"/>',
                80,
            ),
        ]
    ],
    Case(
        "ros-declared-twice",
        {
            "main.xml": ros_document(
                '<costbt:Action ID="N" action_name="a" type="p/A"/>\n<costbt:Action ID="N" action_name="b" type="p/A"/>'
            )
        },
        [("ROS403", 5, 16)],
        setup=_no_type_checks,
    ),
    # ------------------------------------------------------------------ internal
    Case("internal-error", {"main.xml": tree("<AlwaysSuccess/>")}, [("INT001", 1, 1)], setup=_explode),
]


def run_case(case: Case, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> list[Diagnostic]:
    """Write the case's files, load the main one, return every diagnostic."""
    if case.setup is not None:
        case.setup(monkeypatch)
    if case.document is not None:
        return validate(case.document(), Catalogue.builtin(), case.allow_unknown)
    for name, content in case.files.items():
        if isinstance(content, str):
            content = content.replace("@ABS@", str(tmp_path))
            (tmp_path / name).write_text(content, encoding="utf-8")
        else:
            (tmp_path / name).write_bytes(content)
    return load(str(tmp_path / case.main), allow_unknown=case.allow_unknown).diagnostics


def _located(d: Diagnostic, expected: tuple[str, int, int] | tuple[str, int, int, str]) -> bool:
    code, line, column = expected[0], expected[1], expected[2]
    if d.code != code or d.span.line != line or (column >= 0 and d.span.column != column):
        return False
    return len(expected) < 4 or Path(d.span.path).name == expected[3]  # type: ignore[misc]


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_case(case: Case, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    diagnostics = run_case(case, tmp_path, monkeypatch)
    shown = [f"{d.code} {d.span.line}:{d.span.column} {d.message}" for d in diagnostics]
    for expected in case.expect:
        assert any(_located(d, expected) for d in diagnostics), f"{expected} not in {shown}"
    for d in diagnostics:
        assert "\n" not in d.message and d.message.strip() == d.message
        assert d.span.line >= 1 and d.span.column >= 1, shown


def _emitted(tmp_path_factory: pytest.TempPathFactory) -> dict[str, set[Severity]]:
    emitted: dict[str, set[Severity]] = {}
    for case in CASES:
        with pytest.MonkeyPatch.context() as mp:
            for d in run_case(case, tmp_path_factory.mktemp(case.id), mp):
                emitted.setdefault(d.code, set()).add(d.severity)
    return emitted


def test_every_code_is_exercised(tmp_path_factory: pytest.TempPathFactory) -> None:
    emitted = _emitted(tmp_path_factory)
    assert sorted(set(CODES) - set(emitted)) == []
    assert sorted(set(emitted) - set(CODES)) == []
    for code, severities in emitted.items():
        want = Severity.WARNING if "(warning)" in CODES[code] else Severity.ERROR
        assert severities == {want}, (code, severities)


def test_codes_are_well_formed() -> None:
    for code, summary in CODES.items():
        assert code[:-3].isalpha() and code[-3:].isdigit(), code
        assert summary and "\n" not in summary and not summary.endswith(".")
