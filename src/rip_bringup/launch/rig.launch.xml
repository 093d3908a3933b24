<?xml version="1.0"?>
<!-- The rig set, as `rip launch rig` starts it: the DAQ driver (rip_driver) in place of the
     plant, reference and controller (rip_controller), all in /rip, each with the set's
     parameter file (250 Hz, backend nidaqmx: the NI card). For the simulated DAQ behind the
     same driver, give a copy of rig.yaml with `backend: sim` as params_file.
     tests/test_launch_files.py checks these nodes and the file against the plan of
     `rip launch rig` (rip_bringup.launch.NODE_SETS).
     Any node that ends (a refused configuration: exit 2; no card; a crash) ends the launch
     (on_exit="shutdown"), and the others stop with zero torque, as `rip launch` does.
     ros2 launch rip_bringup rig.launch.xml [params_file:=/path/to/your.yaml] -->
<launch>
  <arg name="params_file" default="$(find-pkg-share rip_bringup)/params/rig.yaml"
       description="ros__parameters YAML for the driver, reference and controller"/>
  <node pkg="rip_driver" exec="daq_driver" name="driver" namespace="/rip" output="screen"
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
