"""``costbt ros2 interface list|show`` and the field defaults they rest on."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from costbt_backends.ros2.interface_show import describe, list_interfaces
from costbt_backends.ros2.interfaces import UnknownInterface, load_types
from costbt_dsl.cli.ros2_interface import interface_app


@pytest.fixture()
def pkgs(tmp_path: Path) -> Path:
    folder = tmp_path / "demo_srvs"
    (folder / "srv").mkdir(parents=True)
    (folder / "srv" / "Move.srv").write_text('float64 x\nstring frame "map"\nint32[] ids [1, 2]\n---\nbool ok\n')
    return tmp_path


def test_show_lists_every_field_by_dotted_path() -> None:
    text = describe(load_types(), "geometry_msgs/PoseStamped")
    lines = text.splitlines()
    assert lines[0].startswith("geometry_msgs/msg/PoseStamped (message, RIHS01_")
    assert "  pose.position.x       float64" in lines
    assert "  header.frame_id       string" in lines


def test_show_an_action_by_section() -> None:
    text = describe(load_types(), "costbt_interfaces/action/ExecuteTask")
    assert "goal: costbt_interfaces/action/ExecuteTask_Goal" in text
    assert "  parameters   costbt_interfaces/msg/KeyValue[]" in text
    assert "feedback: costbt_interfaces/action/ExecuteTask_Feedback" in text


def test_unknown_name_has_close_matches() -> None:
    with pytest.raises(UnknownInterface, match="did you mean costbt_interfaces/action/ExecuteTask"):
        describe(load_types(), "costbt_interfaces/ExecuteTsk")


def test_written_defaults_are_the_message_defaults(pkgs: Path) -> None:
    types = load_types(paths=[pkgs])
    request = types.default(types.service("demo_srvs/srv/Move").request)
    assert (request.x, request.frame, list(request.ids)) == (0.0, "map", [1, 2])
    assert types.default("geometry_msgs/msg/Quaternion").w == 1.0  # ROS 2's identity rotation


def test_list_packages_and_one_package(pkgs: Path) -> None:
    types = load_types(paths=[pkgs])
    assert "demo_srvs  (interface files)" in list_interfaces(types).splitlines()
    assert list_interfaces(types, "demo_srvs") == "demo_srvs/srv/Move\n"
    with pytest.raises(UnknownInterface):
        list_interfaces(types, "no_such_pkg")


def test_the_cli(pkgs: Path) -> None:
    runner = CliRunner()
    shown = runner.invoke(interface_app, ["show", "demo_srvs/Move", "--interfaces", str(pkgs)])
    assert shown.exit_code == 0, shown.output
    assert "request: demo_srvs/srv/Move_Request" in shown.output
    missing = runner.invoke(interface_app, ["show", "demo_srvs/Mvoe", "--interfaces", str(pkgs)])
    assert missing.exit_code == 1
    assert "did you mean demo_srvs/srv/Move" in missing.output
    bad = runner.invoke(interface_app, ["list", "--interfaces", str(pkgs / "nowhere")])
    assert bad.exit_code == 1
    assert "error[ROS001]: the interface folder" in bad.output
