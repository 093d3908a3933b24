# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
rip_msgs: the interface contract of the RIP stack, as code.

Topic names, joint names, node names, QoS profiles and the conversions between ROS messages
and the plain tuples the pure core works with, and (`cdr`) the messages' serialized
layouts, read without rclpy by the live view and bag analysis. Only standard interfaces are
used (sensor_msgs, std_msgs, trajectory_msgs, rosgraph_msgs, std_srvs), so nothing needs
compiling. The node framework (runtime, parameters, transport) is in rip_core.
"""
