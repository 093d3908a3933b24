<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>rip_studies</name>
  <version>0.1.0</version>
  <description>Studies of runs, headless or recorded: the paper's scenarios and floors, metrics and figures, the robustness sweep (plan, runs, engines on a process pool or Dask, statistics), identification comparisons, recorded runs and their rerun.</description>
  <maintainer email="maintainers@rip-stack.invalid">RIP stack maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rip_bag</exec_depend>
  <exec_depend>rip_controller</exec_depend>
  <exec_depend>rip_core</exec_depend>
  <exec_depend>rip_ident</exec_depend>
  <exec_depend>rip_model</exec_depend>
  <exec_depend>rip_msgs</exec_depend>
  <exec_depend>rip_sim</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
