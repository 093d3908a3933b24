<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>rip_bringup</name>
  <version>0.1.0</version>
  <description>The rip command, one module per verb (node sets and their processes, parameter tools, scenarios and sweeps, bags, the rig, identification), the node registry, the pre-start checks and the generated reference pages; parameter and launch files.</description>
  <maintainer email="maintainers@rip-stack.invalid">RIP stack maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rip_bag</exec_depend>
  <exec_depend>rip_controller</exec_depend>
  <exec_depend>rip_core</exec_depend>
  <exec_depend>rip_driver</exec_depend>
  <exec_depend>rip_ident</exec_depend>
  <exec_depend>rip_live</exec_depend>
  <exec_depend>rip_model</exec_depend>
  <exec_depend>rip_msgs</exec_depend>
  <exec_depend>rip_studies</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
