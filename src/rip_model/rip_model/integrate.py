# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Fixed-step RK4 integration of the plant with the inputs held constant over the step.

A step can be checked by step doubling (rk4_step_checked, simulate_open_loop with check):
the step of dt against two steps of dt/2 from the same state. Where RK4 follows the
dynamics the two agree to about dt^5 (for the paper's plant, torques of about 1 N m and
dt = 1 ms: 1e-10 of the state scale); where the step is too long for them (a torque of
1e6 N m at 1 ms, which makes the arm turn 7 rad in the step), they differ by as much as
the state itself or more.
"""

from __future__ import annotations

import math

from rip_core.jit import njit
from rip_model.dynamics import State, plant_rk4_kernel, rk4_kernel
from rip_model.effects import PlantEffects
from rip_model.errors import IntegrationDivergedError, ParameterError
from rip_model.params import PlantParams

# Largest step-doubling difference a checked step may have, as a fraction of the state scale
# (rk4_doubling_kernel). Ordinary inputs stay far below it: 5 s of sines, square waves and a
# constant torque of 1 N m on the paper's plant give at most 1e-9 at dt = 1 ms, 3e-5 at
# 10 ms and 6e-4 at 20 ms; a square wave first fails at 50 ms, where its angles are 0.6 rad
# off after 5 s. At dt = 1 ms a constant 1e3 N m fails after 0.1 s, when the arm passes
# 2600 rad/s, a constant 25 N m after 20 s at the same speed; 1e6 N m fails its first step.
STEP_DOUBLING_TOLERANCE = 0.01
STATE_COMPONENTS = (('arm angle', 'rad'), ('pendulum angle', 'rad'),
                    ('arm velocity', 'rad/s'), ('pendulum velocity', 'rad/s'))


def rk4_step(p: PlantParams, state: State, torque: float, disturbance: float,
             dt: float) -> State:
    """Advance `state` by `dt` [s] with torque u and disturbance d held (zero-order hold)."""
    return rk4_kernel(p.P1, p.P2, p.P3, p.P4, p.P5, p.P6, p.P7, float(state[0]),
                      float(state[1]), float(state[2]), float(state[3]), float(torque),
                      float(disturbance), float(dt))


def plant_rk4_step(p: PlantParams, effects: PlantEffects, state: State, torque: float,
                   disturbance: float, dt: float) -> State:
    """`rk4_step` of the true plant, with the rig's effects (rip_model.effects)."""
    return plant_rk4_kernel(p.P1, p.P2, p.P3, p.P4, p.P5, p.P6, p.P7, *effects.as_tuple(),
                            float(state[0]), float(state[1]), float(state[2]),
                            float(state[3]), float(torque), float(disturbance), float(dt))


@njit
def rk4_doubling_kernel(P1, P2, P3, P4, P5, P6, P7, q1, q2, w1, w2, u, d, dt):
    """
    One RK4 step of dt [s] (rk4_kernel's, to the bit) and its step-doubling difference.

    Returns (q1, q2, w1, w2, e, i): the state after the step [rad, rad/s] and the largest
    difference between it and two steps of dt/2 from the same state, component i's, over
    that component's scale: 1 rad for the angles; for the velocities the step's speed, the
    largest of 1 rad/s and |w1|, |w2| before and after the step. e is inf (i = -1) when a
    result is not finite.
    """
    x1, x2, x3, x4 = rk4_kernel(P1, P2, P3, P4, P5, P6, P7, q1, q2, w1, w2, u, d, dt)
    h = 0.5 * dt
    m1, m2, m3, m4 = rk4_kernel(P1, P2, P3, P4, P5, P6, P7, q1, q2, w1, w2, u, d, h)
    y1, y2, y3, y4 = rk4_kernel(P1, P2, P3, P4, P5, P6, P7, m1, m2, m3, m4, u, d, h)
    speed = max(1.0, abs(w1), abs(w2), abs(x3), abs(x4))
    e1, e2 = abs(x1 - y1), abs(x2 - y2)
    e3, e4 = abs(x3 - y3) / speed, abs(x4 - y4) / speed
    if not (math.isfinite(e1) and math.isfinite(e2) and math.isfinite(e3)
            and math.isfinite(e4)):
        return x1, x2, x3, x4, math.inf, -1
    worst, index = e1, 0
    if e2 > worst:
        worst, index = e2, 1
    if e3 > worst:
        worst, index = e3, 2
    if e4 > worst:
        worst, index = e4, 3
    return x1, x2, x3, x4, worst, index


@njit
def rk4_checked_steps_kernel(P1, P2, P3, P4, P5, P6, P7, q1, q2, w1, w2, u, d, dt, steps,
                             tolerance):
    """
    Take `steps` RK4 steps of dt [s] (rk4_kernel's, to the bit), each checked by doubling.

    Returns (q1, q2, w1, w2, j): the state after the steps and the index of the first step
    whose rk4_doubling_kernel difference is not <= tolerance, -1 when every step passed.
    """
    first = -1
    for j in range(steps):
        q1, q2, w1, w2, e, _ = rk4_doubling_kernel(P1, P2, P3, P4, P5, P6, P7, q1, q2, w1, w2,
                                                   u, d, dt)
        if first < 0 and not e <= tolerance:
            first = j
    return q1, q2, w1, w2, first


