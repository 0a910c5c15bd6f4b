"""costbt-example-nodes: an example node package for costbt (BehaviorTree.CPP v4 trees in Python).

Installed with pip, its entry point (group ``costbt_dsl.nodes``) makes every ``costbt`` command load
these node types. From Python::

    from costbt_dsl import Factory
    import costbt_example_nodes

    factory = Factory()
    costbt_example_nodes.register(factory)   # or factory.load_nodes("costbt_example_nodes")
"""

from __future__ import annotations

from costbt_example_nodes.nodes import (
    BATTERY_OK_PORTS,
    KNOWN_OBJECTS,
    DetectObject,
    Dock,
    NavigateTo,
    RateController,
    battery_ok,
    format_pose,
    parse_pose,
    register,
)

__version__ = "0.1.0"

#: The node IDs this package registers.
NODE_IDS = ("BatteryOk", "DetectObject", "Dock", "NavigateTo", "RateController")

__all__ = [
    "BATTERY_OK_PORTS",
    "KNOWN_OBJECTS",
    "NODE_IDS",
    "DetectObject",
    "Dock",
    "NavigateTo",
    "RateController",
    "__version__",
    "battery_ok",
    "format_pose",
    "parse_pose",
    "register",
]
