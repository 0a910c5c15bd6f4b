"""The node types of the example robot, and ``register(factory)``, the package's entry point.

Each kind of node the public API offers appears once:

========================  ===========================================  ==========================
ID                        what                                         written as
========================  ===========================================  ==========================
``BatteryOk``             the battery level is at least ``min_level``  a function (a condition)
``DetectObject``          looks up an object, writes its pose          a ``SyncActionNode``
``NavigateTo``            drives to a pose over time                   an ``AsyncActionNode``
``Dock``                  docks at a station, taking ``duration`` s    a ``StatefulActionNode``
``RateController``        ticks its child at most ``hz`` times a s     a ``DecoratorNode``
========================  ===========================================  ==========================

The robot is simulated (a table of known objects, a base that moves at ``speed``) so that the
example runs anywhere; in a real package these nodes would call the robot's drivers. Time always
comes from the tree's clock (``self.now()``, ``asyncio.sleep``), never from ``time.time()``: under
``costbt run`` (the dry-run backend) and a ``VirtualClock`` it is simulated time, so a two-second
docking takes no real time at all.
"""

from __future__ import annotations

import asyncio
import math
from collections.abc import Mapping

from costbt_dsl import (
    AsyncActionNode,
    DecoratorNode,
    Factory,
    InputPort,
    NodeStatus,
    OutputPort,
    StatefulActionNode,
    SyncActionNode,
    TreeNode,
)

__all__ = [
    "BATTERY_OK_PORTS",
    "KNOWN_OBJECTS",
    "Dock",
    "DetectObject",
    "NavigateTo",
    "RateController",
    "battery_ok",
    "format_pose",
    "parse_pose",
    "register",
]

#: What the simulated camera can see: object label → pose ``"x;y;theta"`` (metres, radians).
KNOWN_OBJECTS: Mapping[str, str] = {
    "charger": "2.0;1.5;0.0",
    "cup": "0.5;-0.3;0.0",
}


def parse_pose(text: str) -> tuple[float, float, float]:
    """``"x;y"`` or ``"x;y;theta"`` (BT.CPP's way of writing a pose in a port) as three floats."""
    parts = [p.strip() for p in str(text).split(";")]
    if len(parts) not in (2, 3):
        raise ValueError(f"a pose is 'x;y' or 'x;y;theta', not {text!r}")
    x, y, *rest = (float(p) for p in parts)
    return x, y, rest[0] if rest else 0.0


def format_pose(x: float, y: float, theta: float = 0.0) -> str:
    """A pose as ``parse_pose`` reads it, rounded to the millimetre."""
    return f"{x:.3f};{y:.3f};{theta:.3f}"


# ------------------------------------------------------------------------------------------------
# BatteryOk: a condition written as a plain function
# ------------------------------------------------------------------------------------------------

#: The ports of ``BatteryOk``: ``level`` reads the blackboard entry ``battery_level`` unless the
#: tree maps it elsewhere (``level="{other}"``).
BATTERY_OK_PORTS = (
    InputPort("level", float, default="{battery_level}", description="battery charge, 0..1"),
    InputPort("min_level", float, default=0.2, description="lowest acceptable charge, 0..1"),
)


def battery_ok(node: TreeNode) -> bool:
    """SUCCESS while the battery's charge is at least min_level."""
    level: float = node.get_input("level")
    minimum: float = node.get_input("min_level")
    return level >= minimum


# ------------------------------------------------------------------------------------------------
# DetectObject: a synchronous action with an output port and a registration parameter
# ------------------------------------------------------------------------------------------------


class DetectObject(SyncActionNode):
    """Look for an object by label; write its pose (FAILURE when it is not in view)."""

    provided_ports = (
        InputPort("label", str, description="what to look for"),
        OutputPort("pose", str, description="where it is, 'x;y;theta'"),
    )

    def setup(self, objects: Mapping[str, str] | None = None, **params: object) -> None:
        """``objects``: what the camera sees (a registration parameter; default :data:`KNOWN_OBJECTS`)."""
        self.objects: Mapping[str, str] = KNOWN_OBJECTS if objects is None else objects

    def tick(self) -> NodeStatus:
        label: str = self.get_input("label")
        pose = self.objects.get(label)
        if pose is None:
            return NodeStatus.FAILURE
        self.set_output("pose", pose)
        return NodeStatus.SUCCESS


# ------------------------------------------------------------------------------------------------
# NavigateTo: an asyncio action, cancelled when halted
# ------------------------------------------------------------------------------------------------


