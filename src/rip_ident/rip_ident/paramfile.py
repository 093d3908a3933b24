# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The identified P as a ros__parameters file for `rip launch ... --params`.

It sets the simulated plant's P1..P7 (the twin of your rig) and the controller's nominal
model model.P1..model.P7; the identified effects as the twin's (coulomb_arm,
coulomb_pendulum, deadzone, pendulum_zero_offset) and as what the controller makes up for
(arm_friction_compensation, deadzone_compensation, and pendulum_offset, where its online
estimate of the offset starts); and, for a fit from the driver's volts (rip_ident.motor),
the driver's motor parameters and motor_polarity the P are consistent with, optionally on top of
a base params file (e.g. rig.yaml), with the date, the bags and the intervals in a comment.
Written to a temporary file and renamed, so a failure leaves nothing behind.

The controller refuses a model whose region G < 0 (|q2| < arccos(P4/P3), eq. 19a) ends
before its fall_angle. A rig whose pendulum inertia P4 is closer to the coupling P3 than the
paper's has such a narrower region; the file then also sets the catch and fall angles inside
it, in the paper's proportions (fall_angle 0.9 of the region, catch_angle half of that: 0.7
and 0.35 of the paper's 0.78 rad), and says so in its comment. A model the controller still
refuses (no region at all, or condition (18) failing with the gains of the base) is an
error: no file is written.
"""

from __future__ import annotations

import datetime
import math
import os
import tempfile
from pathlib import Path

import yaml

from rip_controller.errors import RipControllerError
from rip_controller.gains import ControllerParams
from rip_core.params import specs
from rip_ident.errors import IdentError
from rip_ident.motor import MOTOR_NAMES
from rip_model.regressor import NAMES
from rip_msgs import names

PLANT_KEY = f'{names.NAMESPACE}/{names.PLANT_NODE}'
CONTROLLER_KEY = f'{names.NAMESPACE}/{names.CONTROLLER_NODE}'
DRIVER_KEY = f'{names.NAMESPACE}/{names.DRIVER_NODE}'
FALL_SHARE = 0.9     # fall_angle as a share of the region G < 0, when it must shrink [1]
CATCH_SHARE = 0.5    # catch_angle as a share of that fall_angle [1]


def region_angles(model: dict[str, float], catch_angle: float, fall_angle: float
                  ) -> dict[str, float] | None:
    """
    Return catch_angle and fall_angle inside the model's region G < 0.

    None when the given ones already fit (fall_angle <= arccos(P4/P3)) or when there is no
    region (P3 <= P4).
    """
    if not model['P3'] > model['P4']:
        return None
    edge = math.acos(model['P4'] / model['P3'])
    if fall_angle <= edge:
        return None
    fall = FALL_SHARE * edge
    return {'catch_angle': min(catch_angle, CATCH_SHARE * fall), 'fall_angle': fall}


def controller_values(section: dict) -> dict[str, object]:
    """Return the controller parameters of a ros__parameters section, model.P* flattened."""
    flat = {k: v for k, v in section.items() if k != 'model'}
    flat.update({f'model.{k}': v for k, v in (section.get('model') or {}).items()})
    known = set(ControllerParams().flat())
    return {k: v for k, v in flat.items() if k in known}


def checked_controller(section: dict) -> ControllerParams:
    """Return the controller the section configures, as the controller node would build it."""
    try:
        return ControllerParams().with_values(**controller_values(section))
    except (RipControllerError, TypeError, ValueError) as exc:
        raise IdentError(f'the controller would refuse the identified model: {exc}') from None


def controller_effects(result) -> dict[str, float]:
    """
    Return what the controller is told of the identified effects.

    A loss smaller than its 95 % half-width is not told (0): a wrong feed-forward is worse
    than none. The pendulum offset is, with pendulum_offset_limit widened to 1.5 times it
    where it exceeds the default; an offset beyond the controller's range is an IdentError.
    """
    effects, ci = result.effects, result.ci
    offset = effects['pendulum_zero_offset']
    largest = specs(ControllerParams)['pendulum_offset'].high
    if abs(offset) > largest:
        raise IdentError(f'the pendulum encoder reads {offset:+.3f} rad at upright, beyond '
                         f'+-{largest:g} rad: start the experiment with the pendulum hanging '
                         'still, so that the encoder is zeroed there')
    told = {'pendulum_offset': offset,
            'pendulum_offset_limit': max(ControllerParams().pendulum_offset_limit,
                                         min(largest, 1.5 * abs(offset)))}
    for loss, name in (('coulomb_arm', 'arm_friction_compensation'),
                       ('deadzone', 'deadzone_compensation')):
        told[name] = effects[loss] if effects[loss] > ci[loss] else 0.0
    return told


def params_document(result, base: dict | None = None) -> tuple[dict, dict[str, float] | None]:
    """
    Return the YAML document and the catch and fall angles it had to set.

    The document is the base (deep-copied through YAML) plus the identified values; the
    angles are those set inside the model's region G < 0 (None: kept).
    """
    doc = yaml.safe_load(yaml.safe_dump(base)) if base else {}
    values = {n: float(result.P[n]) for n in NAMES}
    for key in (PLANT_KEY, CONTROLLER_KEY):
        doc.setdefault(key, {}).setdefault('ros__parameters', {})
    doc[PLANT_KEY]['ros__parameters'].update(values)
    doc[PLANT_KEY]['ros__parameters'].update(result.effects)
    controller = doc[CONTROLLER_KEY]['ros__parameters']
    if result.effects:
        controller.update(controller_effects(result))
    for n in NAMES:
        controller.pop(f'model.{n}', None)
    controller.setdefault('model', {}).update(values)
    if result.motor is not None:
        motor = result.motor.as_json()
        doc.setdefault(DRIVER_KEY, {}).setdefault('ros__parameters', {}).update(
            {n: motor[n] for n in (*MOTOR_NAMES, 'motor_polarity')})
    defaults = ControllerParams()
    angles = region_angles(values, controller.get('catch_angle', defaults.catch_angle),
                           controller.get('fall_angle', defaults.fall_angle))
    if angles:
        controller.update(angles)
    checked_controller(controller)
    return doc, angles


def header(result, when: datetime.datetime | None = None,
           angles: dict[str, float] | None = None) -> str:
    when = when or datetime.datetime.now(datetime.timezone.utc)
    lines = [f'# Identified by `rip ident fit` on {when.strftime("%Y-%m-%d %H:%M UTC")}',
             f'# from: {", ".join(result.sources)}',
             '# P (95 % half-width): ' + ', '.join(
                 f'{n} {result.P[n]:.5g} +- {result.ci[n]:.2g}' for n in NAMES),
             *(['# effects (95 % half-width): ' + ', '.join(
                 f'{n} {v:.4g} +- {result.ci[n]:.2g}' for n, v in result.effects.items())]
               if result.effects else []),
             f'# twin on the held-out part: rms arm {result.validation_rms["arm"]:.4f} rad, '
             f'pendulum {result.validation_rms["pendulum"]:.4f} rad',
             '# /rip/plant: the simulation twin; /rip/controller model.*: the nominal model']
    if angles:
        lines.append(f'# catch_angle {angles["catch_angle"]:.3f} and fall_angle '
                     f'{angles["fall_angle"]:.3f} rad: inside this model\'s region G < 0, which '
                     'ends at arccos(P4/P3) = '
                     f'{math.acos(result.P["P4"] / result.P["P3"]):.3f} rad')
    if result.motor is not None:
        m = result.motor
        lines.append('# from the volts: torque per volt A Kt N / R = '
                     f'{m.torque_per_volt:.5g} N m/V and back-EMF N^2 Kt Ke / R = '
                     f'{m.back_emf_damping:.4g} N m s/rad from the '
                     f'datasheet (/rip/driver), total arm damping P6 + b = '
                     f'{m.total_damping:.4g} +- {m.total_damping_ci:.2g} identified')
    return '\n'.join(lines) + '\n'


def write_params(path: str | Path, result, base: dict | None = None) -> Path:
    path = Path(path)
    doc, angles = params_document(result, base)
    text = header(result, angles=angles) + yaml.safe_dump(doc, sort_keys=False)
    directory = path.parent if str(path.parent) else Path('.')
    if not directory.is_dir():
        raise IdentError(f'cannot write {path}: directory {directory} does not exist')
    fd, tmp = tempfile.mkstemp(prefix='.' + path.name, dir=directory)
    try:
        with os.fdopen(fd, 'w') as handle:
            handle.write(text)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def load_base(path: str | Path) -> dict:
    path = Path(path)
    if not path.is_file():
        raise IdentError(f'base params file {path} not found')
    try:
        doc = yaml.safe_load(path.read_text()) or {}
    except yaml.YAMLError as exc:
        raise IdentError(f'base params file {path} is not YAML: {exc}') from exc
    if not isinstance(doc, dict):
        raise IdentError(f'base params file {path} is not a ros__parameters mapping')
    return doc
