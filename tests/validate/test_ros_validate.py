"""Declared ROS leaves: node types in the catalogue, core checks located in every syntax, the type-check hook, CLI."""

from __future__ import annotations

import importlib
import os
import sys
import types
from pathlib import Path

import pytest
from typer.testing import CliRunner

from costbt_dsl.cli.app import app
from costbt_dsl.diagnostics import Diagnostic, SourceSpan, error
from costbt_dsl.frontends import load_document
from costbt_dsl.ir.catalogue import Catalogue, spec_from_ros_leaf
from costbt_dsl.ir.ros import RosLeaf, RosPortMap, RosSettings
from costbt_dsl.loader import load
from costbt_dsl.validate import validate
from costbt_dsl.validate.ros import TYPE_CHECKS_MODULE, field_path_problem, ros_name_problem, type_problem

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "ros2" / "declared_leaves"
runner = CliRunner()


def _write(tmp_path: Path, name: str, text: str) -> str:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return str(path)


@pytest.fixture
def no_type_checks(monkeypatch: pytest.MonkeyPatch) -> None:
    """The ros2 backend's type checks absent (None in sys.modules: importing it raises ModuleNotFoundError)."""
    monkeypatch.setitem(sys.modules, TYPE_CHECKS_MODULE, None)


# -- the catalogue -------------------------------------------------------------------------------------------------


def test_a_declared_leaf_is_a_node_type_with_its_ports() -> None:
    leaf = RosLeaf(
        "Nav",
        "action",
        "navigate",
        "nav2_msgs/action/NavigateToPose",
        (
            RosPortMap("x", "pose.pose.position.x", "input"),
            RosPortMap("frame", "pose.header.frame_id", "input", "map"),
            RosPortMap("code", "error_code", "output"),
            RosPortMap("left", "distance_remaining", "feedback"),
        ),
    )
    spec = spec_from_ros_leaf(leaf)
    assert (spec.id, spec.kind, spec.origin, spec.max_children) == ("Nav", "action", "custom", 0)
    assert [(p.name, p.direction, p.default) for p in spec.ports] == [
        ("x", "input", None),
        ("frame", "input", "map"),
        ("code", "output", None),
        ("left", "output", None),
        ("action_name", "input", "navigate"),
    ]
    sub = spec_from_ros_leaf(RosLeaf("Ok", "subscriber", "/battery_state", "sensor_msgs/msg/BatteryState"))
    assert sub.kind == "condition" and [(p.name, p.default) for p in sub.ports] == [("topic_name", "/battery_state")]
    service = spec_from_ros_leaf(RosLeaf("Reset", "service", "/reset", "std_srvs/srv/Trigger"))
    assert service.kind == "action" and service.ports[0].name == "service_name"
    publisher = spec_from_ros_leaf(RosLeaf("Say", "publisher", "chatter", "std_msgs/msg/String"))
    assert publisher.kind == "action" and publisher.ports[0].name == "topic_name"


def test_declared_leaves_never_replace_a_built_in() -> None:
    cat = Catalogue.builtin().with_ros_leaves(
        [RosLeaf("Sequence", "action", "a", "p/A"), RosLeaf("N", "action", "a", "p/A")]
    )
    assert cat["Sequence"].kind == "control" and cat["N"].kind == "action"


@pytest.mark.parametrize("suffix", [".xml", ".yaml", ".cbt"])
def test_the_example_validates_clean_and_its_leaves_are_known(suffix: str, no_type_checks: None) -> None:
    loaded = load(str(EXAMPLE.with_suffix(suffix)))
    assert loaded.ok and loaded.diagnostics == [], loaded.diagnostics
    for node_id, kind in [
        ("NavigateToPose", "action"),
        ("Reset", "action"),
        ("Say", "action"),
        ("BatteryOk", "condition"),
    ]:
        assert loaded.catalogue[node_id].kind == kind
    assert loaded.catalogue["NavigateToPose"].port("action_name") is not None


