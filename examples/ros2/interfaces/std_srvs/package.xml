<?xml version="1.0"?>
<!-- std_srvs' Trigger service, for examples/ros2/declared_leaves.* (rosbags' type stores hold messages only). -->
<package format="3">
  <name>std_srvs</name>
  <version>0.0.0</version>
  <description>Trigger, for costbt's declared-leaves example</description>
  <maintainer email="costbt@example.org">costbt</maintainer>
  <license>Apache-2.0</license>
</package>
