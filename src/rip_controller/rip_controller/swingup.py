"""Energy-based swing-up from hanging, with the arm kept near its centre.

Pendulum energy with the arm still (rip_sim.dynamics.pendulum_energy):
    E = 1/2 P4 q2'^2 + P5 (cos q2 - 1)      0 at upright rest, -2 P5 hanging at rest.
From the second row of eq. (1), the arm acceleration changes it at the rate
    E' = q2' (-P3 cos(q2) q1'' + P2 sin(q2) cos(q2) q1'^2 - P7 q2')
so an arm acceleration with the sign of (E - E_ref) q2' cos q2 pumps energy in while
E < E_ref and takes it out above. The swing-up commands the arm acceleration

    a_d = swing_gain (E - E_ref) q2' cos q2 - swing_arm_kp q1 - swing_arm_kd q1'

and realises it through the nominal model, u = (a_d - f1) / g1 (eq. 4), limited to
+-swing_u_max. Commanding the acceleration rather than the torque matters on a Furuta
pendulum: the swinging pendulum pushes the arm back through the P3 cos q2 coupling, and a
plain torque law lets the arm soak up the energy it pumps in. E_ref = swing_energy_margin
sits slightly above upright so the pendulum reaches the catch region despite friction. Hanging exactly at rest (q2' = 0)
gives no drive at all, so a resting pendulum gets a kick of half the swing torque limit.
"""

from __future__ import annotations

import math

from rip_controller.gains import ControllerParams
from rip_sim.dynamics import affine_terms, pendulum_energy

# A pendulum slower than RESTING_SPEED [rad/s] with energy below RESTING_ENERGY * P5
# (within about 18 degrees of hanging) counts as resting and gets the kick.
RESTING_SPEED = 0.05
RESTING_ENERGY = -1.95


def swing_up_torque(params: ControllerParams, state) -> float:
    """Arm torque [N m] of the energy swing-up for measured state (q1, q2, dq1, dq2)."""
    q1, q2, dq1, dq2 = state
    energy = pendulum_energy(params.model, q2, dq2)
    if abs(dq2) < RESTING_SPEED and energy < RESTING_ENERGY * params.model.P5:
        return 0.5 * params.swing_u_max
    arm_accel = (params.swing_gain * (energy - params.swing_energy_margin) * dq2 * math.cos(q2)
                 - params.swing_arm_kp * q1 - params.swing_arm_kd * dq1)
    f1, _, g1, _ = affine_terms(params.model, state)
    u = (arm_accel - f1) / g1
    return max(-params.swing_u_max, min(params.swing_u_max, u))
