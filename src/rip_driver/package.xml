<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>rip_driver</name>
  <version>0.1.0</version>
  <description>NI-DAQmx driver for the rig (two quadrature encoders in, motor voltage out), a simulated DAQ backend, and the safety layer.</description>
  <maintainer email="maintainers@rip-stack.invalid">RIP stack maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rip_core</exec_depend>
  <exec_depend>rip_msgs</exec_depend>
  <exec_depend>rip_sim</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <!-- the nidaqmx backend needs `pip install nidaqmx` (requirements.txt) and NI-DAQmx from ni.com -->

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
