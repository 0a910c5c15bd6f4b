cmake_minimum_required(VERSION 3.8)
project(nav2_msgs)

# The subset of Nav2's nav2_msgs (Humble) that costbt's Nav2 example uses. costbt reads these files
# at run time without ROS; with a ROS workspace sourced, prefer the real nav2_msgs of your distro.
find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(geometry_msgs REQUIRED)
find_package(nav_msgs REQUIRED)
find_package(std_msgs REQUIRED)
find_package(action_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "action/ComputePathToPose.action"
  "action/FollowPath.action"
  "action/Spin.action"
  "action/Wait.action"
  "action/BackUp.action"
  "action/NavigateToPose.action"
  "srv/ClearEntireCostmap.srv"
  DEPENDENCIES builtin_interfaces geometry_msgs nav_msgs std_msgs action_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
