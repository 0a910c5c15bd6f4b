"""``--interfaces DIR`` on costbt run: the folders reach the type checks and the ros2 backend's types."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from test_ros2_ros_nodes_support import TEST_INTERFACES

from costbt_backends.ros2.backend import document_types
from costbt_dsl.loader import load

DOC = """<root BTCPP_format="4" main_tree_to_execute="Main" xmlns:costbt="https://costbt.dev/xml/1">
  <BehaviorTree ID="Main"><Add a="2" b="3" sum="{sum}"/></BehaviorTree>
  <costbt:RosNodes>
    <costbt:Service ID="Add" service_name="/add" type="costbt_test_interfaces/srv/AddTwoInts">
      <costbt:Input port="a" field="a"/><costbt:Input port="b" field="b"/><costbt:Output port="sum" field="sum"/>
    </costbt:Service>
  </costbt:RosNodes>
</root>
"""
SCRIPT = "leaves:\n  Add: [SUCCESS]\n"


def _costbt(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "costbt_dsl.cli", *args], capture_output=True, text=True, timeout=120)


def test_run_takes_the_interface_folders_the_document_does_not_name(tmp_path: Path) -> None:
    doc = tmp_path / "add.xml"
    doc.write_text(DOC)
    script = tmp_path / "add.script.yaml"
    script.write_text(SCRIPT)
    without = _costbt("run", str(doc), "--script", str(script))
    assert without.returncode == 1
    assert "error[ROS201]" in without.stderr and "costbt_test_interfaces" in without.stderr
    given = _costbt("run", str(doc), "--script", str(script), "--interfaces", str(TEST_INTERFACES))
    assert given.returncode == 0, given.stderr


def test_the_backends_types_include_the_folders(tmp_path: Path) -> None:
    doc = tmp_path / "add.xml"
    doc.write_text(DOC)
    loaded = load(str(doc), interfaces=(str(TEST_INTERFACES),))
    assert loaded.ok, loaded.diagnostics
    types = document_types(loaded, [str(TEST_INTERFACES)])
    assert types.service("costbt_test_interfaces/srv/AddTwoInts").response.endswith("AddTwoInts_Response")
