cmake_minimum_required(VERSION 3.16)
project(dragon_msgs)

include(cmake/relocate_wheel_targets.cmake)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(geometry_msgs REQUIRED)
find_package(nav_msgs REQUIRED)
find_package(std_msgs REQUIRED)
find_package(action_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/ArcSegment.msg"
  "msg/BenchContact.msg"
  "msg/ContactArray.msg"
  "msg/ContactEvent.msg"
  "msg/DragonState.msg"
  "msg/PathPiece.msg"
  "msg/TurnaroundPlan.msg"
  "srv/CoilInLimit.srv"
  "srv/FirstContact.srv"
  "srv/GetState.srv"
  "srv/GetStateTable.srv"
  "srv/MaxHeadSpeed.srv"
  "srv/PathHeadSpeed.srv"
  "srv/PlanTurnaround.srv"
  "srv/SearchPitch.srv"
  "srv/SetPath.srv"
  "action/OptimizeTurnaround.action"
  DEPENDENCIES builtin_interfaces geometry_msgs nav_msgs std_msgs action_msgs
)

# After every find_package (rosidl_generate_interfaces finds more packages itself).
dragon_relocate_wheel_targets()

ament_export_dependencies(rosidl_default_runtime)
ament_package()
