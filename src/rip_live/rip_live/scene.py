# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The live view's 3D scene as plain numbers: primitives posed from the joint angles.

No rclpy and no Foxglove here; the live node turns the primitives into a foxglove.SceneUpdate
and rip_bringup.scene_figure draws the same primitives with matplotlib.

Frame `world`, REP-103: x forward, y left, z up, metres; the motor axis is the z axis and the
arm turns in the plane z = base_height. Angles as everywhere in the stack
(docs/concepts/architecture.md, rip_model.dynamics): q1 positive counter-clockwise seen from
above (a right-handed turn about +z), q2 = 0 upright and +-pi hanging.

Forward kinematics. With the arm's radial unit vector e_r = (cos q1, sin q1, 0) and its
tangential one e_t = (-sin q1, cos q1, 0) (the direction the arm tip moves for q1' > 0):

    pivot      p = base_height z + arm_length e_r
    pendulum   d = sin q2 e_t + cos q2 z     (unit vector pivot -> tip)

The sign of d's e_t part is the model's: the kinetic energy of a pendulum whose centre of
mass is at p + l d has the cross term m l_a l cos q2 q1' q2', i.e. M12 = +P3 cos q2 as in
eq. (1) with P3 > 0; the opposite sign would give -P3 cos q2. A positive q2 therefore tips
the pendulum the way the arm tip moves for positive q1'.

Orientations: the arm box is yawed by q1 about z; the pendulum cylinder (its axis is its
local z) is that yaw followed by a roll of -q2 about the arm's own x axis (e_r), which takes
z to d. Lengths default to those the paper's P1..P7 imply (rip_model.params.PlantParams): the
pendulum's centre of mass l_p = g P2 / P5 is at half its length, the arm l_a = P3 / (m l_p)
with m = P5 / (g l_p).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from rip_msgs import names

STANDARD_GRAVITY = 9.80665   # m/s^2, as rip_model.params

# RGBA per controller mode (names.MODE_COLOURS); the pendulum takes the colour of the mode.
MODE_COLOURS = {mode: tuple(int(hex_[i:i + 2], 16) / 255.0 for i in (1, 3, 5)) + (1.0,)
                for mode, hex_ in names.MODE_COLOURS.items()}
UNKNOWN_MODE_COLOUR = (0.3, 0.5, 0.9, 1.0)   # no mode heard yet (e.g. a bag without it)
ARM_COLOUR = (0.75, 0.75, 0.8, 1.0)
GHOST_COLOUR = (0.4, 0.7, 1.0, 0.35)          # the reference arm angle q_d
BASE_COLOUR = (0.25, 0.25, 0.3, 1.0)
assert set(MODE_COLOURS) == set(names.MODES)

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]      # (x, y, z, w)
Rgba = tuple[float, float, float, float]


@dataclass(frozen=True)
class Geometry:
    """Sizes of the drawn rig [m]."""

    arm_length: float = 0.0
    pendulum_length: float = 0.0
    base_height: float = 0.65      # the arm's plane, above a hanging pendulum's tip
    arm_width: float = 0.035
    pendulum_diameter: float = 0.02
    base_diameter: float = 0.08

    @classmethod
    def from_plant(cls, P2: float, P3: float, P5: float,
                   gravity: float = STANDARD_GRAVITY, **sizes: float) -> 'Geometry':
        """Arm and pendulum lengths from the lumped parameters (see the module text)."""
        l_p = gravity * P2 / P5
        mass = P5 / (gravity * l_p)
        return cls(arm_length=P3 / (mass * l_p), pendulum_length=2.0 * l_p, **sizes)


def default_geometry() -> Geometry:
    from rip_model.params import PlantParams
    p = PlantParams()
    return Geometry.from_plant(p.P2, p.P3, p.P5)


