"""The costbt_interfaces package: one definition for colcon and for costbt, and rosidl's derived types."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from lxml import etree

from costbt_backends.ros2 import interfaces
from costbt_backends.ros2.interface_files import listed_files
from costbt_backends.ros2.interfaces import CODES, RosTypes, interface_root, load_types
from costbt_dsl.diagnostics import DiagnosticError, render_concise


def _fields(types: RosTypes, ros_type: str) -> list[tuple[str, str]]:
    """Field names with a short type description, for comparing with the rosidl definitions."""
    _consts, fields = types.store.fielddefs[ros_type]
    out = []
    for name, (kind, detail) in fields:
        out.append((name, f"{kind.name}:{detail}"))
    return out


def test_action_expands_as_rosidl_does(types: RosTypes) -> None:
    a = types.execute_task
    names = [n for n, _ in _fields(types, a.goal)]
    assert names == ["task_id", "action_type", "parameters"]
    assert [n for n, _ in _fields(types, a.result)] == ["success", "message"]
    assert [n for n, _ in _fields(types, a.feedback)] == ["progress", "phase"]
    assert _fields(types, a.send_goal_request) == [
        ("goal_id", "NAME:unique_identifier_msgs/msg/UUID"),
        ("goal", f"NAME:{a.goal}"),
    ]
    assert _fields(types, a.send_goal_response) == [
        ("accepted", "BASE:('bool', 0)"),
        ("stamp", "NAME:builtin_interfaces/msg/Time"),
    ]
    assert _fields(types, a.get_result_request) == [("goal_id", "NAME:unique_identifier_msgs/msg/UUID")]
    assert _fields(types, a.get_result_response) == [("status", "BASE:('int8', 0)"), ("result", f"NAME:{a.result}")]
    assert _fields(types, a.feedback_message) == [
        ("goal_id", "NAME:unique_identifier_msgs/msg/UUID"),
        ("feedback", f"NAME:{a.feedback}"),
    ]


def test_parameters_are_key_value_pairs(types: RosTypes) -> None:
    _c, fields = types.store.fielddefs[types.execute_task.goal]
    kind, detail = dict(fields)["parameters"]
    assert kind.name == "SEQUENCE"
    assert detail[0][1] == "costbt_interfaces/msg/KeyValue"
    assert [n for n, _ in _fields(types, "costbt_interfaces/msg/KeyValue")] == ["key", "value"]


def test_human_intention_constants(types: RosTypes) -> None:
    consts, _fields_ = types.store.fielddefs["costbt_interfaces/msg/HumanIntention"]
    assert [(n, v) for n, _t, v in consts] == [("CLAIM", 1), ("RELEASE", 2), ("DONE", 3), ("START", 4)]


def test_cancel_goal_is_action_msgs_definition(types: RosTypes) -> None:
    assert _fields(types, "action_msgs/srv/CancelGoal_Request") == [("goal_info", "NAME:action_msgs/msg/GoalInfo")]
    consts, _f = types.store.fielddefs["action_msgs/srv/CancelGoal_Response"]
    assert [n for n, _t, _v in consts] == [
        "ERROR_NONE",
        "ERROR_REJECTED",
        "ERROR_UNKNOWN_GOAL_ID",
        "ERROR_GOAL_TERMINATED",
    ]


def test_jazzy_store_loads_too(interfaces_dir: Path) -> None:
    jazzy = load_types(interfaces_dir, distro="jazzy")
    assert jazzy.knows("costbt_interfaces/action/ExecuteTask_SendGoal_Request")
    assert jazzy.knows("geometry_msgs/msg/PoseStamped")


def test_colcon_package_lists_the_files_costbt_reads(interfaces_dir: Path) -> None:
    """costbt reads what CMakeLists.txt hands to rosidl: every definition file of the package, no other."""
    listed = listed_files(interfaces_dir)
    assert listed is not None
    on_disk = sorted(
        f"{p.parent.name}/{p.name}"
        for kind in ("msg", "srv", "action")
        for p in interfaces_dir.glob(f"{kind}/*.{kind}")
    )
    assert sorted(listed) == on_disk
    assert {"msg/KeyValue.msg", "msg/HumanIntention.msg", "action/ExecuteTask.action"} <= set(listed)
    package = etree.parse(str(interfaces_dir / "package.xml")).getroot()
    assert package.findtext("name") == interfaces.PACKAGE
    assert package.findtext("member_of_group") == "rosidl_interface_packages"
    assert "rosidl_default_generators" in [e.text for e in package.findall("buildtool_depend")]
    assert {"builtin_interfaces", "action_msgs"} <= {e.text for e in package.findall("depend")}


def test_env_override_names_the_folder(monkeypatch: pytest.MonkeyPatch, interfaces_dir: Path) -> None:
    monkeypatch.setenv(interfaces.ENV_DIR, str(interfaces_dir))
    assert Path(str(interface_root())) == interfaces_dir
    assert load_types().knows("costbt_interfaces/msg/HumanIntention")


def test_installed_package_data_is_the_colcon_package(monkeypatch: pytest.MonkeyPatch, interfaces_dir: Path) -> None:
    """Needs pyproject's mapping of costbt_backends.interfaces onto backends/costbt_interfaces."""
    monkeypatch.delenv(interfaces.ENV_DIR, raising=False)
    root = interface_root()
    listed = listed_files(interfaces_dir)
    assert listed
    for rel in listed:
        node = root
        for part in rel.split("/"):
            node = node / part
        assert node.read_text(encoding="utf-8") == (interfaces_dir / rel).read_text(encoding="utf-8")


