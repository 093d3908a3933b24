# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
rip_core: what every node of the RIP stack is built from, beside the contract (rip_msgs).

`runtime` (every node's main loop: build, start, spin, finish, clean shutdown), `params`
(parameters described once as dataclass fields, declared with descriptors), `transport`
(rclpy.init with the stack's DDS transport: loopback UDP only), `scheduling` (SCHED_FIFO and
CPU affinity where permitted) and `display` (the display copy of joint_states for viewers).
`params` and `scheduling` import no rclpy, so the pure cores may use them.
"""
