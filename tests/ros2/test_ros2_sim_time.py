"""``use_sim_time``: the tree's clock follows ``/clock`` (rosgraph_msgs/msg/Clock), published here by a fake simulator.

The simulator publishes its time in steps, faster than real time (0.5 sim s per 5 ms) and slower
(0.0625 sim s per 10 ms); the tree's ticks, its trace times and a ``Sleep`` timer all follow
simulation time. No test asserts a wall-clock duration.
"""

from __future__ import annotations

import threading
from pathlib import Path
from typing import Any

import pytest
from ros2_waits import WAIT, MakeNode, wait_until

from costbt_backends.ros2 import Ros2Backend
from costbt_backends.ros2 import qos as ros_qos
from costbt_backends.ros2.interfaces import RosTypes
from costbt_backends.ros2.sim_clock import CLOCK_TYPE, SimClock
from costbt_dsl.backend import RunRequest
from costbt_dsl.diagnostics import DiagnosticError, render_concise
from costbt_dsl.loader import load
from costbt_dsl.runtime.runner import RunObserver, RunOptions
from costbt_dsl.runtime.status import SUCCESS

#: Absolute simulation time of the fake simulator's first message (tree time 0).
EPOCH = 1000.0


class Simulator:
    """Publishes /clock every ``wall`` seconds, ``step`` sim seconds further each time, per phase."""

    def __init__(self, node: Any, types: RosTypes, phases: list[tuple[float, float, float]]) -> None:
        """``phases``: (sim step, wall seconds between messages, sim time (from EPOCH) the phase ends at)."""
        self.types = types
        self.publisher = node.publisher("/clock", CLOCK_TYPE, ros_qos.Profile(depth=1))
        self.phases = phases
        self.stop = threading.Event()
        self.now = 0.0
        self.thread = threading.Thread(target=self._run, daemon=True)

    def publish(self, t: float) -> None:
        total = round((EPOCH + t) * 1e9)
        stamp = self.types.message("builtin_interfaces/msg/Time", sec=total // 10**9, nanosec=total % 10**9)
        self.publisher.publish(self.types.message(CLOCK_TYPE, clock=stamp))

    def _run(self) -> None:
        while self.publisher.matched() == 0 and not self.stop.wait(0.005):  # time stands until a reader is there
            self.publish(0.0)
        for step, wall, end in self.phases:
            while self.now < end and not self.stop.wait(wall):
                self.now = round(self.now + step, 9)
                self.publish(self.now)
        while not self.stop.wait(0.01):  # then on, fast, so that a run that went wrong still ends (--ticks)
            self.now = round(self.now + 1.0, 9)
            self.publish(self.now)

    def start(self) -> Simulator:
        self.thread.start()
        return self

    def close(self) -> None:
        self.stop.set()
        self.thread.join(WAIT)


def test_sim_clock_reads_sim_time_from_the_first_message(make_node: MakeNode, types: RosTypes) -> None:
    warnings: list[str] = []
    clock = SimClock(make_node("tree", warn=warnings.append))
    sim = Simulator(make_node("sim"), types, [])
    assert clock.now() == 0.0 and not clock.started
    assert wait_until(lambda: sim.publisher.matched() > 0)
    sim.publish(0.0)
    assert clock.wait_started(WAIT)
    assert clock.epoch == EPOCH
    sim.publish(2.5)
    assert clock.wait_until(2.5)
    assert clock.now() == 2.5
    sim.publish(1.0)  # back in time: ignored with one warning
    sim.publish(0.5)
    sim.publish(3.0)
    assert clock.wait_until(3.0)
    assert clock.now() == 3.0
    assert len(warnings) == 1 and "ignored time going back" in warnings[0]


class Ticks(RunObserver):
    """Records each root tick's (tick, time)."""

    def __init__(self) -> None:
        self.ticks: list[tuple[int, float]] = []

    def on_tick(self, tick: int, time: float) -> None:
        self.ticks.append((tick, time))


SLEEPER = """<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sleep msec="4500"/>
  </BehaviorTree>
</root>
"""


def _loaded(tmp_path: Path) -> Any:
    path = tmp_path / "sleeper.xml"
    path.write_text(SLEEPER)
    loaded = load(str(path), known_leaves=Ros2Backend().leaf_names(RunRequest(RunOptions())))
    assert loaded.ok, loaded.diagnostics
    return loaded


def _request(**extra: object) -> RunRequest:
    return RunRequest(
        RunOptions(ticks=20, until_done=True, period=1.0),
        extra={"ros_args": ["-p", "use_sim_time:=true"], "answer_timeout": 0.1, "discovery_grace": 0.0, **extra},
    )


def test_ticks_and_timers_follow_sim_time_faster_and_slower_than_real_time(
    tmp_path: Path, make_node: MakeNode, types: RosTypes
) -> None:
    # 0 → 2 s at 100x real time, then 2 → 12 s at 1/6.4 of real time
    sim = Simulator(make_node("sim"), types, [(0.5, 0.005, 2.0), (0.0625, 0.01, 12.0)]).start()
    observer = Ticks()
    try:
        outcome = Ros2Backend().run(_loaded(tmp_path), _request(), observer)
    finally:
        sim.close()
    assert outcome.status == SUCCESS
    times = [t for _, t in observer.ticks]
    assert times == sorted(times) and times[0] <= 0.5, observer.ticks  # tree time 0 when the tree was built
    # one tick per sim second: a tick's time is read as it is called, before its pacing wait, so
    # tick k (k > 1) is called when tick k - 1 ended, at (k - 2) sim s at the earliest
    for k, t in observer.ticks[1:]:
        assert k - 2 <= t <= k - 1 + 0.5, observer.ticks
    # Sleep(4.5 s) on sim time: it cannot end before 4.5 sim s (nor many ticks after)
    assert 6 <= len(observer.ticks) <= 8 and times[-1] >= 4.5, observer.ticks


def test_no_clock_is_a_located_error(tmp_path: Path, domain: int) -> None:
    with pytest.raises(DiagnosticError) as info:
        Ros2Backend().run(_loaded(tmp_path), _request(clock_timeout=0.2))
    assert [render_concise(d) for d in info.value.diagnostics] == [
        "/clock:1:1: error[ROS103]: use_sim_time is true but no rosgraph_msgs/msg/Clock came on /clock within "
        "0.2 s (is the simulator or `ros2 bag play --clock` running on this ROS_DOMAIN_ID?)"
    ]


def test_the_clock_topic_is_remapped_like_any_name(tmp_path: Path, make_node: MakeNode, types: RosTypes) -> None:
    sim_node = make_node("sim", namespace="/sim", remappings=[("/clock", "clock")])  # publishes /sim/clock
    sim = Simulator(sim_node, types, [(0.05, 0.005, 60.0)]).start()  # 10x real time
    observer = Ticks()
    try:
        request = _request()
        request.extra["ros_args"] = ["-p", "use_sim_time:=true", "-r", "/clock:=/sim/clock"]
        outcome = Ros2Backend().run(_loaded(tmp_path), request, observer)
    finally:
        sim.close()
    assert outcome.status == SUCCESS
    assert 6 <= len(observer.ticks) <= 8 and observer.ticks[-1][1] >= 4.5, observer.ticks
