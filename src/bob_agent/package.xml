<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>bob_agent</name>
  <version>0.1.0</version>
  <description>The BoB search-and-track strategy (pure) and the agent node.</description>
  <maintainer email="bob@example.org">BoB team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <!-- nav_msgs/Odometry: the pose input with pose_type:=odometry -->
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>lifecycle_msgs</exec_depend>
  <!-- rcl_interfaces/SetParametersResult: a configured lifecycle agent refuses parameter changes -->
  <exec_depend>rcl_interfaces</exec_depend>
  <!-- /clock, read by rclpy when the agent runs with use_sim_time -->
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>bob_interfaces</exec_depend>
  <!-- the inbox's rows are checked all at once (bob_agent.inbox) -->
  <exec_depend>python3-numpy</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
