# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Plant parameters of the rotary inverted (Furuta) pendulum.

The model of the paper, eq. (1), is written in seven lumped parameters P1..P7. They come
from the physical parameters of Table 1 through the mapping under eq. (1):

    P1 = J_a + m l_a^2    P2 = m l_p^2    P3 = m l_a l_p    P4 = J_p + m l_p^2
    P5 = m g l_p          P6 = b_a        P7 = b_p

with l_a = L_a the arm length (pivot to pendulum axis) and l_p = L_p / 2 the distance from
the pendulum pivot to its centre of gravity. Each P's meaning, unit and range as a
parameter are on its field (rip_core.params.param).

Note on the paper's numbers: P4 = 0.0131 < P2 = 0.0149, which maps back to a negative
J_p = P4 - P2. The values still give a well-posed model (the mass matrix stays positive
definite because P1 P4 > P3^2), so they are kept as the defaults; ``PhysicalParams.from_plant``
reports the inconsistency instead of hiding it.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields, replace

from rip_core.params import param
from rip_model.errors import ParameterError

STANDARD_GRAVITY = 9.81  # m/s^2


@dataclass(frozen=True)
class PlantParams:
    """Lumped parameters P1..P7 of eq. (1); the defaults are the paper's (Section 4.1)."""

    P1: float = param(0.0619, 'arm inertia J_a + m l_a^2 (eq. 1)', 'kg m^2', 0.0)
    P2: float = param(0.0149, 'pendulum m l_p^2 (eq. 1)', 'kg m^2', 0.0)
    P3: float = param(0.0185, 'coupling m l_a l_p (eq. 1)', 'kg m^2', 0.0)
    P4: float = param(0.0131, 'pendulum inertia J_p + m l_p^2 (eq. 1)', 'kg m^2', 0.0)
    P5: float = param(0.5076, 'gravity torque m g l_p (eq. 1)', 'N m', 0.0)
    P6: float = param(0.0083, 'arm viscous friction (eq. 1)', 'N m s/rad', 0.0)
    P7: float = param(0.0007, 'pendulum viscous friction (eq. 1)', 'N m s/rad', 0.0)

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if not math.isfinite(value):
                raise ParameterError(f'{f.name} must be finite, got {value!r}')
        for name in ('P1', 'P2', 'P3', 'P4', 'P5'):
            if getattr(self, name) <= 0.0:
                raise ParameterError(f'{name} must be positive, got {getattr(self, name)!r}')
        for name in ('P6', 'P7'):
            if getattr(self, name) < 0.0:
                raise ParameterError(f'{name} (viscous friction) must be >= 0, '
                                     f'got {getattr(self, name)!r}')
        if self.P1 * self.P4 <= self.P3 ** 2:
            raise ParameterError(
                'P1*P4 must exceed P3^2, otherwise the mass matrix is singular at upright '
                f'(P1*P4={self.P1 * self.P4:.6g}, P3^2={self.P3 ** 2:.6g})')

    @classmethod
    def from_physical(cls, physical: 'PhysicalParams') -> 'PlantParams':
        """Map Table 1's physical parameters to P1..P7 (mapping under eq. (1))."""
        m, l_a, l_p = physical.pendulum_mass, physical.arm_length, physical.pendulum_length / 2.0
        return cls(
            P1=physical.arm_inertia + m * l_a ** 2,
            P2=m * l_p ** 2,
            P3=m * l_a * l_p,
            P4=physical.pendulum_inertia + m * l_p ** 2,
            P5=m * physical.gravity * l_p,
            P6=physical.arm_friction,
            P7=physical.pendulum_friction,
        )

    def with_values(self, **changes: float) -> 'PlantParams':
        """Return a copy with some of P1..P7 changed (validated like the constructor)."""
        unknown = set(changes) - set(self.as_dict())
        if unknown:
            raise ParameterError(f'unknown plant parameter(s): {", ".join(sorted(unknown))}')
        return replace(self, **{k: float(v) for k, v in changes.items()})

    def as_tuple(self) -> tuple[float, ...]:
        """(P1, ..., P7)."""
        return (self.P1, self.P2, self.P3, self.P4, self.P5, self.P6, self.P7)

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


@dataclass(frozen=True)
class PhysicalParams:
    """Physical parameters of Table 1, SI units."""

    arm_inertia: float          # J_a, arm inertia about the motor axis       [kg m^2]
    arm_length: float           # L_a, motor axis to pendulum pivot            [m]
    pendulum_mass: float        # m                                            [kg]
    pendulum_length: float      # L_p, total pendulum length (CoG at L_p / 2)  [m]
    pendulum_inertia: float     # J_p, pendulum inertia about its CoG          [kg m^2]
    arm_friction: float = 0.0   # b_a                                          [N m s/rad]
    pendulum_friction: float = 0.0  # b_p                                      [N m s/rad]
    gravity: float = STANDARD_GRAVITY  # g                                     [m/s^2]

    @classmethod
    def from_plant(cls, plant: PlantParams, gravity: float = STANDARD_GRAVITY) -> 'PhysicalParams':
        """
        Invert the mapping: P2 and P5 fix l_p and m, P3 then fixes l_a.

        Raises ParameterError when the lumped values imply a negative inertia (as the
        paper's own P2 > P4 does for J_p).
        """
        l_p = gravity * plant.P2 / plant.P5
        m = plant.P5 / (gravity * l_p)
        l_a = plant.P3 / (m * l_p)
        arm_inertia = plant.P1 - m * l_a ** 2
        pendulum_inertia = plant.P4 - m * l_p ** 2
        if arm_inertia < 0.0 or pendulum_inertia < 0.0:
            raise ParameterError(
                'these P1..P7 imply a negative inertia '
                f'(J_a = P1 - P3^2/P2 = {arm_inertia:.4g}, '
                f'J_p = P4 - P2 = {pendulum_inertia:.4g}); '
                'they are a valid lumped model but no physical pendulum')
        return cls(arm_inertia=arm_inertia, arm_length=l_a, pendulum_mass=m,
                   pendulum_length=2.0 * l_p, pendulum_inertia=pendulum_inertia,
                   arm_friction=plant.P6, pendulum_friction=plant.P7, gravity=gravity)
