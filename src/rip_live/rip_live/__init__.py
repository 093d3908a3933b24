# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
rip_live: the Foxglove live view of the RIP stack.

Core (no rclpy, no Foxglove): `scene` (the rig's primitives posed from the joint angles),
`views` (the JSON shapes and schemas the view's channels carry,
mirroring the ROS messages so one layout serves the live view and bags), `tuning` (the
view's parameter names <-> node and parameter), `bind` (the loopback rule). Node:
`live_node`. A matplotlib picture of the same primitives is a CLI tool:
rip_bringup.scene_figure.
"""
