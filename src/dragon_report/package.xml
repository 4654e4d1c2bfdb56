<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>dragon_report</name>
  <version>0.1.0</version>
  <description>The Bench Dragon contest report from the pure cores: answers, contest tables (.xlsx, .csv), figures, animations, summary.md, the paper comparison, and dragon_answer.</description>
  <maintainer email="dragon@bench-dragon.dev">Bench Dragon team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>dragon_ros</exec_depend>
  <exec_depend>dragon_kinematics</exec_depend>
  <exec_depend>dragon_collision</exec_depend>
  <exec_depend>dragon_planner</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-pil</exec_depend>
  <exec_depend>python3-openpyxl</exec_depend>
  <exec_depend>python3-xlsxwriter</exec_depend>
  <!-- rustpy-xlsxwriter (the default table writer) has no rosdep key: pinned in requirements.txt -->
  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
