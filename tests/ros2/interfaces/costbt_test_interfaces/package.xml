<?xml version="1.0"?>
<package format="3">
  <name>costbt_test_interfaces</name>
  <version>0.0.1</version>
  <description>Interfaces the ros2 leaf tests serve and call (written for the tests).</description>
  <maintainer email="costbt@example.com">costbt</maintainer>
  <license>MIT</license>
  <buildtool_depend>ament_cmake</buildtool_depend>
  <depend>geometry_msgs</depend>
  <member_of_group>rosidl_interface_packages</member_of_group>
</package>
