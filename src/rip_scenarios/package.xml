<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>rip_scenarios</name>
  <version>0.1.0</version>
  <description>The headless closed-loop scenarios that reproduce the paper (set-ups, sensor profiles, floors), how they are run and judged, and the sweep's per-condition set-up and runs.</description>
  <maintainer email="maintainers@rip-stack.invalid">RIP stack maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rip_sim</exec_depend>
  <exec_depend>rip_controller</exec_depend>
  <exec_depend>rip_analysis</exec_depend>
  <exec_depend>rip_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
