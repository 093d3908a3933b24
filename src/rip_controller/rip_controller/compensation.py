# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Feed-forward of the rig's torque losses: the motor dead-zone and the arm's Coulomb friction.

The laws compute the torque u [N m] the paper's model needs. A rig loses part of it: a
dead-zone d [N m] (commands smaller than d give nothing, larger ones lose d) and the arm's
dry friction c [N m] against its motion. With identified values (`rip ident fit`, or the
rig's data sheet), or c as the online model estimates it (rip_controller.online_model;
the supervisor's choice), the command sent is

    u_f    = u + c [tanh(q1' / v_s) + (1 - |tanh(q1' / v_s)|) tanh(u / u_s)]
    u_sent = u_f + d tanh(u_f / u_s)

- c tanh(q1' / v_s): the kinetic friction, in the direction the arm moves (v_s =
  friction_velocity);
- c (1 - |tanh(q1' / v_s)|) tanh(u / u_s): an arm at rest gets the friction in the
  direction the law pushes, so that it breaks free at the torque the law asks for instead
  of the law's error winding up to the breakaway torque first (the stick-slip cycle);
- d tanh(u_f / u_s): the dead-zone's inverse of the torque the motor must give, u_f,
  smoothed over u_s = TORQUE_SCALE so that a command near zero does not toggle +-d.

The motor then gives u_f and the friction takes its part: the arm gets u.

Sign convention: u and q1' positive counter-clockwise seen from above (rip_model.dynamics).
With d = c = 0 the command is u, unchanged. The sum is clipped to +-limit.
"""

from __future__ import annotations

import math

from rip_core.jit import njit

TORQUE_SCALE = 0.005   # N m, u_s: the torque over which the dead-zone inverse turns on


@njit
def motor_torque(u, arm_velocity, coulomb, friction_velocity):
    """Return u_f of the module docstring [N m] for the law's u [N m], q1' [rad/s]."""
    if coulomb == 0.0 or not math.isfinite(u):
        return u
    moving = math.tanh(arm_velocity / friction_velocity)
    return u + coulomb * (moving + (1.0 - abs(moving)) * math.tanh(u / TORQUE_SCALE))


@njit
def compensated_torque(u, arm_velocity, coulomb, deadzone, friction_velocity, limit):
    """Return u_sent of the module docstring [N m] for the law's u [N m], q1' [rad/s]."""
    if (coulomb == 0.0 and deadzone == 0.0) or not math.isfinite(u):
        return u   # a non-finite u goes on to the supervisor's check
    motor = motor_torque(u, arm_velocity, coulomb, friction_velocity)
    sent = motor + deadzone * math.tanh(motor / TORQUE_SCALE)
    return max(-limit, min(limit, sent))
