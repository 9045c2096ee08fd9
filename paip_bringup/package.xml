<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>paip_bringup</name>
  <version>0.1.0</version>
  <description>Whole-graph runner, shared parameters, the paip command, the test harness and the experiments.</description>
  <maintainer email="paip@example.org">PaiP developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>paip_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>domain_coordinator</exec_depend>
  <!-- The whole-graph runner starts the node packages by executable name through the ament
       index; they exec_depend on paip_bringup (for params/node_main), so listing them here
       would make a dependency cycle. -->

  <test_depend>python3-pytest</test_depend>
  <test_depend>ruff</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