def test_a_declared_leaf_in_an_include_is_known(tmp_path: Path, no_type_checks: None) -> None:
    _write(tmp_path, "leaves.cbt", 'ros publisher Say "/chatter" std_msgs/msg/String { in text = data }\n')
    main = _write(
        tmp_path,
        "main.xml",
        '<root BTCPP_format="4"><include path="leaves.cbt"/><BehaviorTree ID="T"><Say text="hi" topic_name="/other"/>'
        "</BehaviorTree></root>",
    )
    loaded = load(main)
    assert loaded.ok and loaded.diagnostics == [], loaded.diagnostics
    assert loaded.document is not None and [leaf.id for leaf in loaded.document.ros_leaf_list()] == ["Say"]


def test_a_port_a_declared_leaf_does_not_have_is_reported(tmp_path: Path, no_type_checks: None) -> None:
    main = _write(
        tmp_path,
        "main.cbt",
        'root BTCPP_format="4"\ntree T { Say txt="hi" }\n'
        'ros publisher Say "/chatter" std_msgs/msg/String { in text = data }\n',
    )
    codes = [(d.code, d.span.line) for d in load(main).diagnostics]
    assert ("PORT201", 2) in codes


# -- the syntax rules ------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("name", "ok"),
    [
        ("navigate_to_pose", True),
        ("/robot1/navigate", True),
        ("~/status", True),
        ("~", True),
        ("a//b", False),
        ("/a/", False),
        ("1abc", False),
        ("a__b", False),
        ("a-b", False),
        ("~a", False),
        ("", False),
        (" a", False),
    ],
)
def test_ros_names(name: str, ok: bool) -> None:
    assert (ros_name_problem(name) is None) == ok, ros_name_problem(name)


@pytest.mark.parametrize(
    ("kind", "type_text", "ok"),
    [
        ("action", "nav2_msgs/action/NavigateToPose", True),
        ("action", "nav2_msgs/NavigateToPose", True),
        ("action", "nav2_msgs/srv/NavigateToPose", False),
        ("service", "std_srvs/srv/Trigger", True),
        ("publisher", "std_msgs/msg/String", True),
        ("subscriber", "std_msgs/msg/String", True),
        ("subscriber", "std_msgs/action/String", False),
        ("publisher", "String", False),
        ("publisher", "Std_msgs/msg/String", False),
        ("publisher", "std_msgs/msg/string", False),
        ("publisher", "a/b/c/D", False),
    ],
)
def test_interface_types(kind: str, type_text: str, ok: bool) -> None:
    assert (type_problem(kind, type_text) is None) == ok, type_problem(kind, type_text)


@pytest.mark.parametrize(
    ("path", "ok"),
    [("pose.pose.position.x", True), ("poses[0].header", True), ("a..b", False), ("", False), ("a.1", False)],
)
def test_field_paths(path: str, ok: bool) -> None:
    assert (field_path_problem(path) is None) == ok


# -- located in every syntax -----------------------------------------------------------------------------------------

_BAD = {
    "xml": '<root BTCPP_format="4" xmlns:costbt="https://costbt.dev/xml/1">\n'
    '<BehaviorTree ID="T"><Pub/></BehaviorTree>\n'
    '<costbt:RosInterfaces distro="iron"/>\n'
    "<costbt:RosNodes>\n"
    '<costbt:Publisher ID="Pub" topic_name="a b" type="std_msgs/msg/String" qos="sensor" max_age="1">\n'
    '  <costbt:Output port="out" field="data"/>\n'
    "</costbt:Publisher>\n"
    "</costbt:RosNodes>\n"
    "</root>\n",
    "yaml": 'BTCPP_format: "4"\n'
    "trees:\n- ID: T\n  root: {Pub: {}}\n"
    "ros_interfaces: {distro: iron}\n"
    "ros_nodes:\n"
    "- ID: Pub\n"
    "  kind: publisher\n"
    "  topic_name: a b\n"
    "  type: std_msgs/msg/String\n"
    "  qos: sensor\n"
    "  max_age: 1\n"
    "  ports:\n"
    "  - {output: out, field: data}\n",
    "cbt": 'root BTCPP_format="4"\n'
    "tree T { Pub }\n"
    "ros interfaces { distro = iron }\n"
    'ros publisher Pub "a b" std_msgs/msg/String {\n'
    "  qos = sensor\n"
    "  max_age = 1\n"
    "  out out = data\n"
    "}\n",
}
_WHERE = {
    "xml": {"ROS408": [(3, 23), (5, 72)], "ROS405": [(5, 28)], "ROS407": [(5, 85)], "ROS411": [(6, 3)]},
    "yaml": {"ROS408": [(5, 18), (11, 3)], "ROS405": [(9, 3)], "ROS407": [(12, 3)], "ROS411": [(14, 5)]},
    "cbt": {"ROS408": [(3, 18), (5, 3)], "ROS405": [(4, 19)], "ROS407": [(6, 3)], "ROS411": [(7, 3)]},
}


