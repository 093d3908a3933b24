<?xml version="1.0"?>
<!-- SPDX-FileCopyrightText: 2026 RIP stack maintainers
     SPDX-License-Identifier: Apache-2.0 -->
<!-- The rig set, as `rip launch rig` starts it: the DAQ driver (rip_driver) in place of the
     plant, reference and controller (rip_controller), all in /rip, each with the set's
     parameter file (250 Hz, backend nidaqmx: the NI card). For the simulated DAQ behind the
     same driver, give a copy of rig.yaml with `backend: sim` as params_file.
     tests/test_launch_files.py checks these nodes and the file against the plan of
     `rip launch rig` (rip_bringup.launch.NODE_SETS).
     Any node that ends (a refused configuration: exit 2; no card; a crash) ends the launch
     (on_exit="shutdown"), and the others stop with zero torque, as `rip launch` does.
     The loop's processes (the plant, reference and controller; not the driver, whose cycle
     thread has its own realtime_priority in the params file) schedule themselves by the
     three arguments below, as `rip launch` does (rip_core.scheduling.LoopScheduling): where
     the system refuses one, each node says so in one line and runs on without it.
     ros2 launch rip_bringup rig.launch.xml [params_file:=/path/to/your.yaml]
       [realtime_priority:=0] [cpus:=all] [cpu_latency_us:=-1] -->
<launch>
  <arg name="params_file" default="$(find-pkg-share rip_bringup)/params/rig.yaml"
       description="ros__parameters YAML for the driver, reference and controller"/>
  <arg name="realtime_priority" default="50"
       description="the loop's SCHED_FIFO priority: the controller runs one and the reference two below it (the driver's cycle thread has its own realtime_priority), 0: the default scheduler"/>
  <arg name="cpus" default="auto"
       description="CPUs of the loop's processes: auto (the last under SCHED_FIFO), all, or e.g. 1 or 0,1"/>
  <arg name="cpu_latency_us" default="0"
       description="CPU wake-up latency request of the loop's processes [us], -1: none"/>
  <node pkg="rip_driver" exec="daq_driver" name="driver" namespace="/rip" output="screen"
        on_exit="shutdown">
    <param from="$(var params_file)"/>
  </node>
  <node pkg="rip_controller" exec="reference" name="reference" namespace="/rip" output="screen"
        on_exit="shutdown">
    <param from="$(var params_file)"/>
    <param name="realtime_priority" value="$(var realtime_priority)"/>
    <param name="cpus" value="$(var cpus)"/>
    <param name="cpu_latency_us" value="$(var cpu_latency_us)"/>
  </node>
  <node pkg="rip_controller" exec="controller" name="controller" namespace="/rip" output="screen"
        on_exit="shutdown">
    <param from="$(var params_file)"/>
    <param name="realtime_priority" value="$(var realtime_priority)"/>
    <param name="cpus" value="$(var cpus)"/>
    <param name="cpu_latency_us" value="$(var cpu_latency_us)"/>
  </node>
</launch>
