# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The rig's effects beyond the paper's model: dry friction, a motor dead-zone, an arm cable.

All off by default (the paper's plant, eq. 1). They act on the true plant only (rip_sim,
the sim backend, the headless loop); a controller's model of the plant knows nothing of
them. The encoders' zero offsets are the sensors' (rip_sim.sensors.SensorParams) and the
seeded pushes the disturbance's (rip_model.pushes).

Dry friction of a joint against its velocity w [rad/s] (Coulomb torque F_c [N m], stiction
ratio r, static friction F_s = r F_c):

    tau_f(w) = tanh(w / SMOOTHING_VELOCITY) (F_c + (F_s - F_c) exp(-(w / STRIBECK_VELOCITY)^2))

so it rises to about F_s within a few SMOOTHING_VELOCITY of rest and falls to F_c beyond
STRIBECK_VELOCITY (a Stribeck curve). The tanh makes it smooth, and fixed-step RK4
integrates it without chatter as long as the step times the friction's slope at rest over
the joint's inertia, lambda dt = dt F_s / (SMOOTHING_VELOCITY J), stays inside RK4's
stability region (|lambda dt| < 2.78). J is the joint's smallest effective inertia,
det M / M22 for the arm and det M / M11 for the pendulum at their least (0.036 and
0.0076 kg m^2 for the paper's plant): at dt = 1 ms, lambda dt is 0.70 for the arm with
F_s = 0.075 N m and 0.13 for the pendulum with F_s = 0.003 N m. `friction_step_limit` is the
longest step with lambda dt <= MAX_FRICTION_STEP_PRODUCT, and the plant takes shorter
steps than its plant_dt where that is longer (a drawn plant near a singular M has a far
smaller J). What a smooth law does not do is stick: a joint held by a torque tau < F_s creeps at
w = SMOOTHING_VELOCITY atanh(tau / F_s) (1.6 mrad/s at half the static friction).

Dead-zone dz [N m]: the motor gives u - dz sign(u) when |u| > dz, nothing when |u| <= dz.
Cable: a restoring torque -arm_spring q1 [N m] on the arm.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

from rip_core.jit import njit
from rip_core.params import param
from rip_model.errors import ParameterError

SMOOTHING_VELOCITY = 0.003   # rad/s: the tanh's scale (module doc)
STRIBECK_VELOCITY = 0.05     # rad/s: where static friction has fallen to Coulomb
MAX_FRICTION_STEP_PRODUCT = 2.5   # largest lambda dt the plant's RK4 step may have


@dataclass(frozen=True)
class PlantEffects:
    """Effects of a real rig on the true plant (module doc); zero: the paper's model."""

    coulomb_arm: float = param(0.0, 'Coulomb friction torque of the arm joint', 'N m', 0.0)
    coulomb_pendulum: float = param(0.0, 'Coulomb friction torque of the pendulum joint',
                                    'N m', 0.0)
    stiction_ratio: float = param(1.0, 'static over Coulomb friction of both joints (>= 1)',
                                  '1', 1.0)
    deadzone: float = param(0.0, 'motor dead-zone: commands of smaller magnitude give no '
                            'torque, larger ones lose it', 'N m', 0.0)
    arm_spring: float = param(0.0, "a cable's restoring torque on the arm per radian",
                              'N m/rad', 0.0)

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if not (isinstance(value, (int, float)) and math.isfinite(value)):
                raise ParameterError(f'{f.name} must be a finite number, got {value!r}')
        for name in ('coulomb_arm', 'coulomb_pendulum', 'deadzone', 'arm_spring'):
            if getattr(self, name) < 0.0:
                raise ParameterError(f'{name} must be >= 0, got {getattr(self, name)!r}')
        if self.stiction_ratio < 1.0:
            raise ParameterError('stiction_ratio (static over Coulomb friction) must be >= 1, '
                                 f'got {self.stiction_ratio!r}')

    def as_tuple(self) -> tuple[float, ...]:
        """Return the fields in their order (the kernels' arguments) as floats."""
        return (float(self.coulomb_arm), float(self.coulomb_pendulum),
                float(self.stiction_ratio), float(self.deadzone), float(self.arm_spring))

    def as_dict(self) -> dict[str, float]:
        return {k: float(v) for k, v in asdict(self).items()}


@njit
def dry_friction(coulomb, stiction_ratio, velocity):
    """tau_f(w) of the module doc [N m]: 0 for a joint without Coulomb friction."""
    if coulomb == 0.0:
        return 0.0
    x = velocity / STRIBECK_VELOCITY
    return math.tanh(velocity / SMOOTHING_VELOCITY) * coulomb * (
        1.0 + (stiction_ratio - 1.0) * math.exp(-x * x))


@njit
def deadzone_torque(torque, deadzone):
    """Return the torque the motor gives for a command of `torque` [N m] (module doc)."""
    if deadzone == 0.0:
        return torque
    if torque > deadzone:
        return torque - deadzone
    if torque < -deadzone:
        return torque + deadzone
    return 0.0


def smallest_inertias(plant) -> tuple[float, float]:
    """(arm, pendulum) smallest effective inertia over q2 [kg m^2] (module doc)."""
    p = plant
    upright = p.P1 * p.P4 - p.P3 * p.P3       # det M at cos^2 q2 = 1, its least
    return upright / p.P4, min(upright / p.P1, p.P4)


def friction_step_limit(plant, effects: PlantEffects) -> float:
    """Return the longest RK4 step [s] free of friction chatter (inf: no dry friction)."""
    limits = [math.inf]
    for coulomb, inertia in zip((effects.coulomb_arm, effects.coulomb_pendulum),
                                smallest_inertias(plant)):
        if coulomb > 0.0:
            static = coulomb * effects.stiction_ratio
            limits.append(MAX_FRICTION_STEP_PRODUCT * SMOOTHING_VELOCITY * inertia / static)
    return min(limits)