@pytest.mark.parametrize("syntax", sorted(_BAD))
def test_core_checks_are_located_in_every_syntax(syntax: str, tmp_path: Path, no_type_checks: None) -> None:
    path = _write(tmp_path, f"bad.{syntax}", _BAD[syntax])
    found: dict[str, list[tuple[int, int]]] = {}
    for d in load(path).diagnostics:
        found.setdefault(d.code, []).append((d.span.line, d.span.column))
    for code, places in _WHERE[syntax].items():
        assert sorted(found.get(code, [])) == sorted(places), (code, found)
    messages = [d.message for d in load(path).diagnostics]
    assert any("did you mean 'sensor_data'?" in m for m in messages)
    assert any("has no option 'max_age'" in m and "subscriber" in m for m in messages)


def test_a_tree_and_a_model_cannot_share_a_leaf_id(tmp_path: Path, no_type_checks: None) -> None:
    path = _write(
        tmp_path,
        "clash.cbt",
        'root BTCPP_format="4"\ntree T { Nav }\nmodels { action Nav }\n'
        'ros action Nav "n" p/A {}\nros action T "t" p/A {}\n',
    )
    found = [(d.code, d.span.line, d.span.column) for d in load(path).diagnostics]
    assert ("ROS404", 4, 12) in found and ("ROS404", 5, 12) in found


def test_an_unknown_kind_is_reported_with_a_suggestion(tmp_path: Path, no_type_checks: None) -> None:
    path = _write(tmp_path, "k.cbt", 'ros actoin Nav "n" p/A {}\n')
    diagnostics = [d for d in load(path).diagnostics if d.code == "ROS401"]
    assert len(diagnostics) == 1 and "did you mean 'action'?" in diagnostics[0].message
    assert (diagnostics[0].span.line, diagnostics[0].span.column) == (1, 1)


# -- the type checks -------------------------------------------------------------------------------------------------


def test_the_type_checks_are_called_with_the_leaves_settings_and_folders(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    calls: list[tuple[list[RosLeaf], RosSettings | None, str]] = []

    def check_types(leaves: list[RosLeaf], settings: RosSettings | None, base_dir: str) -> list[Diagnostic]:
        calls.append((leaves, settings, base_dir))
        span = leaves[0].ports[0].field_span("field")
        assert span is not None
        return [error("ROS202", "'tex' is not a field of std_msgs/msg/String (fields: data)", span)]

    module = types.ModuleType(TYPE_CHECKS_MODULE)
    module.check_types = check_types  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, TYPE_CHECKS_MODULE, module)
    path = _write(
        tmp_path,
        "t.cbt",
        'root BTCPP_format="4"\ntree T { Say text="hi" }\nros interfaces { path = ["mine"] }\n'
        'ros publisher Say "/chatter" std_msgs/msg/String {\n  in text = tex\n}\n',
    )
    loaded = load(path, interfaces=["extra"])
    assert [(d.code, d.span.line, d.span.column) for d in loaded.diagnostics] == [("ROS202", 5, 13)]
    ((leaves, settings, base_dir),) = calls
    assert [leaf.id for leaf in leaves] == ["Say"] and base_dir == str(tmp_path)
    assert settings is not None and settings.interfaces == ("mine", os.path.abspath("extra"))
    calls.clear()
    document, _ = load_document(path)
    assert document is not None
    validate(document, Catalogue.builtin())
    assert calls[0][1] is not None and calls[0][1].interfaces == ("mine",)


