# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
rip_sim: the Furuta pendulum plant model (pure core) and the simulated plant node.

Only `rip_sim.plant_node` imports rclpy; everything else is numbers in, numbers out.
"""
