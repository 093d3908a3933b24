"""
rip_live: the Foxglove live view of the RIP stack.

Core (no rclpy, no Foxglove): `scene` (the rig's primitives posed from the joint angles),
`views` (the JSON shapes and schemas the view's channels carry,
mirroring the ROS messages so one layout serves the live view and bags), `tuning` (the
view's parameter names <-> node and parameter), `bind` (the loopback rule), `render`
(matplotlib picture of the same primitives). Node: `live_node`.
"""
