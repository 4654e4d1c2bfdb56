<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>dragon_bringup</name>
  <version>0.1.0</version>
  <description>Start script (supervised node processes, no launch) and the main job of the Bench Dragon graph.</description>
  <maintainer email="dragon@bench-dragon.dev">Bench Dragon team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>dragon_msgs</exec_depend>
  <exec_depend>dragon_ros</exec_depend>
  <exec_depend>dragon_kinematics</exec_depend>
  <exec_depend>dragon_collision</exec_depend>
  <exec_depend>dragon_planner</exec_depend>
  <exec_depend>dragon_recorder</exec_depend>
  <exec_depend>dragon_report</exec_depend>
  <exec_depend>dragon_client</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
