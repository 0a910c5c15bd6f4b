# The navigation goal for navigate_w_recovery.xml under the ros2 backend: written to the root
# blackboard before the first tick (a geometry_msgs/PoseStamped, as a mapping of its fields).
period: 0.01        # wall seconds per root tick (Nav2's bt_navigator ticks every 10 ms)
blackboard:
  goal:
    header: {frame_id: map}
    pose:
      position: {x: 2.0, y: 1.0, z: 0.0}
      orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
