"""Interface packages beyond costbt_interfaces: folders, $COSTBT_INTERFACE_PATH, a sourced ROS workspace.

The type hashes are checked against the ones rosidl generates for ``example_interfaces/srv/AddTwoInts``
(``int64 a, int64 b --- int64 sum``) in ROS 2 Jazzy, and ``std_msgs/msg/String``'s.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from costbt_backends.ros2.interfaces import FieldError, UnknownInterface, load_types
from costbt_dsl.diagnostics import DiagnosticError, render_concise

_SRV = "example_interfaces/srv/AddTwoInts"
ROSIDL_HASHES = {
    _SRV: "RIHS01_e118de6bf5eeb66a2491b5bda11202e7b68f198d6f67922cf30364858239c81a",
    f"{_SRV}_Request": "RIHS01_000c5fd92d6b2e1a05949348f584d6d652adea1e92d691792011ac2273508302",
    f"{_SRV}_Response": "RIHS01_de5c030d4af33cba2749310b249737b631594703f9300495f48bffb2b44dcc2f",
    f"{_SRV}_Event": "RIHS01_32c1d140259c71e5c355115942bcb31df98b4330e4d906b1b75ccb1c9b3ce6c8",
    "std_msgs/msg/String": "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18",
}


def _package(root: Path, name: str, files: dict[str, str], manifest_name: str | None = None) -> Path:
    folder = root / name
    for rel, text in files.items():
        (folder / rel).parent.mkdir(parents=True, exist_ok=True)
        (folder / rel).write_text(text)
    if manifest_name is not None:
        (folder / "package.xml").write_text(f"<package format='3'><name>{manifest_name}</name></package>")
    return folder


@pytest.fixture()
def robot_pkgs(tmp_path: Path) -> Path:
    """A folder of two packages: a message package and one whose srv and action use it."""
    _package(tmp_path, "arm_msgs", {"msg/Joint.msg": "string name\nfloat64 angle\n"})
    _package(
        tmp_path,
        "arm_control",
        {
            "srv/Home.srv": "bool fast\n---\nbool success\nstring message\n",
            "action/MoveJoint.action": "arm_msgs/Joint target\nfloat64[] waypoints\n---\nint32 error_code\n---\n"
            "Progress progress\n",
            "msg/Progress.msg": "float32 done\n",
        },
    )
    return tmp_path


def test_a_folder_of_packages_gives_services_and_actions(robot_pkgs: Path) -> None:
    types = load_types(paths=[robot_pkgs])
    home = types.service("arm_control/srv/Home")
    assert (home.request, home.response) == ("arm_control/srv/Home_Request", "arm_control/srv/Home_Response")
    assert [f.name for f in types.fields(home.response)] == ["success", "message"]
    move = types.action("arm_control/MoveJoint")  # pkg/Name form
    assert move.name == "arm_control/action/MoveJoint"
    # a package-relative type in an .action file is the package's message, as rosidl reads it
    assert types.field_path(move.feedback, "progress.done").base == "float32"
    assert types.field_path(move.goal, "target.angle").ros_type_text == "float64"
    waypoints = types.field_path(move.goal, "waypoints")
    assert (waypoints.is_array, waypoints.base, waypoints.ros_type_text) == (True, "float64", "float64[]")
    # messages made from defaults serialize and read back
    goal = types.default(move.goal)
    goal.waypoints = np.array([0.5, 1.0])
    back = types.store.deserialize_cdr(types.store.serialize_cdr(goal, move.goal), move.goal)
    assert list(back.waypoints) == [0.5, 1.0] and back.target.name == ""


def test_package_xml_names_the_package(tmp_path: Path) -> None:
    folder = _package(tmp_path, "checkout-dir", {"srv/Ping.srv": "---\n"}, manifest_name="ping_srvs")
    types = load_types(paths=[folder])
    assert types.service("ping_srvs/srv/Ping").request == "ping_srvs/srv/Ping_Request"


def test_unknown_names_say_what_exists(robot_pkgs: Path) -> None:
    types = load_types(paths=[robot_pkgs])
    with pytest.raises(UnknownInterface, match="did you mean arm_control/action/MoveJoint"):
        types.action("arm_control/action/MoveJonit")
    with pytest.raises(UnknownInterface, match="no package 'nav2_msgs' was found"):
        types.action("nav2_msgs/action/NavigateToPose")
    with pytest.raises(UnknownInterface, match="arm_control has no such service"):
        types.service("arm_control/srv/MoveJoint")
    with pytest.raises(
        FieldError, match=r"pose has no field 'positon'; its fields: position \(geometry_msgs/msg/Point\)"
    ):
        types.field_path("geometry_msgs/msg/PoseStamped", "pose.positon.x")
    with pytest.raises(FieldError, match="is float64: it has no field 'y'"):
        types.field_path("geometry_msgs/msg/PoseStamped", "pose.position.x.y")


def test_environment_folders_are_read_when_first_used(robot_pkgs: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    (robot_pkgs / "broken_msgs" / "msg").mkdir(parents=True)
    (robot_pkgs / "broken_msgs" / "msg" / "Bad.msg").write_text("int32 = oops\n")
    monkeypatch.setenv("COSTBT_INTERFACE_PATH", str(robot_pkgs))
    types = load_types()  # the broken package is not read: nothing uses it
    assert types.action("arm_control/action/MoveJoint").goal == "arm_control/action/MoveJoint_Goal"
    with pytest.raises(DiagnosticError) as info:
        types.message_name("broken_msgs/msg/Bad")
    assert info.value.diagnostics[0].code == "ROS002"


def test_a_sourced_ros_workspace_is_read(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    share = tmp_path / "install" / "share"
    _package(share, "std_srvs", {"srv/Trigger.srv": "---\nbool success\nstring message\n"})
    monkeypatch.setenv("AMENT_PREFIX_PATH", f"{tmp_path / 'install'}:{tmp_path / 'gone'}")
    types = load_types()
    assert types.service("std_srvs/srv/Trigger").response == "std_srvs/srv/Trigger_Response"
    assert "std_srvs" in types.packages()


def test_ros005_and_ros001_and_ros006(tmp_path: Path) -> None:
    bad = _package(tmp_path, "bad_srvs", {"srv/Three.srv": "int8 a\n---\nint8 b\n---\nint8 c\n"})
    with pytest.raises(DiagnosticError) as info:
        load_types(paths=[bad]).service("bad_srvs/srv/Three")
    assert [render_concise(d) for d in info.value.diagnostics] == [
        f"{bad}/srv/Three.srv:4:1: error[ROS005]: a third section: a service has request --- response"
    ]
    with pytest.raises(DiagnosticError) as info:
        load_types(paths=[tmp_path / "nowhere"])
    assert info.value.diagnostics[0].code == "ROS001"
    clash = _package(tmp_path / "x", "std_msgs", {"msg/String.msg": "int32 data\n"})
    with pytest.raises(DiagnosticError) as info:
        load_types(paths=[clash])
    assert info.value.diagnostics[0].code == "ROS006"


@pytest.mark.parametrize("distro", ["humble", "jazzy"])
def test_type_hashes_are_rosidls(tmp_path: Path, distro: str) -> None:
    folder = _package(tmp_path, "example_interfaces", {"srv/AddTwoInts.srv": "int64 a\nint64 b\n---\nint64 sum\n"})
    types = load_types(distro=distro, paths=[folder])
    assert {name: types.type_hash(name) for name in ROSIDL_HASHES} == ROSIDL_HASHES
    assert types.type_hash("costbt_interfaces/action/ExecuteTask").startswith("RIHS01_")


def test_an_actions_derived_types_hash_as_rosidls(tmp_path: Path) -> None:
    """The derived SendGoal response and GetResult request depend only on their name and rosidl's fields.

    Checked against the hashes rosidl generated for an action ``roomie_msgs/action/PerformTask``.
    """
    folder = _package(tmp_path, "roomie_msgs", {"action/PerformTask.action": "int32 a\n---\nint32 b\n---\nint32 c\n"})
    types = load_types(paths=[folder])
    assert types.type_hash("roomie_msgs/action/PerformTask_SendGoal_Response") == (
        "RIHS01_6303a074a702581dbb8f3d9e5b0eb820c4c78235a3cc511afb4fb8275b747cb5"
    )
    assert types.type_hash("roomie_msgs/action/PerformTask_GetResult_Request") == (
        "RIHS01_faa3b22cc7002050bd2663ddbffb5575693127bff6fd4844136b05c7f401f9df"
    )


@pytest.mark.parametrize("distro", ["humble", "jazzy"])
def test_every_store_message_has_a_default_that_serializes(distro: str) -> None:
    types = load_types(distro=distro)
    for name in sorted(types.store.fielddefs):
        message = types.default(name)
        data = types.store.serialize_cdr(message, name)
        assert types.store.deserialize_cdr(data, name).__msgtype__ == name


def test_std_srvs_come_with_costbt_and_a_workspace_overrides_them(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.delenv("AMENT_PREFIX_PATH", raising=False)
    types = load_types()
    assert [f.name for f in types.fields(types.service("std_srvs/srv/Trigger").response)] == ["success", "message"]
    assert [f.name for f in types.fields(types.service("std_srvs/SetBool").request)] == ["data"]
    assert types.service("std_srvs/srv/Empty").request == "std_srvs/srv/Empty_Request"
    share = tmp_path / "install" / "share"
    _package(share, "std_srvs", {"srv/Trigger.srv": "---\nbool success\nstring message\nint32 extra\n"})
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(tmp_path / "install"))
    overridden = load_types()
    assert [f.name for f in overridden.fields("std_srvs/srv/Trigger_Response")] == ["success", "message", "extra"]
