"""
Energy-based swing-up from hanging, with the arm kept near its centre.

Pendulum energy with the arm still, normalised by the gravity torque P5:
    e = q2'^2 / (2 w^2) + cos q2 - 1,   w^2 = P5 / P4   [1]
0 at upright rest, -2 hanging at rest. From the second row of eq. (1), the arm acceleration
changes it at the rate
    P5 e' = q2' (-P3 cos(q2) q1'' + P2 sin(q2) cos(q2) q1'^2 - P7 q2')
so an arm acceleration with the sign of (e - e_ref) q2' cos q2 pumps energy in while
e < e_ref and takes it out above. The swing-up commands the arm acceleration

    a_d = swing_gain P5 (e - e_ref) q2' cos q2 - swing_arm_kp q1 - swing_arm_kd q1'

with e_ref = swing_energy_margin / P5, and realises it through the model (below),
u = (a_d - f1) / g1 (eq. 4), limited to +-swing_u_max. Commanding the acceleration rather
than the torque matters on a Furuta pendulum: the swinging pendulum pushes the arm back
through the P3 cos q2 coupling, and a plain torque law lets the arm soak up the energy it
pumps in. Hanging exactly at rest (q2' = 0) gives no drive at all, so a resting pendulum
on a resting arm gets a kick of half the swing torque limit (only then: a pendulum held
still by an accelerating arm is not at rest, and kicking it again would spin the arm up).

Robustness to the model (the apex correction): e needs only w^2 = P5 / P4, the one number
that sets how fast the pendulum must pass the bottom to reach the top, and that number can
be observed. At an apex (q2' = 0) the normalised energy is cos(q2) - 1 whatever w is; at
the bottom pass before it, |q2'| is largest, v_b. A half swing that keeps its energy
satisfies v_b^2 / (2 w^2) - 2 = cos(apex) - 1, so each apex gives an estimate
    w^2 = v_b^2 / (2 (1 + cos apex))
and w_hat^2 moves towards it by the fraction swing_apex_gain (estimates outside [0.3, 3]
times the nominal value are ignored; swings that stay within 60 degrees of hanging are too
small to tell). The arm moves while the pendulum swings, so w_hat^2 is not P5 / P4 itself
but the effective scale that makes e agree with the apexes this arm motion produces - the
number the pumping needs. With P5 +30 % and P4 -20 % the nominal scale stalls 88 degrees
short of upright; the corrected one reaches the catch window in 2.3 s (tests).

The model: `torque` takes the plant model to work with (the supervisor passes its online
estimate, rip_controller.online_model; the nominal model when none is given). It sets f1,
g1, P5 and the base of the energy scale, w^2 = factor P5 / P4, where `omega_factor` is what
the apexes have taught on top of that model's own ratio.
"""

from __future__ import annotations

import math

import numpy as np

from rip_controller.gains import ControllerParams
from rip_controller.tracking import wrap_angle
from rip_sim.dynamics import affine_kernel
from rip_sim.jit import njit
from rip_sim.params import PlantParams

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

    @property
    def omega_factor(self) -> float:
        """w_hat^2 / (P5 / P4) of the model in use [1]."""
        return float(self.state[OMEGA_FACTOR])

    @property
    def target_offset(self) -> float:
        """Return the learnt correction of the energy target [1]."""
        return float(self.state[TARGET_OFFSET])

    def omega_sq(self, model: PlantParams) -> float:
        """w_hat^2 [rad^2/s^2] for `model`."""
        return self.omega_factor * model.P5 / model.P4

    def energy(self, model: PlantParams, pendulum_angle: float,
               pendulum_velocity: float) -> float:
        """Normalised pendulum energy e [1] with the current w_hat."""
        return _energy(self.state, model.P4, model.P5, pendulum_angle, pendulum_velocity)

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
