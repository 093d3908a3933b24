"""
rip_msgs: the interface contract of the RIP stack, as code.

Topic names, joint names, node names, QoS profiles and the conversions between ROS messages
and the plain tuples the pure core works with, and (`cdr`) the messages' serialized
layouts, read without rclpy by the live view and bag analysis. Only standard interfaces are
used (sensor_msgs, std_msgs, trajectory_msgs, rosgraph_msgs, std_srvs), so nothing needs
compiling. `params` (parameter tables with descriptors) and `runtime` (every node's main
loop and clean shutdown) are shared by the stack's nodes; `display` is the display copy of
joint_states that the plant, the driver and the bag player publish for the live view;
`transport.init` is rclpy.init with the stack's DDS transport (loopback UDP only, see
there).
"""
