<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>costbt_interfaces</name>
  <version>0.1.0</version>
  <description>Interfaces between costbt (cost-based behavior trees) and ROS 2: the ExecuteTask action (a robot task), the ExecuteTree action (start, watch and cancel a tree) and the HumanIntention message.</description>
  <maintainer email="costbt@costbt.dev">costbt</maintainer>
  <license>MIT</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>

  <depend>builtin_interfaces</depend>
  <depend>action_msgs</depend>

  <exec_depend>rosidl_default_runtime</exec_depend>

  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
