<?xml version="1.0"?>
<package format="3">
  <name>std_srvs</name>
  <version>0.0.0</version>
  <description>std_srvs/srv/Trigger for costbt's interop tests (the definition ROS 2 ships).</description>
  <maintainer email="costbt@example.org">costbt</maintainer>
  <license>Apache-2.0</license>
</package>
