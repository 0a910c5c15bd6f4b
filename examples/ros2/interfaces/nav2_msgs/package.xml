<?xml version="1.0"?>
<!-- Just enough of Nav2's nav2_msgs for examples/ros2/declared_leaves.*: the NavigateToPose action as Jazzy defines it. -->
<package format="3">
  <name>nav2_msgs</name>
  <version>0.0.0</version>
  <description>NavigateToPose, for costbt's declared-leaves example</description>
  <maintainer email="costbt@example.org">costbt</maintainer>
  <license>Apache-2.0</license>
</package>
