<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>bob_bringup</name>
  <version>0.1.0</version>
  <description>Launch files of the BoB fleet (fleet.launch.py) and of one buoy's lifecycle agent (buoy.launch.py), and fleet.rviz.</description>
  <maintainer email="bob@example.org">BoB team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>lifecycle_msgs</exec_depend>
  <exec_depend>bob_interfaces</exec_depend>
  <exec_depend>bob_agent</exec_depend>
  <exec_depend>bob_buoy</exec_depend>
  <exec_depend>bob_target</exec_depend>
  <exec_depend>bob_metrics</exec_depend>
  <exec_depend>bob_sim</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
