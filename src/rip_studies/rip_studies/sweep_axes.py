# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The robustness sweep's axes: one entry each, and the conditions they span.

An Axis says everything about one dimension of the sweep: its name (the Condition field and
the key in the results, with its unit), the `rip scenario sweep` option that lists its
values and what a value must be, its value when the option is not given (from the base
set-up), which `--set` names it owns, how a condition's set-up takes its value, and how a
value is labelled in tables and figures. Adding a dimension is adding an entry to AXES_LIST:
the Condition type, the grid, the command's options and checks, the set-ups and the labels
follow from it.

A condition is one point of the cartesian product of the axes' values, in AXES order (the
last axis varies fastest). `condition_setup` applies the axes in that order to the base
set-up, which is how the rules that couple them hold:
  counts_per_rev   with encoders (counts > 0) velocities are differenced from the counts
                   (velocity_from_angles), as on the rig
  rate_hz          sensor and control rate; where velocities are differenced, the rig's
                   low-pass rule at that rate (rip_sim.sensors.rig_velocity_cutoff_hz)
  delay_samples    on the plant's sensor model and on the controller (which knows its own
                   loop's delay and compensates it)
  u_max_Nm         the torque limit, and the swing-up's limit capped at it
  effects          the rig's effects of the condition, 'none' or NAME=VALUE joined by '+'
                   (rip_model.effects, rip_model.pushes, the encoders' zero offsets), on
                   top of the base set-up: `--effects none coulomb_arm=0.05 deadzone=0.03`
A `--set` of velocity_from_angles or velocity_cutoff_hz wins over these rules. The spread is
not applied to the set-up: it scales the draws (rip_studies.sweep_plan.draw_plant).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, make_dataclass, replace
from typing import Callable

from rip_controller.closed_loop import ClosedLoopSetup
from rip_controller.reference import REFERENCE_TYPES
from rip_core.params import names_of
from rip_model.effects import PlantEffects
from rip_model.integrate import substeps_per_period
from rip_model.pushes import PushParams
from rip_sim.sensors import rig_velocity_cutoff_hz
from rip_studies.errors import OverrideError, SweepError
from rip_studies.scenarios import apply_overrides

DEFAULT_SPREAD = 0.2


def _sensors(setup: ClosedLoopSetup, **changes) -> ClosedLoopSetup:
    return replace(setup, sensors=replace(setup.sensors, **changes))


def _controller(setup: ClosedLoopSetup, **changes) -> ClosedLoopSetup:
    return replace(setup, controller=setup.controller.with_values(**changes))


def _counts(setup: ClosedLoopSetup, counts: int, user_keys: set[str]) -> ClosedLoopSetup:
    setup = _sensors(setup, counts_per_rev=counts)
    if 'velocity_from_angles' not in user_keys and counts > 0:
        setup = _sensors(setup, velocity_from_angles=True)
    return setup


def _rate(setup: ClosedLoopSetup, rate: float, user_keys: set[str]) -> ClosedLoopSetup:
    setup = _sensors(setup, sample_rate=rate)
    if 'velocity_cutoff_hz' not in user_keys and setup.sensors.velocity_from_angles:
        setup = _sensors(setup, velocity_cutoff_hz=rig_velocity_cutoff_hz(rate))
    return _controller(setup, control_rate=float(rate))


def _delay(setup: ClosedLoopSetup, delay: int, user_keys: set[str]) -> ClosedLoopSetup:
    return _controller(_sensors(setup, delay_samples=delay), delay_samples=delay)


NO_EFFECTS = 'none'
# the rig's effects, and what the controller is told of them (as `rip ident fit` tells it)
TOLD_KEYS = ('arm_friction_compensation', 'deadzone_compensation', 'pendulum_offset')
EFFECT_KEYS = (*names_of(PlantEffects), *names_of(PushParams), 'arm_zero_offset',
               'pendulum_zero_offset', *TOLD_KEYS)


def parse_effects(spec: str) -> dict[str, float]:
    """{name: value} of an effects value: 'none', or NAME=VALUE joined by '+'; SweepError."""
    if spec == NO_EFFECTS:
        return {}
    effects = {}
    for item in spec.split('+'):
        name, sep, value = item.partition('=')
        if not sep or name not in EFFECT_KEYS:
            raise SweepError(f'{item!r}: not NAME=VALUE with NAME one of {", ".join(EFFECT_KEYS)}')
        try:
            effects[name] = float(value)
        except ValueError:
            raise SweepError(f'{item!r}: {value!r} is not a number') from None
    return effects


def _effects_ok(spec: str) -> bool:
    try:
        apply_overrides(ClosedLoopSetup(), parse_effects(spec))
    except (SweepError, OverrideError):
        return False
    return True


def _effects(setup: ClosedLoopSetup, spec: str, user_keys: set[str]) -> ClosedLoopSetup:
    return apply_overrides(setup, parse_effects(spec)) if spec != NO_EFFECTS else setup


def _u_max(setup: ClosedLoopSetup, u_max: float, user_keys: set[str]) -> ClosedLoopSetup:
    return _controller(setup, u_max=u_max, swing_u_max=min(setup.controller.swing_u_max, u_max))


@dataclass(frozen=True)
class Axis:
    """One dimension of the sweep (the module doc)."""

    name: str                 # Condition field and result key, with its unit
    flag: str                 # the `rip scenario sweep` option listing its values
    kind: type                # int, float or str
    ok: Callable[[object], bool]    # is a converted value allowed
    expects: str              # what a value must be, for the error message
    help: str                 # the option's help
    label: str                # format of a value in a condition's label
    head: str                 # its column's heading in the command's table
    default: Callable[[ClosedLoopSetup], object]   # the value when the option is not given
    apply: Callable[[ClosedLoopSetup, object, set[str]], ClosedLoopSetup] | None
    owns: tuple[str, ...] = ()    # the `--set` names it sets per condition
    always_shown: bool = False    # in every label, varying or not


AXES_LIST = (
    Axis(name='law', flag='--law', kind=str, ok=lambda v: True, expects='a balance law',
         help='balance laws', label='{}', head='law',
         default=lambda s: s.controller.law,
         apply=lambda s, v, _: _controller(s, law=v), owns=('law',)),
    Axis(name='reference', flag='--reference', kind=str, ok=lambda v: v in REFERENCE_TYPES,
         expects=f'one of {", ".join(REFERENCE_TYPES)}', help='reference types', label='{}',
         head='ref', default=lambda s: s.reference.type,
         apply=lambda s, v, _: replace(s, reference=replace(s.reference, type=v)),
         owns=('type',)),
    Axis(name='u_max_Nm', flag='--u-max', kind=float, ok=lambda v: v > 0.0,
         expects='> 0 N m', help='torque limits [N m]', label='{:g} N m', head='u_max',
         default=lambda s: s.controller.u_max, apply=_u_max, owns=('u_max',)),
    Axis(name='counts_per_rev', flag='--counts', kind=int, ok=lambda v: v >= 0,
         expects='a whole number >= 0 (0: continuous angles)', help='encoder counts per rev',
         label='{} cpr', head='counts', default=lambda s: s.sensors.counts_per_rev,
         apply=_counts, owns=('counts_per_rev',)),
    Axis(name='noise_std_rad', flag='--noise', kind=float, ok=lambda v: v >= 0.0,
         expects='>= 0 rad', help='angle noise std [rad]', label='noise {:g}', head='noise',
         default=lambda s: s.sensors.angle_noise_std,
         apply=lambda s, v, _: _sensors(s, angle_noise_std=v), owns=('angle_noise_std',)),
    Axis(name='spread', flag='--spread', kind=float, ok=lambda v: 0.0 <= v < 1.0,
         expects='in [0, 1)', help=f'each P_i scaled in [1-S, 1+S] (default {DEFAULT_SPREAD})',
         label='+-{:g}', head='spread', default=lambda s: DEFAULT_SPREAD, apply=None,
         always_shown=True),
    Axis(name='rate_hz', flag='--rates', kind=float, ok=lambda v: v > 0.0, expects='> 0 Hz',
         help='control and sensor rates [Hz]', label='{:g} Hz', head='rate Hz',
         default=lambda s: s.sensors.sample_rate, apply=_rate, owns=('sample_rate',),
         always_shown=True),
    Axis(name='delay_samples', flag='--delays', kind=int, ok=lambda v: 0 <= v <= 1000,
         expects='a whole number of samples in [0, 1000]', help='sensor delays [samples]',
         label='delay {}', head='delay', default=lambda s: s.sensors.delay_samples,
         apply=_delay, owns=('delay_samples',), always_shown=True),
    Axis(name='effects', flag='--effects', kind=str, ok=_effects_ok,
         expects=f"'{NO_EFFECTS}' or NAME=VALUE joined by '+', NAME one of "
                 f"{', '.join(EFFECT_KEYS)}, each value in its range",
         help="the rig's effects on top of the base set-up, and what the controller is told "
              'of them, e.g. none coulomb_arm=0.05 deadzone=0.03+arm_spring=0.01 '
              'coulomb_arm=0.05+arm_friction_compensation=0.05', label='{}', head='effects',
         default=lambda s: NO_EFFECTS, apply=_effects,
         owns=tuple(k for k in EFFECT_KEYS if k not in TOLD_KEYS)),
)
SWEEP_AXES = {axis.name: axis for axis in AXES_LIST}
AXES = tuple(SWEEP_AXES)   # the grid's order: the last varies fastest

Condition = make_dataclass(
    'Condition', [(a.name, a.kind) for a in AXES_LIST], frozen=True,
    namespace={'__doc__': 'One point of the grid: the value of every axis.',
               'as_dict': lambda self: {name: getattr(self, name) for name in AXES}})
Condition.__module__ = __name__   # so that a pickled Condition (a Dask task) finds its class


def condition_grid(axes: dict[str, list]) -> list[Condition]:
    """Return the cartesian product of the axis values, in AXES order."""
    missing = [a for a in AXES if a not in axes]
    if missing:
        raise SweepError(f'missing axis value(s): {", ".join(missing)}')
    return [Condition(**dict(zip(AXES, point)))
            for point in itertools.product(*(axes[a] for a in AXES))]


def condition_setup(base: ClosedLoopSetup, cond: Condition,
                    user_keys: set[str]) -> ClosedLoopSetup:
    """Return the set-up of `cond` (nominal plant; the draws replace it)."""
    setup = base
    for axis in AXES_LIST:
        if axis.apply is not None:
            setup = axis.apply(setup, getattr(cond, axis.name), user_keys)
    substeps_per_period(setup.sensors.sample_period, setup.plant_dt)
    return setup


def varying_axes(conditions: list[Condition]) -> list[str]:
    """Return the axes that differ between `conditions`, plus those always shown, in order."""
    return [a.name for a in AXES_LIST if a.always_shown
            or len({getattr(c, a.name) for c in conditions}) > 1]


def condition_label(cond: Condition, axes=AXES) -> str:
    """Return the label of `cond` naming the values of `axes`."""
    return ', '.join(SWEEP_AXES[a].label.format(getattr(cond, a)) for a in axes)


def condition_labels(conditions: list[Condition]) -> list[str]:
    """Return short labels naming only the axes that vary (and those always shown)."""
    axes = varying_axes(conditions)
    return [condition_label(c, axes) for c in conditions]
