"""An ExecuteTask server that succeeds every goal: another process's robot, for the isolation tests.

Run as ``python foreign_server.py`` with ``ROS_DOMAIN_ID``, ``CYCLONEDDS_URI`` and
``COSTBT_INTERFACES_DIR`` set (the ``domain`` fixture sets them); it prints ``ready`` once the server
exists and serves until its standard input closes.
"""

from __future__ import annotations

import sys

from costbt_backends.ros2.action_server import ActionServer, ServerGoalHandle
from costbt_backends.ros2.node import Ros2Node


def main() -> None:
    """Serve ``/costbt/execute_task`` until stdin closes."""
    node = Ros2Node("foreign")
    types = node.types

    def execute(handle: ServerGoalHandle) -> None:
        handle.succeed(types.message(types.execute_task.result, success=True, message="foreign robot"))

    try:
        ActionServer(node, "/costbt/execute_task", types.execute_task, execute)
        print("ready", flush=True)
        sys.stdin.read()
    finally:
        node.close()


if __name__ == "__main__":
    main()
