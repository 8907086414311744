<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>bob_sim</name>
  <version>0.1.0</version>
  <description>BoB world kinematics and sensing, the batch simulator, scenarios and experiments.</description>
  <maintainer email="bob@example.org">BoB team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-pil</exec_depend>
  <exec_depend>python3-dask</exec_depend>
  <exec_depend>python3-distributed</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <!-- rosbags (bag writing and reading) is on PyPI only: rosdep's pip key -->
  <exec_depend>python3-rosbags-pip</exec_depend>
  <exec_depend>bob_interfaces</exec_depend>
  <exec_depend>bob_agent</exec_depend>
  <exec_depend>bob_target</exec_depend>
  <exec_depend>bob_metrics</exec_depend>
  <!-- the buoys' hardware boundary in the loop (engine/chain, world/drivers) -->
  <exec_depend>bob_buoy</exec_depend>
  <!-- the simulated drivers of a buoy (ros/buoy_host): NavSatFix, Imu, the GPS fault service -->
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
