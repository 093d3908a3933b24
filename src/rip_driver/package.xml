<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>rip_driver</name>
  <version>0.1.0</version>
  <description>The rig driver: NI-DAQmx and simulated DAQ backends (two quadrature encoders in, motor voltage out), sample clocks, the safety layer, bench sign checks; the daq_driver node.</description>
  <maintainer email="maintainers@rip-stack.invalid">RIP stack maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rip_core</exec_depend>
  <exec_depend>rip_model</exec_depend>
  <exec_depend>rip_msgs</exec_depend>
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
