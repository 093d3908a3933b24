# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
rip_sim: the simulated plant: the sensor model, the headless plant, and the plant node.

The model itself (dynamics, RK4, parameters) is rip_model.

Only `rip_sim.plant_node` imports rclpy; everything else is numbers in, numbers out.
"""