@dataclass(frozen=True)
class Primitive:
    """
    A cube (box) or cylinder of Foxglove's SceneEntity: centre, orientation, size, colour.

    A cylinder's axis is its local z; size = (diameter x, diameter y, length).
    """

    id: str
    kind: str            # 'cube' | 'cylinder'
    position: Vec3
    orientation: Quat
    size: Vec3
    colour: Rgba


def quat_multiply(a: Quat, b: Quat) -> Quat:
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz)


def quat_about_z(angle: float) -> Quat:
    return (0.0, 0.0, math.sin(angle / 2.0), math.cos(angle / 2.0))


def quat_about_x(angle: float) -> Quat:
    return (math.sin(angle / 2.0), 0.0, 0.0, math.cos(angle / 2.0))


def rotate(q: Quat, v: Vec3) -> Vec3:
    """Return v rotated by the unit quaternion q."""
    x, y, z, w = q
    # v' = v + 2 w (u x v) + 2 u x (u x v), u = (x, y, z)
    cx, cy, cz = y * v[2] - z * v[1], z * v[0] - x * v[2], x * v[1] - y * v[0]
    return (v[0] + 2.0 * (w * cx + y * cz - z * cy),
            v[1] + 2.0 * (w * cy + z * cx - x * cz),
            v[2] + 2.0 * (w * cz + x * cy - y * cx))


def pivot_position(q1: float, g: Geometry) -> Vec3:
    """Return the pendulum's pivot, at the arm tip [m]."""
    return (g.arm_length * math.cos(q1), g.arm_length * math.sin(q1), g.base_height)


def pendulum_direction(q1: float, q2: float) -> Vec3:
    """Return the unit vector from the pivot to the pendulum tip: sin q2 e_t + cos q2 z."""
    s = math.sin(q2)
    return (-s * math.sin(q1), s * math.cos(q1), math.cos(q2))


def pendulum_tip(q1: float, q2: float, g: Geometry) -> Vec3:
    p, d = pivot_position(q1, g), pendulum_direction(q1, q2)
    return tuple(p[i] + g.pendulum_length * d[i] for i in range(3))


def arm_orientation(q1: float) -> Quat:
    return quat_about_z(q1)


def pendulum_orientation(q1: float, q2: float) -> Quat:
    return quat_multiply(quat_about_z(q1), quat_about_x(-q2))


def _arm_box(id_: str, angle: float, g: Geometry, colour: Rgba) -> Primitive:
    half = 0.5 * g.arm_length
    return Primitive(id_, 'cube', (half * math.cos(angle), half * math.sin(angle), g.base_height),
                     arm_orientation(angle), (g.arm_length, g.arm_width, g.arm_width), colour)


def mode_colour(mode: str | None) -> Rgba:
    return MODE_COLOURS.get(mode, UNKNOWN_MODE_COLOUR) if mode else UNKNOWN_MODE_COLOUR


def scene_primitives(q1: float, q2: float, reference: float | None, mode: str | None,
                     g: Geometry) -> list[Primitive]:
    """
    Return the rig at (q1, q2).

    Base post, arm, pendulum (coloured by mode) and, when a reference arm angle is known, the
    ghost arm at q_d.
    """
    out = [Primitive('base', 'cylinder', (0.0, 0.0, 0.5 * g.base_height), (0.0, 0.0, 0.0, 1.0),
                     (g.base_diameter, g.base_diameter, g.base_height), BASE_COLOUR),
           _arm_box('arm', q1, g, ARM_COLOUR)]
    centre = tuple(pivot_position(q1, g)[i] + 0.5 * g.pendulum_length
                   * pendulum_direction(q1, q2)[i] for i in range(3))
    out.append(Primitive('pendulum', 'cylinder', centre, pendulum_orientation(q1, q2),
                         (g.pendulum_diameter, g.pendulum_diameter, g.pendulum_length),
                         mode_colour(mode)))
    if reference is not None and math.isfinite(reference):
        out.append(_arm_box('reference_arm', reference, g, GHOST_COLOUR))
    return out
