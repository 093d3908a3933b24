# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Energy-based swing-up from hanging: the energy of the pendulum on a free arm, pumped by torque.

The arm angle q1 is cyclic, so with J(q2) = P1 + P2 sin^2 q2 the arm's momentum is
p1 = J q1' + P3 cos(q2) q2' and p1' = u - P6 q1'. The kinetic energy splits into p1^2 / (2 J)
and the pendulum's share on an arm that carries no momentum, with the inertia det M / J.
The pendulum energy of the swing-up, normalised by the gravity torque P5, is that share:
    e = det M / (2 J P5 f) q2'^2 + cos q2 - 1                                         [1]
0 at upright rest, -2 hanging at rest (f = 1 with the model's own scale; see below). Along
the motion (Lagrange's equations)
    P5 f e' = -b (u - P6 q1') - P7 q2'^2 + P2 sin(2 q2) q2' p1^2 / (2 J^2),  b = P3 cos(q2) q2' / J
so a torque with the sign of (e - e_ref) b pumps energy in while e < e_ref and takes it out
above. The swing-up commands

    u = swing_gain (e - e_ref) b - swing_arm_kp q1 - swing_arm_kd q1'

with e_ref = swing_energy_margin / P5 (plus the learnt offset below), limited to
+-swing_u_max. Torque goes into the pendulum's energy only: the arm is left free to answer
the pendulum's reaction, where a law that holds the arm still pays for that reaction out of
the torque limit (more than 1 N m on plants with P1 P4 close to P3^2, which then stall short
of upright). The pumping torque changes sign with b every half swing, so it does not wind
the arm's momentum up; the weak arm PD keeps the arm near its centre. Hanging exactly at rest
(q2' = 0) gives no drive at all, so a resting pendulum on a resting arm gets a kick of half
the swing torque limit (only then: a pendulum held still by an accelerating arm is not at
rest, and kicking it again would spin the arm up).

Robustness to the model (the apex correction): at q2 = 0 and pi the inertia in e is
P4 - P3^2 / P1, the model number most sensitive to errors in P (close to zero where P1 P4 is
close to P3^2), and it sets how fast the pendulum must pass the bottom to reach the top. It
can be observed: at an apex (q2' = 0) the normalised energy is cos(q2) - 1 whatever the
scale; at the bottom pass before it |q2'| is largest, v_b. A half swing that keeps its
energy satisfies v_b^2 / (2 w^2) - 2 = cos(apex) - 1, so each apex gives an estimate
    w^2 = v_b^2 / (2 (1 + cos apex))
and f = w_hat^2 / (P5 / (P4 - P3^2 / P1)) moves towards it by the fraction swing_apex_gain
(estimates outside OMEGA_SQ_RANGE times the model's value are ignored; swings that stay
within 60 degrees of hanging are too small to tell). Apexes short of the top raise the target
by swing_apex_gain (1 - cos apex); passing the top uncaught lowers it by the energy left.
With P5 +30 % and P4 -20 % the nominal scale stalls short of upright; the corrected one
reaches the catch window (tests).

The model: `torque` takes the plant model to work with (the supervisor passes its online
estimate, rip_controller.online_model; the nominal model when none is given).
"""

from __future__ import annotations

import math

import numpy as np

from rip_controller.gains import ControllerParams
from rip_controller.tracking import wrap_angle
from rip_core.jit import njit
from rip_model.params import PlantParams

# A pendulum slower than RESTING_SPEED [rad/s] with normalised energy below RESTING_ENERGY
# (within about 18 degrees of hanging), on an arm slower than RESTING_SPEED, counts as
# resting and gets the kick.
RESTING_SPEED = 0.05
RESTING_ENERGY = -1.95
# Apexes below this height above hanging (1 + cos apex) are too low to estimate w from;
# a reversal after a swing slower than MIN_SWING_SPEED [rad/s] is noise, not an apex.
MIN_APEX_HEIGHT = 0.5
MIN_SWING_SPEED = 1.0
OMEGA_SQ_RANGE = (0.1, 10.0)  # an apex's w^2 counts within these factors of the model's one
MIN_REDUCED_SHARE = 0.02      # floor of det M / (J P4) in the energy (a singular model) [1]
OFFSET_RANGE = (-0.5, 1.0)    # bounds of the learnt energy-target correction [1]


# SwingUp's state as one array (`swing_up_torque`)
OMEGA_FACTOR, BOTTOM_SPEED, LAST_SPEED, TARGET_OFFSET, LAST_ANGLE = range(5)


class SwingUp:
    """
    The swing-up law with its apex-corrected energy scale.

    `reset` restores the nominal scale; call `torque` once per control period.
    """

    def __init__(self, params: ControllerParams) -> None:
        self.state = np.zeros(5)
        self.reset(params)

    def reset(self, params: ControllerParams) -> None:
        reset_swing_up(self.state)

    def torque(self, params: ControllerParams, state, model: PlantParams | None = None) -> float:
        """
        Return the arm torque [N m] of the energy swing-up for the state (q1, q2, dq1, dq2).

        `model` (default params.model) is used for the plant.
        """
        model = params.model if model is None else model
        p = params
        return swing_up_torque(self.state, np.array(model.as_tuple()), p.swing_apex_gain,
                               p.swing_energy_margin, p.swing_gain, p.swing_arm_kp,
                               p.swing_arm_kd, p.swing_u_max, *(float(v) for v in state))


@njit
def reset_swing_up(swing):
    swing[OMEGA_FACTOR] = 1.0
    swing[BOTTOM_SPEED] = 0.0
    swing[LAST_SPEED] = 0.0
    swing[TARGET_OFFSET] = 0.0
    swing[LAST_ANGLE] = math.pi


@njit
def _bottom_inertia(P1, P3, P4):
    """P4 - P3^2 / P1: the pendulum's inertia about its joint on a free arm at q2 = 0 or pi."""
    return max(P4 - P3 * P3 / P1, MIN_REDUCED_SHARE * P4)


@njit
def _energy(swing, P4, P5, q2, dq2):
    return dq2 ** 2 / (2.0 * (swing[OMEGA_FACTOR] * P5 / P4)) + math.cos(q2) - 1.0


@njit
def _observe(swing, P4, P5, gain, q2, dq2):
    """Apply the apex and over-the-top corrections of the module docstring."""
    speed = abs(dq2)
    wrapped = wrap_angle(q2)
    last_angle = swing[LAST_ANGLE]
    if (last_angle * wrapped < 0.0 and abs(wrapped) < 0.5 * math.pi
            and abs(last_angle) < 0.5 * math.pi):   # went over the top uncaught
        swing[TARGET_OFFSET] = max(OFFSET_RANGE[0], swing[TARGET_OFFSET]
                                   - gain * _energy(swing, P4, P5, 0.0, dq2))
    swing[LAST_ANGLE] = wrapped
    if swing[LAST_SPEED] * dq2 < 0.0 and swing[BOTTOM_SPEED] > MIN_SWING_SPEED:   # an apex
        if abs(wrapped) < 0.5 * math.pi:   # short of the top by 1 - cos(apex)
            swing[TARGET_OFFSET] = min(OFFSET_RANGE[1], swing[TARGET_OFFSET]
                                       + gain * (1.0 - math.cos(q2)))
        height = 1.0 + math.cos(q2)
        if height >= MIN_APEX_HEIGHT:
            observed = swing[BOTTOM_SPEED] ** 2 / (2.0 * height) / (P5 / P4)
            if OMEGA_SQ_RANGE[0] <= observed <= OMEGA_SQ_RANGE[1]:
                swing[OMEGA_FACTOR] += gain * (observed - swing[OMEGA_FACTOR])
        swing[BOTTOM_SPEED] = 0.0
    else:
        swing[BOTTOM_SPEED] = max(swing[BOTTOM_SPEED], speed)
    if dq2 != 0.0:
        swing[LAST_SPEED] = dq2


@njit
def swing_up_torque(swing, model, apex_gain, energy_margin, swing_gain, arm_kp, arm_kd,
                    u_max, q1, q2, dq1, dq2):
    """SwingUp.torque on its state array `swing` with `model` = (P1, ..., P7)."""
    P1, P2, P3, P4, P5 = model[0], model[1], model[2], model[3], model[4]
    inertia = _bottom_inertia(P1, P3, P4)
    _observe(swing, inertia, P5, apex_gain, q2, dq2)
    c = math.cos(q2)
    arm_inertia = P1 + P2 * (1.0 - c * c)                        # J(q2)
    reduced = max(arm_inertia * P4 - (P3 * c) ** 2, MIN_REDUCED_SHARE * arm_inertia * P4)
    energy = 0.5 * reduced / arm_inertia * dq2 * dq2 / (swing[OMEGA_FACTOR] * P5) + c - 1.0
    if abs(dq2) < RESTING_SPEED and abs(dq1) < RESTING_SPEED and energy < RESTING_ENERGY:
        return 0.5 * u_max
    target = energy_margin / P5 + swing[TARGET_OFFSET]
    coupling = P3 * c * dq2 / arm_inertia                          # b: e' = -b u / P5 + ...
    u = swing_gain * (energy - target) * coupling - arm_kp * q1 - arm_kd * dq1
    return max(-u_max, min(u_max, u))
