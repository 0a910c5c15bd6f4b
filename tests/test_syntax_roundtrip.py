"""XML ⇄ YAML ⇄ DSL: every document survives every syntax, with the same IR (spans aside).

Three sources of documents: the trees of ``trees/``, every corpus file that reads without error, and
random documents (hypothesis) with leading comments, trees, subtrees, explicit and compact nodes,
ports, scripts, node models, tasks, cost models, weight schedules, declared ROS leaves and ROS interface
settings, in v4 and v3 (no ``BTCPP_format``). The ROS example (``examples/ros2/declared_leaves.*``) is
checked too: its three files are what the writers write from its XML, and it survives every chain.
A random document is first written as XML and read back, so that it is a document the XML front end
makes (the field order of its tasks, say); then it goes through every chain of syntaxes and must come
back the same.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from syntax_corpus import assert_converted_files_validate_the_same, corpus_files, corpus_files_if_present

from costbt_dsl.diagnostics import Diagnostic, SourceSpan, has_errors
from costbt_dsl.frontends import parse_cbt_string, parse_xml_file, parse_xml_string, parse_yaml_string
from costbt_dsl.frontends.cbt_frontend import read_raw
from costbt_dsl.frontends.writers import write_cbt, write_xml, write_yaml
from costbt_dsl.frontends.writers.compare import ir_difference
from costbt_dsl.ir.document import Attribute, Document, Node, NodeModel, PortModel, TreeDef
from costbt_dsl.ir.ros import NAME_KEYS, ROS_OPTIONS, RosLeaf, RosPortMap, RosSettings
from costbt_dsl.ir.tasks import CostModel, Task, WeightRule, Weights, WeightSchedule

REPO = Path(__file__).resolve().parents[1]
TREES = sorted(str(p) for p in REPO.glob("trees/**/*.xml") if len(p.suffixes) == 1)
ROS_EXAMPLE = REPO / "examples" / "ros2" / "declared_leaves.xml"

Reader = Callable[..., tuple[Document | None, list[Diagnostic]]]
SYNTAXES: dict[str, tuple[Callable[[Document], str], Reader]] = {
    "xml": (write_xml, parse_xml_string),
    "yaml": (write_yaml, parse_yaml_string),
    "cbt": (write_cbt, parse_cbt_string),
}
CHAINS = [("cbt",), ("yaml",), ("cbt", "xml"), ("cbt", "yaml"), ("yaml", "cbt"), ("cbt", "yaml", "xml", "cbt")]


def through(doc: Document, chain: tuple[str, ...], path: str) -> Document:
    """``doc`` written and read again in each syntax of ``chain`` in turn (as if it were ``path``)."""
    for syntax in chain:
        write, read = SYNTAXES[syntax]
        again, diagnostics = read(write(doc), path=path, base_dir=os.path.dirname(path) or ".")
        assert again is not None and not has_errors(diagnostics), (syntax, diagnostics[:3])
        doc = again
    return doc


def assert_all_chains(doc: Document, path: str) -> None:
    cbt = write_cbt(doc)
    assert read_raw(cbt, fast=True) == read_raw(cbt, fast=False), path
    for chain in CHAINS:
        again = through(doc, chain, path)
        assert ir_difference(doc, again) is None, (path, chain, ir_difference(doc, again))
        assert write_cbt(again) == cbt, (path, chain)


@pytest.mark.parametrize("path", TREES, ids=os.path.basename)
def test_trees_through_every_syntax(path: str) -> None:
    doc, diagnostics = parse_xml_file(path)
    assert doc is not None and not has_errors(diagnostics)
    assert_all_chains(doc, path)
    assert write_xml(through(doc, ("cbt",), path)) == write_xml(doc)  # XML → DSL → XML gives the same XML


def test_ros_example_through_every_syntax() -> None:
    doc, diagnostics = parse_xml_file(str(ROS_EXAMPLE))
    assert doc is not None and diagnostics == [] and len(doc.ros_leaves) == 4
    assert_all_chains(doc, str(ROS_EXAMPLE))
    assert write_xml(through(doc, ("cbt",), str(ROS_EXAMPLE))) == write_xml(doc)
    assert write_xml(through(doc, ("yaml",), str(ROS_EXAMPLE))) == write_xml(doc)


@pytest.mark.parametrize("suffix", [".yaml", ".cbt"])
def test_ros_example_siblings_are_written_from_the_xml(suffix: str) -> None:
    doc, _ = parse_xml_file(str(ROS_EXAMPLE))
    assert doc is not None
    write, read = SYNTAXES[suffix[1:]]
    sibling = ROS_EXAMPLE.with_suffix(suffix)
    text = sibling.read_text(encoding="utf-8")
    assert text == write(doc), f"regenerate {sibling.name} from declared_leaves.xml"
    again, diagnostics = read(text, path=str(ROS_EXAMPLE), base_dir=str(ROS_EXAMPLE.parent))
    assert again is not None and diagnostics == [] and ir_difference(doc, again) is None


def test_corpus_through_every_syntax() -> None:
    checked = 0
    for path in corpus_files():
        doc, diagnostics = parse_xml_file(path)
        if doc is None or has_errors(diagnostics):
            continue
        assert_all_chains(doc, path)
        checked += 1
    assert checked >= 50


# -- random documents ----------------------------------------------------------------------

SPAN = SourceSpan("gen.xml", 1, 1)
_NAME = st.from_regex(r"[A-Za-z_][A-Za-z0-9_.\-]{0,7}", fullmatch=True)
_ID = _NAME.filter(lambda s: s not in ("Action", "Condition", "Control", "Decorator", "SubTree", "SubTreePlus"))
_ATTR_NAME = _NAME.filter(lambda s: s not in ("ID", "name") and not s.lower().startswith("xml"))
_TEXT = st.text(
    alphabet=st.one_of(
        st.characters(blacklist_categories=("Cs", "Cc")),
        st.sampled_from('\t\n"\\&<>{};:=/*'),
    ),
    max_size=12,
)
_COMMENT = st.text(alphabet=st.characters(blacklist_categories=("Cs", "Cc"), blacklist_characters="-*"), max_size=12)
_NUMBER = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False, allow_infinity=False)
_POSITIVE = st.floats(min_value=0.0, max_value=1e4, allow_nan=False, allow_infinity=False)


def _attributes() -> st.SearchStrategy[tuple[Attribute, ...]]:
    names = st.lists(
        st.one_of(_ATTR_NAME, st.sampled_from(["_skipIf", "_onSuccess", "_while"])), max_size=3, unique=True
    )
    return names.flatmap(lambda ns: st.tuples(*(_TEXT.map(lambda v, n=n: Attribute(n, v, SPAN)) for n in ns)))


@st.composite
def _node(draw: st.DrawFn, depth: int = 0) -> Node:
    form = draw(st.sampled_from(["compact", "explicit", "subtree"]))
    children: tuple[Node, ...] = ()
    if depth < 3 and form == "compact":
        children = tuple(draw(st.lists(_node(depth + 1), max_size=3)))
    name = draw(st.none() | _TEXT)
    attributes = draw(_attributes())
    before = tuple(draw(st.lists(_COMMENT, max_size=1)))
    inside = tuple(draw(st.lists(_COMMENT, max_size=1))) if children else ()
    if form == "compact":
        node_id = draw(_ID)
        return Node(node_id, name, attributes, children, SPAN, "compact", node_id, None, before, inside)
    if form == "explicit":
        tag = draw(st.sampled_from(["Action", "Condition"]))
        return Node(draw(_ID), name, attributes, (), SPAN, "explicit", tag, None, before, ())
    return Node("SubTree", name, attributes, (), SPAN, "explicit", "SubTree", draw(_ID), before, ())


@st.composite
def _model(draw: st.DrawFn) -> NodeModel:
    ports = tuple(
        PortModel(
            draw(_NAME),
            draw(st.sampled_from(["input", "output", "inout"])),
            draw(st.none() | st.sampled_from(["std::string", "double", "std::vector<int>", "BT::NodeStatus"])),
            draw(st.none() | _TEXT),
            draw(_TEXT.map(str.strip)),
            SPAN,
        )
        for _ in range(draw(st.integers(0, 3)))
    )
    metadata = tuple((draw(_ATTR_NAME), draw(_TEXT)) for _ in range(draw(st.integers(0, 1))))
    kind = draw(st.sampled_from(["action", "condition", "control", "decorator", "subtree"]))
    return NodeModel(
        kind, draw(_ID), ports, SPAN, draw(st.booleans()), metadata, (), tuple(draw(st.lists(_COMMENT, max_size=1)))
    )


@st.composite
def _task(draw: st.DrawFn) -> Task:
    return Task(
        id=draw(_NAME),
        position=(draw(_NUMBER), draw(_NUMBER), draw(_NUMBER)),
        weight=draw(_POSITIVE),
        duration_nominal=draw(_POSITIVE),
        duration_mean=tuple(
            (a, draw(_POSITIVE)) for a in draw(st.lists(st.sampled_from(["robot", "human"]), unique=True))
        ),
        horizontal=draw(st.sampled_from(["close", "moderate", "far"]) | _POSITIVE),
        twist=draw(st.booleans()),
        lifts_per_minute=draw(_POSITIVE),
        hours_per_day=draw(_POSITIVE),
        agents=tuple(draw(st.lists(st.sampled_from(["robot", "human"]), min_size=1, unique=True))),
        description=draw(_TEXT),
    )


@st.composite
def _schedule(draw: st.DrawFn) -> WeightSchedule:
    def weights() -> Weights:
        return Weights(draw(_POSITIVE), draw(_POSITIVE), draw(_POSITIVE), draw(_POSITIVE))

    rules = tuple(WeightRule(draw(_TEXT), weights(), draw(_TEXT)) for _ in range(draw(st.integers(0, 2))))
    default = (
        WeightRule(None, weights(), draw(_TEXT)) if draw(st.booleans()) else WeightRule(None, Weights(), "default")
    )
    return WeightSchedule(rules, default)


_OPTION_NAME = st.sampled_from(sorted({o for opts in ROS_OPTIONS.values() for o in opts})) | st.from_regex(
    r"[a-z][a-z0-9_]{0,6}", fullmatch=True
).filter(lambda s: not s.startswith("xml") and s not in ("kind", "type", "ports", "comments", "description"))


@st.composite
def _ros_leaf(draw: st.DrawFn) -> RosLeaf:
    kind = draw(st.sampled_from(sorted(NAME_KEYS)))
    ports = tuple(
        RosPortMap(
            draw(_NAME),
            draw(_TEXT),
            draw(st.sampled_from(["input", "output", "feedback"])),
            draw(st.none() | _TEXT),
            comments_before=tuple(draw(st.lists(_COMMENT, max_size=1))),
        )
        for _ in range(draw(st.integers(0, 3)))
    )
    names = draw(st.lists(_OPTION_NAME.filter(lambda n: n != NAME_KEYS[kind]), max_size=3, unique=True))
    return RosLeaf(
        id=draw(_ID),
        kind=kind,  # type: ignore[arg-type]
        ros_name=draw(_TEXT),
        type=draw(st.sampled_from(["std_msgs/msg/String", "p/action/A", "a/B"]) | _TEXT),
        ports=ports,
        options=tuple((n, draw(_TEXT | st.sampled_from(["5", "0.5", "1e3", "-2", "sensor_data"]))) for n in names),
        description=draw(st.just("") | _TEXT),
        comments_before=tuple(draw(st.lists(_COMMENT, max_size=1))),
    )


@st.composite
def _ros_settings(draw: st.DrawFn) -> RosSettings:
    return RosSettings(tuple(draw(st.lists(_NAME, max_size=2))), draw(st.none() | st.sampled_from(["humble", "jazzy"])))


@st.composite
def documents(draw: st.DrawFn) -> Document:
    """A random document (before it goes through the XML front end)."""
    tree_ids = draw(st.lists(_NAME, min_size=1, max_size=3, unique=True))
    trees = tuple(
        TreeDef(t, draw(_node()), SPAN, (), False, tuple(draw(st.lists(_COMMENT, max_size=1)))) for t in tree_ids
    )
    cost_model = None
    if draw(st.booleans()):
        terms = tuple(draw(st.lists(st.sampled_from(["H", "R", "E", "T"]), min_size=1, unique=True)))
        cost_model = CostModel(terms, draw(_POSITIVE), draw(st.sampled_from(["wisha", "niosh"])), "robot")
    return Document(
        path="gen.xml",
        format_version=draw(st.sampled_from(["4", None])),
        main_tree=draw(st.none() | st.sampled_from(tree_ids)),
        trees=trees,
        models=tuple(draw(st.lists(_model(), max_size=3))),
        includes=(),
        span=SPAN,
        comments_before=tuple(draw(st.lists(_COMMENT, max_size=2))),
        comments_before_models=tuple(draw(st.lists(_COMMENT, max_size=1))),
        comments_end=tuple(draw(st.lists(_COMMENT, max_size=1))),
        has_models_element=draw(st.booleans()),
        tasks=tuple(draw(st.lists(_task(), max_size=2, unique_by=lambda t: t.id))),
        cost_model=cost_model,
        schedule=draw(st.none() | _schedule()),
        ros_leaves=tuple(draw(st.lists(_ros_leaf(), max_size=2))),
        ros_settings=draw(st.none() | _ros_settings()),
    )


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(documents())
def test_random_documents_through_every_syntax(generated: Document) -> None:
    doc, diagnostics = parse_xml_string(write_xml(generated), path="gen.xml", base_dir="/nonexistent")
    assume(doc is not None and not has_errors(diagnostics))
    assert doc is not None
    assert_all_chains(doc, "gen.xml")
    assert [t.id for t in doc.trees] == [t.id for t in generated.trees]
    assert doc.comments_before == generated.comments_before  # the XML writer and reader keep them as made
    assert len(doc.tasks) == len(generated.tasks) and (doc.schedule is None) == (generated.schedule is None)
    assert len(doc.ros_leaves) == len(generated.ros_leaves)
    assert (doc.ros_settings is None) == (generated.ros_settings is None)


def test_the_validator_says_the_same_of_the_dsl(tmp_path: Path) -> None:
    """A tree converted to the DSL validates the same: same codes (the XML front end's own aside)."""
    checked = assert_converted_files_validate_the_same(TREES + corpus_files_if_present(), tmp_path, write_cbt, ".cbt")
    assert checked >= len(TREES)
