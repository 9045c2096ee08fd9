cmake_minimum_required(VERSION 3.8)
project(paip_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)
find_package(action_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/TactileElement.msg"
  "msg/TactileArray.msg"
  "msg/ProximityArray.msg"
  "msg/InteractionObject.msg"
  "msg/ObjectArray.msg"
  "msg/MotionIntent.msg"
  "msg/PlannerStats.msg"
  "msg/EpisodeStatus.msg"
  "srv/LoadScenario.srv"
  "action/Reach.action"
  DEPENDENCIES builtin_interfaces std_msgs geometry_msgs action_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
