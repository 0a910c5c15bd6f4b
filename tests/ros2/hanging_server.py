"""An ExecuteTask server whose goals run until canceled: a robot to kill mid-goal, for the liveliness test.

Run as ``python hanging_server.py`` with ``ROS_DOMAIN_ID``, ``CYCLONEDDS_URI`` and
``COSTBT_INTERFACES_DIR`` set; it prints ``ready`` once the server exists and ``running`` when a
goal starts, and serves until it is killed.
"""

from __future__ import annotations

import threading

from costbt_backends.ros2.action_server import ActionServer, ServerGoalHandle
from costbt_backends.ros2.node import Ros2Node


def main() -> None:
    """Serve ``/costbt/execute_task`` until killed; every goal runs until canceled."""
    node = Ros2Node("hanging")
    types = node.types

    def execute(handle: ServerGoalHandle) -> None:
        print("running", flush=True)
        handle.cancel_requested.wait()
        handle.canceled(types.message(types.execute_task.result, success=False, message="canceled"))

    ActionServer(node, "/costbt/execute_task", types.execute_task, execute)
    print("ready", flush=True)
    threading.Event().wait()


if __name__ == "__main__":
    main()
