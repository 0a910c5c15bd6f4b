"""``costbt run --backend ros2 --btlog``: the option reaches the ros2 backend through the run observer.

A tree of built-in nodes needs no ROS peer; the run still joins a DDS domain, so it gets the
isolation of ``tests/ros2/conftest.py``'s ``domain`` fixture (loopback only, a discovery tag of its
own, a domain id drawn from its range).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from btlog_reader import read_log

from tests.ros2.conftest import domain  # noqa: F401 - the fixture: a private loopback DDS domain per test

REPO = Path(__file__).resolve().parents[2]
COSTBT = str(Path(sys.executable).parent / "costbt")

TREE = """<root BTCPP_format="4" main_tree_to_execute="M">
  <BehaviorTree ID="M">
    <Sequence>
      <Sleep name="wait" msec="50"/>
      <AlwaysSuccess name="done"/>
    </Sequence>
  </BehaviorTree>
</root>
"""


def test_a_ros2_run_logs_in_wall_time(tmp_path: Path, domain: int) -> None:  # noqa: F811 - the imported fixture
    tree, btlog = tmp_path / "t.xml", tmp_path / "ros.btlog"
    tree.write_text(TREE, encoding="utf-8")
    done = subprocess.run(
        [COSTBT, "run", str(tree), "--backend", "ros2", "--btlog", str(btlog)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    log = read_log(btlog.read_bytes())
    pairs = [(uid, st) for _, uid, st in log.records]
    # wait RUNNING, Sequence RUNNING; later wait SUCCESS, done SUCCESS, both reset, Sequence SUCCESS then IDLE
    assert pairs == [(2, 1), (1, 1), (2, 2), (3, 2), (2, 0), (3, 0), (1, 2), (1, 0)]
    dts = [dt for dt, _, _ in log.records]
    assert dts == sorted(dts)
    assert dts[2] - dts[0] >= 50_000  # the Sleep's 50 ms, on the run's wall clock
