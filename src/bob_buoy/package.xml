<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>bob_buoy</name>
  <version>0.1.0</version>
  <description>A buoy's hardware boundary: the GPS bridge (NavSatFix to the agent's pose), the sensor bridge
  (body-frame contacts to detections), the drive bridge (map-frame cmd_vel to a body-frame Twist) and the
  safety gate between agent and drive (emergency stop, operator hold, stale pose, geofence, return to point).</description>
  <maintainer email="bob@example.org">BoB team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>bob_interfaces</exec_depend>
  <!-- WGS84 geodetic <-> local east/north (bob_buoy.geodesy) -->
  <exec_depend>python3-pymap3d</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
