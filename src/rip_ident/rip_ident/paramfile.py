"""
The identified P as a ros__parameters file for `rip launch ... --params`.

It sets the simulated plant's P1..P7 (the twin of your rig) and the controller's nominal
model model.P1..model.P7, and, for a fit from the driver's volts (rip_ident.motor), the
driver's motor parameters and motor_polarity the P are consistent with, optionally on top of
a base params file (e.g. rig.yaml), with the date, the bags and the intervals in a comment.
Written to a temporary file and renamed, so a failure leaves nothing behind.
"""

from __future__ import annotations

import datetime
import os
import tempfile
from pathlib import Path

import yaml

from rip_ident.errors import IdentError
from rip_ident.motor import MOTOR_NAMES
from rip_sim.regressor import NAMES
from rip_msgs import names

PLANT_KEY = f'{names.NAMESPACE}/{names.PLANT_NODE}'
CONTROLLER_KEY = f'{names.NAMESPACE}/{names.CONTROLLER_NODE}'
DRIVER_KEY = f'{names.NAMESPACE}/{names.DRIVER_NODE}'


def params_document(result, base: dict | None = None) -> dict:
    """Return the YAML document: base (deep-copied through YAML) plus the identified values."""
    doc = yaml.safe_load(yaml.safe_dump(base)) if base else {}
    values = {n: float(result.P[n]) for n in NAMES}
    for key in (PLANT_KEY, CONTROLLER_KEY):
        doc.setdefault(key, {}).setdefault('ros__parameters', {})
    doc[PLANT_KEY]['ros__parameters'].update(values)
    controller = doc[CONTROLLER_KEY]['ros__parameters']
    for n in NAMES:
        controller.pop(f'model.{n}', None)
    controller.setdefault('model', {}).update(values)
    if result.motor is not None:
        motor = result.motor.as_json()
        doc.setdefault(DRIVER_KEY, {}).setdefault('ros__parameters', {}).update(
            {n: motor[n] for n in (*MOTOR_NAMES, 'motor_polarity')})
    return doc


def header(result, when: datetime.datetime | None = None) -> str:
    when = when or datetime.datetime.now(datetime.timezone.utc)
    lines = [f'# Identified by `rip ident fit` on {when.strftime("%Y-%m-%d %H:%M UTC")}',
             f'# from: {", ".join(result.sources)}',
             '# P (95 % half-width): ' + ', '.join(
                 f'{n} {result.P[n]:.5g} +- {result.ci[n]:.2g}' for n in NAMES),
             f'# twin on the held-out part: rms arm {result.validation_rms["arm"]:.4f} rad, '
             f'pendulum {result.validation_rms["pendulum"]:.4f} rad',
             '# /rip/plant: the simulation twin; /rip/controller model.*: the nominal model']
    if result.motor is not None:
        m = result.motor
        lines.append('# from the volts: torque per volt A Kt N / R = '
                     f'{m.torque_per_volt:.5g} N m/V '
                     f'and back-EMF N^2 Kt Ke / R = {m.back_emf_damping:.4g} N m s/rad from the '
                     f'datasheet (/rip/driver), total arm damping P6 + b = '
                     f'{m.total_damping:.4g} +- {m.total_damping_ci:.2g} identified')
    return '\n'.join(lines) + '\n'


def write_params(path: str | Path, result, base: dict | None = None) -> Path:
    path = Path(path)
    text = header(result) + yaml.safe_dump(params_document(result, base), sort_keys=False)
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
