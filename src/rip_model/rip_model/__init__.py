# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
rip_model: the Furuta pendulum's model.

The one model the simulation, the driver, the controller and the identification share:
`params` (P1..P7 from the physical constants), `dynamics` (M, V, G of the Lagrangian and the
state derivative), `regressor` (the model linear in P, for identification), `integrate`
(RK4 with its step check), `encoder` (counts <-> angle) and `motor` (torque <-> armature
voltage). No rclpy.
"""
