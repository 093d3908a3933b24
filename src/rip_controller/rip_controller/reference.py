# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Arm reference trajectories q_d(t) with their first two derivatives (Assumption 1, eq. 16).

Every generator returns (q_d [rad], q_d' [rad/s], q_d'' [rad/s^2]) and is C2, so q_d, q_d'
and q_d'' are bounded as eq. (16) asks.

    constant  q_d = offset
    sine      q_d = offset + amplitude sin(frequency t)
    step      q_d = offset, rising to offset + amplitude around t = pi / frequency
              (the first edge of the square wave)
    square    q_d alternates offset +- amplitude every pi / frequency seconds

`frequency` is an angular frequency [rad/s] for every type. Step and square edges are quintic
ramps (zero velocity and acceleration at both ends) of `transition_time` seconds, stretched
where needed so that |q_d''| stays below `max_acceleration`: a quintic edge of height h
over T peaks at 10 h / (sqrt(3) T^2), so T >= sqrt(10 h / (sqrt(3) a_max)). An arm asked
for more acceleration than the torque limit gives tips the pendulum over; a shaped edge
cannot make it fall.

`ReferenceGenerator` changes parameters at run time without a jump: it blends from the old
trajectory to the new one over `blend_time` with a quintic weight s(t), so q_d, q_d', q_d''
stay continuous:  q = (1 - s) a + s b,  q' = (1 - s) a' + s b' + s' (b - a),
q'' = (1 - s) a'' + s b'' + 2 s' (b' - a') + s'' (b - a).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from rip_controller.errors import TrajectoryError
from rip_core.jit import njit
from rip_core.params import param

REFERENCE_TYPES = ('constant', 'sine', 'step', 'square')
TWO_PI = 2.0 * math.pi

Sample = tuple[float, float, float]


@njit
def smoothstep5(x: float) -> tuple[float, float, float]:
    """Quintic 0 -> 1 ramp on [0, 1] and its derivatives with respect to x."""
    if x <= 0.0:
        return 0.0, 0.0, 0.0
    if x >= 1.0:
        return 1.0, 0.0, 0.0
    x2 = x * x
    return (x2 * x * (10.0 - 15.0 * x + 6.0 * x2),
            30.0 * x2 * (1.0 - x) ** 2,
            60.0 * x * (1.0 - x) * (1.0 - 2.0 * x))


@dataclass(frozen=True)
class ReferenceParams:
    """Parameters of the arm reference (the ROS parameter names of the reference node)."""

    type: str = param('sine', f'trajectory: {", ".join(REFERENCE_TYPES)}')
    amplitude: float = param(0.5, 'amplitude of sine / step / square', 'rad', -TWO_PI, TWO_PI)
    frequency: float = param(1.0, 'angular frequency', 'rad/s', 0.0, 1000.0)
    offset: float = param(0.0, 'centre of the trajectory', 'rad', -TWO_PI, TWO_PI)
    transition_time: float = param(0.5, 'shortest edge duration of step / square', 's', 0.0,
                                   1000.0)
    blend_time: float = param(2.0, 'cross-fade to new parameters', 's', 0.0, 1000.0)
    max_acceleration: float = param(4.0, "bound of |q_d''| on step / square edges, which "
                                    'stretches them', 'rad/s^2', 0.0, 1000.0)

    def __post_init__(self) -> None:
        if self.type not in REFERENCE_TYPES:
            raise TrajectoryError(f"type must be one of {', '.join(REFERENCE_TYPES)}, "
                                  f'got {self.type!r}')
        for name in ('amplitude', 'frequency', 'offset', 'transition_time', 'blend_time',
                     'max_acceleration'):
            if not math.isfinite(getattr(self, name)):
                raise TrajectoryError(f'{name} must be finite, got {getattr(self, name)!r}')
        if self.frequency <= 0.0:
            raise TrajectoryError(f'frequency must be > 0 rad/s, got {self.frequency!r}')
        if self.transition_time <= 0.0:
            raise TrajectoryError(f'transition_time must be > 0 s, got {self.transition_time!r}')
        if self.max_acceleration <= 0.0:
            raise TrajectoryError('max_acceleration must be > 0 rad/s^2, '
                                  f'got {self.max_acceleration!r}')
        if self.type in ('step', 'square') and self.edge_time > math.pi / self.frequency:
            raise TrajectoryError(
                f'the {self.type} edge takes {self.edge_time:.3g} s (transition_time, or what '
                f'max_acceleration {self.max_acceleration:g} rad/s^2 needs for amplitude '
                f'{self.amplitude:g} rad), more than the half period pi/frequency '
                f'({math.pi / self.frequency:.3g} s)')
        if self.blend_time < 0.0:
            raise TrajectoryError(f'blend_time must be >= 0 s, got {self.blend_time!r}')

    @property
    def edge_time(self) -> float:
        """Duration of a step / square edge [s]: transition_time or longer (max_acceleration)."""
        height = abs(self.amplitude) * (2.0 if self.type == 'square' else 1.0)
        return max(self.transition_time,
                   math.sqrt(QUINTIC_PEAK_ACCELERATION * height / self.max_acceleration))


QUINTIC_PEAK_ACCELERATION = 10.0 / math.sqrt(3.0)   # peak of s'' for the unit quintic ramp


def evaluate(p: ReferenceParams, t: float) -> Sample:
    """(q_d, q_d', q_d'') of trajectory `p` at time t [s]."""
    return trajectory_kernel(REFERENCE_TYPES.index(p.type), p.amplitude, p.frequency,
                             p.offset, p.edge_time, float(t))


def trajectory_table(p: ReferenceParams, times: np.ndarray) -> np.ndarray:
    """`evaluate` at each of `times` [s]: (n, 3)."""
    out = np.empty((len(times), 3))
    _table(out, REFERENCE_TYPES.index(p.type), p.amplitude, p.frequency, p.offset,
           p.edge_time, np.asarray(times, dtype=float))
    return out


@njit
def _table(out, kind, amplitude, frequency, offset, edge_time, times):
    for i in range(times.shape[0]):
        out[i, 0], out[i, 1], out[i, 2] = trajectory_kernel(kind, amplitude, frequency,
                                                            offset, edge_time, times[i])


@njit
def trajectory_kernel(kind, amplitude, frequency, offset, edge_time, t):
    """`evaluate` on plain numbers; kind indexes REFERENCE_TYPES."""
    if kind == 0:                                        # constant
        return offset, 0.0, 0.0
    w = frequency
    if kind == 1:                                        # sine
        s, c = math.sin(w * t), math.cos(w * t)
        return offset + amplitude * s, amplitude * w * c, -amplitude * w * w * s
    half = math.pi / w
    tr = edge_time
    if kind == 2:                                        # step
        r, dr, ddr = smoothstep5((t - half) / tr)
        return offset + amplitude * r, amplitude * dr / tr, amplitude * ddr / (tr * tr)
    # square: level +A on [0, half), -A on [half, 2 half); edges ramp over tr ending at the switch
    k = math.floor(t / half)
    local = t - k * half
    level = 1.0 if k % 2 == 0 else -1.0
    into_next = local - (half - tr)
    if into_next <= 0.0:
        return offset + amplitude * level, 0.0, 0.0
    r, dr, ddr = smoothstep5(into_next / tr)
    a = amplitude * level
    return offset + a * (1.0 - 2.0 * r), -2.0 * a * dr / tr, -2.0 * a * ddr / (tr * tr)


class ReferenceGenerator:
    """
    A trajectory whose parameters can change while it runs, without a jump in q_d.

    After a change the output blends from what the generator produced before the change
    (itself possibly still blending) to the new trajectory.
    """

    def __init__(self, params: ReferenceParams | None = None) -> None:
        self.params = params or ReferenceParams()
        self._previous: ReferenceGenerator | None = None
        self._change_time = 0.0

    def update(self, t: float, **changes) -> ReferenceParams:
        """
        Switch to new parameters at time t [s].

        Raises TrajectoryError and keeps the old ones when the new set is invalid.
        """
        new = replace(self.params, **changes)
        if new != self.params:
            before = ReferenceGenerator(self.params)
            before._previous, before._change_time = self._previous, self._change_time
            self._previous, self._change_time, self.params = before, t, new
        return new

    def _blend_weight(self, t: float) -> tuple[float, float, float]:
        bt = self.params.blend_time
        if bt == 0.0:
            return 1.0, 0.0, 0.0
        s, ds, dds = smoothstep5((t - self._change_time) / bt)
        return s, ds / bt, dds / (bt * bt)

    def sample(self, t: float) -> Sample:
        """(q_d, q_d', q_d'') at time t [s]."""
        b = evaluate(self.params, t)
        if self._previous is None:
            return b
        s, ds, dds = self._blend_weight(t)
        if s >= 1.0:
            self._previous = None
            return b
        a = self._previous.sample(t)
        return ((1.0 - s) * a[0] + s * b[0],
                (1.0 - s) * a[1] + s * b[1] + ds * (b[0] - a[0]),
                (1.0 - s) * a[2] + s * b[2] + 2.0 * ds * (b[1] - a[1]) + dds * (b[0] - a[0]))
