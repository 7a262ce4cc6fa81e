<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>swarm_agent</name>
  <version>0.1.0</version>
  <description>One swarm-seek agent: distributed gradient estimation, consensus filters and formation/source-seeking control (the pure core in swarm_agent.core).</description>
  <maintainer email="maintainers@swarm-seek.invalid">swarm-seek maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>lifecycle_msgs</exec_depend>
  <exec_depend>swarm_msgs</exec_depend>
  <!-- the raw CDR codecs read each message type's IDL introspection (cdr_codec) -->
  <exec_depend>rosidl_parser</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-control-pip</exec_depend>
  <!-- python-control's H-infinity synthesis (quadrotors) calls slycot -->
  <exec_depend>python3-slycot-pip</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
