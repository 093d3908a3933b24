<?xml version="1.0"?>
<!-- The simulated set, as `rip launch sim` starts it (real time): plant (rip_sim),
     reference and controller (rip_controller), all in /rip, each with the set's parameter
     file. tests/test_launch_files.py checks these nodes and the file against the plan of
     `rip launch sim` (rip_bringup.launch.NODE_SETS).
     Any node that ends (a refused configuration: exit 2; no card; a crash) ends the launch
     (on_exit="shutdown"), and the others stop with zero torque, as `rip launch` does.
     ros2 launch rip_bringup sim.launch.xml [params_file:=/path/to/your.yaml] -->
<launch>
  <arg name="params_file" default="$(find-pkg-share rip_bringup)/params/sim.yaml"
       description="ros__parameters YAML for the plant, reference and controller"/>
  <node pkg="rip_sim" exec="plant" name="plant" namespace="/rip" output="screen"
        on_exit="shutdown">
    <param from="$(var params_file)"/>
  </node>
  <node pkg="rip_controller" exec="reference" name="reference" namespace="/rip" output="screen"
        on_exit="shutdown">
    <param from="$(var params_file)"/>
  </node>
  <node pkg="rip_controller" exec="controller" name="controller" namespace="/rip" output="screen"
        on_exit="shutdown">
    <param from="$(var params_file)"/>
  </node>
</launch>