def test_no_type_checks_without_declared_leaves(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    module = types.ModuleType(TYPE_CHECKS_MODULE)
    module.check_types = lambda *a: pytest.fail("called")  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, TYPE_CHECKS_MODULE, module)
    path = _write(
        tmp_path, "t.xml", '<root BTCPP_format="4"><BehaviorTree ID="T"><AlwaysSuccess/></BehaviorTree></root>'
    )
    assert load(path).ok


def test_the_type_checks_are_skipped_without_the_backend(tmp_path: Path, no_type_checks: None) -> None:
    path = _write(
        tmp_path, "t.cbt", 'tree T { Say }\nros publisher Say "/chatter" std_msgs/msg/String { in text = tex }\n'
    )
    assert load(path).ok


# -- the command line -----------------------------------------------------------------------------------------------


def test_costbt_validate_prints_one_line_per_problem(tmp_path: Path, no_type_checks: None) -> None:
    path = _write(tmp_path, "bad.cbt", _BAD["cbt"])
    r = runner.invoke(app, ["validate", path, "--interfaces", str(tmp_path)])
    assert r.exit_code == 1 and "Traceback" not in r.output
    lines = [line for line in r.output.splitlines() if line]
    assert f"{path}:3:18: error[ROS408]: distro 'iron' is not one costbt knows (known: humble, jazzy)" in lines
    assert (
        f"{path}:7:3: error[ROS411]: ROS publisher 'Pub' cannot have an output port ('out'): a publisher has input"
        in lines
    )
    assert all(line.startswith(f"{path}:") for line in lines)


def test_costbt_validate_and_compile_accept_the_example(tmp_path: Path, no_type_checks: None) -> None:
    example = str(EXAMPLE.with_suffix(".cbt"))
    r = runner.invoke(app, ["validate", example, "--interfaces", str(tmp_path)])
    assert r.exit_code == 0 and r.stdout.strip() == f"{example}: ok, main tree 'GoToKitchen'", r.output
    r = runner.invoke(app, ["compile", example, "-o", str(tmp_path), "--emit", "nodes", "--interfaces", str(tmp_path)])
    assert r.exit_code == 0, r.output
    palette = (tmp_path / "declared_leaves.nodes.xml").read_text(encoding="utf-8")
    assert '<Condition ID="BatteryOk">' in palette and 'name="action_name"' in palette


def test_costbt_nodes_lists_a_documents_declared_leaves() -> None:
    r = runner.invoke(app, ["nodes", str(EXAMPLE.with_suffix(".xml"))])
    assert r.exit_code == 0, r.output
    rows = {line.split()[0]: line.split() for line in r.stdout.splitlines() if line.strip()}
    assert rows["NavigateToPose"][1:5] == ["action", "custom", "ros", "action"]
    assert rows["BatteryOk"][1:5] == ["condition", "custom", "ros", "subscriber"]
    assert "out percentage:any" in " ".join(rows["BatteryOk"])
    r = runner.invoke(app, ["nodes"])
    assert "NavigateToPose" not in r.stdout


def test_costbt_run_dry_run_scripts_declared_leaves(no_type_checks: None) -> None:
    r = runner.invoke(app, ["run", str(EXAMPLE.with_suffix(".yaml")), "--backend", "dry-run"])
    assert r.exit_code == 0 and "SUCCESS" in r.output, r.output


def test_spans_point_at_the_source(tmp_path: Path) -> None:
    leaf = RosLeaf("N", "action", "a", "p/A", span=SourceSpan("x", 3, 1))
    assert leaf.field_span("type") == SourceSpan("x", 3, 1) and leaf.option("qos") is None