class NavigateTo(AsyncActionNode):
    """Drive the base to a goal pose at speed m/s, publishing the pose on the way."""

    #: Seconds between two pose updates.
    STEP = 0.1
    #: Distance to the goal under which the goal is reached, in metres.
    TOLERANCE = 1e-3

    provided_ports = (
        InputPort("goal", str, description="where to go, 'x;y;theta'"),
        InputPort("speed", float, default=1.0, description="m/s"),
        InputPort("start", str, default="{robot_pose}", description="where the robot is (origin when empty)"),
        OutputPort("pose", str, default="{robot_pose}", description="the robot's pose, updated while driving"),
        OutputPort("state", str, default="{nav_state}", description="driving, arrived or cancelled"),
    )

    async def run(self) -> NodeStatus:
        gx, gy, gtheta = parse_pose(self.get_input("goal"))
        x, y, theta = parse_pose(self.get_input("start", "0;0;0"))
        speed: float = self.get_input("speed")
        if speed <= 0:
            raise ValueError(f"speed must be > 0, got {speed}")
        self.set_output("state", "driving")
        last = self.now()
        try:
            while (remaining := math.hypot(gx - x, gy - y)) > self.TOLERANCE:
                await asyncio.sleep(self.STEP)  # on the tree's clock: simulated time under dry-run
                now = self.now()
                travelled = min(remaining, speed * (now - last))  # however long the sleep really took
                last = now
                x += (gx - x) * travelled / remaining
                y += (gy - y) * travelled / remaining
                self.set_output("pose", format_pose(x, y, theta))
        except asyncio.CancelledError:
            # Halted (a guard failed, the tree was halted): stop the base where it is, then let the
            # cancellation go on; the node goes IDLE.
            self.set_output("pose", format_pose(x, y, theta))
            self.set_output("state", "cancelled")
            raise
        self.set_output("pose", format_pose(gx, gy, gtheta))
        self.set_output("state", "arrived")
        return NodeStatus.SUCCESS


# ------------------------------------------------------------------------------------------------
# Dock: a stateful action (on_start / on_running / on_halted) timed with the tree's clock
# ------------------------------------------------------------------------------------------------


class Dock(StatefulActionNode):
    """Dock at a charging station; takes duration seconds."""

    provided_ports = (
        InputPort("station", str, description="the station's name"),
        InputPort("duration", float, default=2.0, description="seconds the docking manoeuvre takes"),
        OutputPort("docked", bool, default="{docked}", description="true once docked, false when halted"),
    )

    def setup(self, **params: object) -> None:
        self.started_at = 0.0
        self.duration = 0.0

    def on_start(self) -> NodeStatus:
        station: str = self.get_input("station")
        if not station:
            return NodeStatus.FAILURE
        self.duration = self.get_input("duration")
        self.started_at = self.now()
        self.set_output("docked", False)
        return NodeStatus.RUNNING

    def on_running(self) -> NodeStatus:
        if self.now() - self.started_at + 1e-9 < self.duration:
            return NodeStatus.RUNNING
        self.set_output("docked", True)
        return NodeStatus.SUCCESS

    def on_halted(self) -> None:
        # Back off the station: the robot is not docked.
        self.set_output("docked", False)


# ------------------------------------------------------------------------------------------------
# RateController: a custom decorator
# ------------------------------------------------------------------------------------------------


class RateController(DecoratorNode):
    """Tick the child at most hz times a second; in between, return its last status.

    An expensive check (a battery query, a perception call) guarded by a ``ReactiveSequence`` is
    ticked on every root tick; wrapped in ``RateController`` it runs at ``hz`` instead, and the
    sequence sees the last answer meanwhile. The first tick always ticks the child. The rate holds
    across activations (a reset does not make the child tick early); a halt forgets the last status.
    """

    provided_ports = (InputPort("hz", float, default=10.0, description="highest tick rate of the child, 1/s"),)

    def setup(self, **params: object) -> None:
        self.next_tick_at: float | None = None
        self.last: NodeStatus | None = None

    def tick(self) -> NodeStatus:
        hz: float = self.get_input("hz")
        if hz <= 0:
            raise ValueError(f"hz must be > 0, got {hz}")
        now = self.now()
        if self.last is None or self.next_tick_at is None or now + 1e-9 >= self.next_tick_at:
            self.next_tick_at = now + 1.0 / hz
            self.last = self.tick_child()
        return self.last

    def on_halted(self) -> None:
        self.last = None


# ------------------------------------------------------------------------------------------------
# The entry point
# ------------------------------------------------------------------------------------------------


def register(factory: Factory) -> None:
    """Register the package's node types (the ``costbt_dsl.nodes`` entry point calls this)."""
    factory.condition("BatteryOk", ports=BATTERY_OK_PORTS)(battery_ok)
    factory.register(DetectObject)
    factory.register(NavigateTo)
    factory.register(Dock)
    factory.register(RateController)
