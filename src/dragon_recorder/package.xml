<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>dragon_recorder</name>
  <version>0.1.0</version>
  <description>The recorder node of the Bench Dragon graph and its rosbag2 bags: writing, repair after a kill, reading back.</description>
  <maintainer email="dragon@bench-dragon.dev">Bench Dragon team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>dragon_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>dragon_ros</exec_depend>
  <exec_depend>dragon_kinematics</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-ruamel.yaml</exec_depend>
  <!-- rosbags (bags without rosbag2) has no rosdep key: pinned in requirements.txt -->
  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