def test_a_compiled_graph_keeps_the_declared_leaves(tmp_path: Path, no_type_checks: None) -> None:
    """Regression: the graph file's embedded document could not hold ROS leaves (run failed with a NameError)."""
    from costbt_dsl.compile.graph_load import decode_document, encode_document
    from costbt_dsl.frontends.writers.compare import ir_difference

    document, _ = load_document(str(EXAMPLE.with_suffix(".xml")))
    assert document is not None
    again = decode_document(encode_document(document))
    assert ir_difference(document, again) is None and len(again.ros_leaves) == 4
    r = runner.invoke(app, ["compile", str(EXAMPLE.with_suffix(".cbt")), "-o", str(tmp_path)])
    assert r.exit_code == 0, r.output
    loaded = load(str(tmp_path / "declared_leaves.graph.json"))
    assert loaded.ok and loaded.catalogue["BatteryOk"].kind == "condition", loaded.diagnostics
    r = runner.invoke(app, ["run", str(tmp_path / "declared_leaves.graph.json"), "--backend", "dry-run"])
    assert r.exit_code == 0 and "SUCCESS" in r.output, r.output


def test_settings_of_an_include_are_relative_to_the_include(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    seen: list[RosSettings | None] = []

    def check_types(leaves: list[RosLeaf], settings: RosSettings | None, base_dir: str) -> list[Diagnostic]:
        seen.append(settings)
        return []

    module = types.ModuleType(TYPE_CHECKS_MODULE)
    module.check_types = check_types  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, TYPE_CHECKS_MODULE, module)
    (tmp_path / "lib").mkdir()
    _write(tmp_path / "lib", "leaves.cbt", 'ros interfaces { path = ["msgs"] distro = humble }\n')
    main = _write(
        tmp_path,
        "main.cbt",
        'include "lib/leaves.cbt"\ntree T { Say text="x" }\n'
        'ros publisher Say "/chatter" std_msgs/msg/String { in text = data }\n',
    )
    assert load(main).ok
    assert seen and seen[0] is not None
    assert seen[0].interfaces == (str(tmp_path / "lib" / "msgs"),) and seen[0].distro == "humble"


def test_the_type_checks_get_no_distro_the_core_refused(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    seen: list[RosSettings | None] = []
    module = types.ModuleType(TYPE_CHECKS_MODULE)
    module.check_types = lambda leaves, settings, base_dir: seen.append(settings) or []  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, TYPE_CHECKS_MODULE, module)
    path = _write(tmp_path, "d.cbt", 'ros interfaces { distro = iron }\nros publisher P "/p" std_msgs/msg/String {}\n')
    assert [d.code for d in load(path).diagnostics] == ["ROS408"]
    assert seen[0] is not None and seen[0].distro is None


def test_the_example_passes_the_real_type_checks() -> None:
    """With the ros2 backend's type checks (the [ros2] extra, which make test installs), the example is clean."""
    importlib.import_module(TYPE_CHECKS_MODULE)
    for suffix in (".xml", ".yaml", ".cbt"):
        loaded = load(str(EXAMPLE.with_suffix(suffix)))
        assert loaded.ok and loaded.diagnostics == [], loaded.diagnostics


def test_a_leaf_with_a_trees_id_is_reported_once(tmp_path: Path, no_type_checks: None) -> None:
    path = _write(tmp_path, "t.cbt", 'root BTCPP_format="4"\ntree T { AlwaysSuccess }\nros action T "t" p/A {}\n')
    assert [(d.code, d.span.line) for d in load(path).diagnostics] == [("ROS404", 3)]


def test_a_backends_leaf_gives_way_to_a_declared_leaf(tmp_path: Path, no_type_checks: None) -> None:
    from costbt_dsl.ir.catalogue import NodeSpec

    backend = Catalogue.builtin().with_specs([NodeSpec("MoveTo", "action", (), 0, 0, origin="backend")])
    path = _write(tmp_path, "m.cbt", 'tree T { MoveTo x="1" }\nros action MoveTo "move" p/A { in x = a }\n')
    loaded = load(path, catalogue=backend)
    assert loaded.ok and loaded.diagnostics == [], loaded.diagnostics
    assert loaded.catalogue["MoveTo"].port("action_name") is not None
