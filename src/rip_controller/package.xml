<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>rip_controller</name>
  <version>0.1.0</version>
  <description>References, the filtered error and condition (18), the exact law (20), the adaptive neural law (31), discrete LQR, swing-up, online plant model, state predictor, mode supervisor, the headless closed loop and the reference carry; the reference and controller nodes.</description>
  <maintainer email="maintainers@rip-stack.invalid">RIP stack maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rip_core</exec_depend>
  <exec_depend>rip_model</exec_depend>
  <exec_depend>rip_msgs</exec_depend>
  <exec_depend>rip_sim</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