def rk4_step_checked(p: PlantParams, state: State, torque: float, disturbance: float,
                     dt: float) -> tuple[State, float, int]:
    """
    `rk4_step` (the same state, to the bit) and its step-doubling difference.

    Returns (state, e, i) as rk4_doubling_kernel: e is the largest difference between the
    step of `dt` [s] and two of dt/2, over the scale of state component i (1 rad for angles,
    the step's speed but at least 1 rad/s for velocities); inf (i = -1) for a non-finite
    result. RK4 follows the step where e <= STEP_DOUBLING_TOLERANCE. Costs two more RK4
    steps, compiled in the same call.
    """
    q1, q2, w1, w2, e, i = rk4_doubling_kernel(
        p.P1, p.P2, p.P3, p.P4, p.P5, p.P6, p.P7, float(state[0]), float(state[1]),
        float(state[2]), float(state[3]), float(torque), float(disturbance), float(dt))
    return (q1, q2, w1, w2), e, i


def step_doubling_report(p: PlantParams, state: State, torque: float, disturbance: float,
                         dt: float) -> str:
    """Say which state component (and by how much) the step of `dt` [s] from `state` fails."""
    _, _, i = rk4_step_checked(p, state, torque, disturbance, dt)
    if i < 0:
        return (f'an RK4 step of {dt:g} s gives a non-finite state (torque {torque:g} N m)')
    name, unit = STATE_COMPONENTS[i]
    full = rk4_step(p, state, torque, disturbance, dt)
    half = rk4_step(p, rk4_step(p, state, torque, disturbance, dt / 2), torque, disturbance,
                    dt / 2)
    scale = 1.0 if i < 2 else max(1.0, *(abs(v) for v in (*state[2:], *full[2:])))
    return (f'one RK4 step of {dt:g} s and two of {dt / 2:g} s differ by '
            f'{abs(full[i] - half[i]):.3g} {unit} in the {name}, more than '
            f'{STEP_DOUBLING_TOLERANCE:.0%} of its scale {scale:.3g} {unit} '
            f'(torque {torque:g} N m)')


def substeps_per_period(period: float, dt: float) -> int:
    """How many integration steps of `dt` fill one input period; the two must be commensurate."""
    if not (math.isfinite(dt) and dt > 0.0):
        raise ParameterError(f'integration step dt must be > 0 s, got {dt!r}')
    if not (math.isfinite(period) and period > 0.0):
        raise ParameterError(f'input period must be > 0 s, got {period!r}')
    n = max(1, round(period / dt))
    if abs(n * dt - period) > 1e-9 * max(1.0, period):
        raise ParameterError(
            f'input period {period:g} s is not a whole multiple of the integration step {dt:g} s')
    return n


def simulate_open_loop(p: PlantParams, initial_state: State, torques, period: float,
                       dt: float, *, check: bool = False) -> list[State]:
    """
    States at the start of each input period for a torque sequence, one value per period.

    Each torque [N m] is held for `period` seconds, integrated in RK4 steps of `dt` [s] (the
    period must be a whole multiple of dt). Entry k of the result is the state at
    t = k * period, before torques[k] acts.

    With `check`, every step that leads to a returned state is checked by step doubling
    (rk4_doubling_kernel: three times the RK4 work, in one compiled call per period) and
    the first entry it cannot vouch for raises IntegrationDivergedError instead; the states
    returned are the same, to the bit, as without the check. The last torque's steps are not
    checked: no returned state depends on them.
    """
    n = substeps_per_period(period, dt)
    h = period / n
    states = []
    x = tuple(float(v) for v in initial_state)
    failed = None   # (start state, torque, failing step) of the previous period, if it failed
    for u in torques:
        if failed is not None:
            raise _diverged(p, len(states), period, x, *failed, h)
        states.append(x)
        u = float(u)
        if not check:
            for _ in range(n):
                x = rk4_step(p, x, u, 0.0, h)
            continue
        q1, q2, w1, w2, first = rk4_checked_steps_kernel(
            p.P1, p.P2, p.P3, p.P4, p.P5, p.P6, p.P7, x[0], x[1], x[2], x[3], u, 0.0, h, n,
            STEP_DOUBLING_TOLERANCE)
        if first >= 0:
            failed = (x, u, first)
        x = (q1, q2, w1, w2)
    return states


def _diverged(p: PlantParams, sample: int, period: float, state: State, period_start: State,
              torque: float, first: int, h: float) -> IntegrationDivergedError:
    x = period_start
    for _ in range(first):     # to the step that failed, as the kernel took them
        x = rk4_step(p, x, torque, 0.0, h)
    finite = all(math.isfinite(v) for v in state)
    what = 'RK4 step error above tolerance' if finite else 'non-finite state'
    detail = step_doubling_report(p, x, torque, 0.0, h)
    return IntegrationDivergedError(
        f'{what} at t = {sample * period:g} s after the start (state {sample}): {detail}',
        sample=sample, what=what, detail=detail)