# --- diagnostics: every code, at its line:col


def _copy(tmp_path: Path) -> Path:
    target = tmp_path / "costbt_interfaces"
    shutil.copytree(Path(__file__).resolve().parents[2] / "backends" / "costbt_interfaces", target)
    return target


def _problems(root: Path) -> list[str]:
    with pytest.raises(DiagnosticError) as info:
        load_types(root)
    return [render_concise(d) for d in info.value.diagnostics]


def test_ros001_missing_file(tmp_path: Path) -> None:
    root = _copy(tmp_path)
    (root / "msg" / "KeyValue.msg").unlink()
    assert _problems(root) == [f"{root}/msg/KeyValue.msg:1:1: error[ROS001]: msg/KeyValue.msg is missing from {root}"]


def test_ros001_env_folder_missing(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(interfaces.ENV_DIR, str(tmp_path / "nowhere"))
    with pytest.raises(DiagnosticError) as info:
        interface_root()
    (d,) = info.value.diagnostics
    assert (d.code, d.span.line, d.span.column) == ("ROS001", 1, 1)


def test_ros002_unparsable_line(tmp_path: Path) -> None:
    root = _copy(tmp_path)
    (root / "msg" / "HumanIntention.msg").write_text("string worker_id\nint32 = 5 oops\n")
    (line,) = _problems(root)
    assert line.startswith(f"{root}/msg/HumanIntention.msg:1:1: error[ROS002]: costbt_interfaces/msg/HumanIntention:")


def test_ros003_four_sections(tmp_path: Path) -> None:
    root = _copy(tmp_path)
    (root / "action" / "ExecuteTask.action").write_text("string a\n---\nbool b\n---\nfloat32 c\n---\nint8 d\n")
    assert _problems(root) == [
        f"{root}/action/ExecuteTask.action:6:1: error[ROS003]: a fourth section: an action has goal, result, feedback"
    ]


def test_ros003_two_sections(tmp_path: Path) -> None:
    root = _copy(tmp_path)
    (root / "action" / "ExecuteTask.action").write_text("string a\n---\nbool b\n")
    assert _problems(root) == [
        f"{root}/action/ExecuteTask.action:1:1: error[ROS003]: 2 section(s): an action has goal --- result --- feedback"
    ]


def test_ros004_unknown_type_located_in_a_later_section(tmp_path: Path) -> None:
    root = _copy(tmp_path)
    text = "string task_id\n---\nbool success\n  costbt_interfaces/Missing[] extra\n---\nfloat32 progress\n"
    (root / "action" / "ExecuteTask.action").write_text(text)
    assert _problems(root) == [
        f"{root}/action/ExecuteTask.action:4:3: error[ROS004]: costbt_interfaces/action/ExecuteTask_Result uses "
        "costbt_interfaces/msg/Missing, which is not defined"
    ]


def test_every_code_is_tested() -> None:
    """Each code of CODES has a test above that checks its exact line:col."""
    tested = {"ROS001", "ROS002", "ROS003", "ROS004", "ROS005", "ROS006"}  # 005, 006: test_ros2_interface_packages.py
    assert tested == set(CODES)
