<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>rip_model</name>
  <version>0.1.0</version>
  <description>The Furuta pendulum model the simulation, the driver, the controller and the identification share: parameters P1..P7, Lagrangian dynamics, the regressor linear in P, RK4, the encoder, the DC motor.</description>
  <maintainer email="maintainers@rip-stack.invalid">RIP stack maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rip_core</exec_depend>
  <exec_depend>rip_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
