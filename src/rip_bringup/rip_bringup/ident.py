# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
`rip ident fit` and `rip ident compare`: identify P from recordings, and compare in the loop.

`rip ident fit BAG... [--out FILE] [--json] [--plot DIR] [--base FILE] [--motor NAME=VALUE]`
and `rip ident compare [FILE | --class NAME --draws N] [--rate HZ] [--delay N] [--json]`.

Reads the joint_states (angles, applied torque) and the experiment phases of each bag
(recorded with `rip launch sim|rig --experiment ident --record DIR`), fits P1..P7 by weighted
least squares on the regressor of the equations of motion (rip_ident.fit), reports every P
with the half-width of its 95 % interval, the residuals and the rms angle errors of the
identified model simulated over the held-out part with the recorded torque, and writes the
params file (the plant's P for the twin, the controller's model.P*). Nothing is written when
the fit fails. A bag without the phases is fitted whole but for its last 11 s, held out.

Bags of the rig set (the driver's driver/voltage in each) are fitted from the volts, not
from the driver's effort (rip_ident.motor): volts and angles fix P only per torque per volt
and the arm's viscous friction only together with the back-EMF braking, so the motor's
datasheet supplies A Kt N / R and N^2 Kt Ke / R - the /rip/driver motor parameters of
--base (else the driver's defaults), each replaceable with --motor NAME=VALUE - and the
file gets them in /rip/driver next to the P they are consistent with.

`rip ident compare` runs the swing-up and tracking with the paper's nominal P and with the
identified ones in the controller, side by side (rip_studies.ident_compare): on the twin of
a params file of `rip ident fit`, or on seeded plants of a class, each identified from a
simulated experiment.
"""

from __future__ import annotations

import argparse
import json

from rip_bringup.assignments import parse_assignments
from rip_bringup.errors import RipToolError


class IdentFitError(RipToolError):
    """A motor datasheet or polarity given to `rip ident fit` is refused."""


def add_parser(subparsers) -> None:
    p = subparsers.add_parser('ident', help='identify your rig: fit P1..P7 to recorded '
                              'experiments', description=__doc__,
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest='ident_command', metavar='ACTION')
    sub.required = True
    f = sub.add_parser('fit', help='fit P1..P7 to experiment bags, write a params file')
    f.add_argument('bags', nargs='+', metavar='BAG', help='bag directories or .mcap files')
    f.add_argument('--out', metavar='FILE', help='params file to write (for --params)')
    f.add_argument('--base', metavar='FILE', help='params file to start from (e.g. the rig '
                   'set\'s rig.yaml); the identified values are set on top')
    f.add_argument('--json', action='store_true', help='print one JSON object')
    f.add_argument('--plot', metavar='DIR', help='write validation_<i>.png to DIR')
    f.add_argument('--motor', action='append', metavar='NAME=VALUE',
                   help='your motor\'s datasheet value, one of torque_constant, '
                   'back_emf_constant, armature_resistance, gear_ratio, amplifier_gain, '
                   'motor_polarity (driver parameter names; for bags with driver/voltage)')
    f.add_argument('--cutoff', type=float, default=None, metavar='HZ',
                   help='cut-off of the fit\'s low-pass [Hz] (default 4.5)')
    f.set_defaults(run=run_fit)
    from rip_studies.ident_compare import PLANT_CLASSES
    c = sub.add_parser('compare', help='swing-up and tracking with the paper\'s P and with '
                       'the identified P in the controller, side by side')
    c.add_argument('file', nargs='?', metavar='FILE', help='a params file of `rip ident fit`: '
                   'its twin (/rip/plant P) with the paper\'s P and with its model.P*')
    c.add_argument('--class', dest='plant_class', choices=sorted(PLANT_CLASSES),
                   help='seeded plants of a class instead of a file, each identified from '
                   'a simulated experiment: ' + '; '.join(
                       f'{k}: {v.description}' for k, v in PLANT_CLASSES.items()))
    c.add_argument('--draws', type=int, default=20, help='plants of the class (default 20)')
    c.add_argument('--seed', type=int, default=2024, help='seed of the draws (default 2024, '
                   'as the robustness sweep)')
    c.add_argument('--rate', type=float, default=100.0, metavar='HZ',
                   help='sample and control rate (default 100, the paper\'s rig)')
    c.add_argument('--delay', type=int, default=1, metavar='N',
                   help='samples of delay, plant and controller (default 1)')
    c.add_argument('--online-model', choices=('both', 'true', 'false'), default='both',
                   help='the controller\'s online plant model in the runs (default both)')
    c.add_argument('--true-model', action='store_true',
                   help='with --class: also run each draw with its true P in the controller')
    c.add_argument('--workers', type=int, default=None, metavar='N',
                   help='processes (default: all cores)')
    c.add_argument('--json', action='store_true', help='print one JSON object')
    c.set_defaults(run=run_compare)


def run_fit(args) -> int:
    from rip_ident import smoothing
    from rip_ident.bagio import read_bag
    from rip_ident.fit import identify
    from rip_ident.motor import identify_with_motor
    from rip_ident.paramfile import load_base, write_params
    from rip_model.regressor import NAMES

    base = load_base(args.base) if args.base else None
    motor, polarity = datasheet(base, args.motor)
    recordings = [read_bag(b) for b in args.bags]
    cutoff = args.cutoff or smoothing.DEFAULT_CUTOFF_HZ
    if all(r.volts is not None for r in recordings):
        result = identify_with_motor(recordings, motor, polarity, cutoff_hz=cutoff)
    else:
        result = identify(recordings, cutoff)
    written = write_params(args.out, result, base) if args.out else None
    plots = []
    if args.plot:
        from rip_ident.plots import plot_validation
        plots = plot_validation(result, args.plot)
    if args.json:
        print(json.dumps({**result.as_json(), 'out': str(written) if written else None,
                          'plots': [str(p) for p in plots]}))
        return 0
    print(f'{"":4s} {"value":>11s} {"95% +-":>10s} {"rel":>7s}')
    for n in NAMES:
        rel = result.ci[n] / abs(result.P[n]) * 100 if result.P[n] else float('inf')
        print(f'{n:4s} {result.P[n]:11.5g} {result.ci[n]:10.2g} {rel:6.2f}%')
    units = {'pendulum_zero_offset': 'rad'}
    for n, value in result.effects.items():
        print(f'{n} {value:.4g} +- {result.ci[n]:.2g} {units.get(n, "N m")}')
    r, v = result.residual_rms, result.validation_rms
    print(f'residual rms: arm {r["arm"]:.4g} N m, pendulum {r["pendulum"]:.4g} N m '
          f'({result.rows} rows, {result.outliers} outliers dropped)')
    print(f'twin on the held-out part: rms arm {v["arm"]:.4f} rad, pendulum '
          f'{v["pendulum"]:.4f} rad')
    m = result.motor
    if m is None:
        print('motor: not identified (no driver/voltage in the bags: P from the recorded effort)')
    else:
        print(f'motor (datasheet): A Kt N / R = {m.torque_per_volt:.5g} N m/V, N^2 Kt Ke / R = '
              f'{m.back_emf_damping:.4g} N m s/rad; identified total arm damping P6 + b = '
              f'{m.total_damping:.4g} +- {m.total_damping_ci:.2g} N m s/rad')
    for p in plots:
        print(f'plot: {p}')
    if written:
        print(f'wrote {written}')
    return 0


def datasheet(base: dict | None, items: list[str] | None):
    """
    Return (MotorParams, motor_polarity).

    The driver's defaults, then the /rip/driver motor parameters of the base file, then
    --motor NAME=VALUE.
    """
    from rip_ident.motor import MOTOR_NAMES
    from rip_ident.paramfile import DRIVER_KEY
    from rip_model.errors import ParameterError
    from rip_model.motor import MotorParams

    known = (*MOTOR_NAMES, 'motor_polarity')
    section = ((base or {}).get(DRIVER_KEY) or {}).get('ros__parameters') or {}
    values = {n: v for n, v in section.items() if n in known}
    given = parse_assignments(items, '--motor')
    unknown = sorted(set(given) - set(known))
    if unknown:
        raise IdentFitError(f'--motor: unknown name {unknown[0]!r}; known: {", ".join(known)}')
    values.update(given)
    polarity = values.pop('motor_polarity', 1)
    if polarity not in (1, -1):
        raise IdentFitError(f'motor_polarity must be 1 or -1, got {polarity!r}')
    try:
        return MotorParams(**values), polarity
    except (ParameterError, TypeError) as exc:
        raise IdentFitError(f'motor datasheet: {exc}') from None


def run_compare(args) -> int:
    from rip_bringup.errors import UsageError
    from rip_bringup.sweep import default_workers
    from rip_ident.paramfile import load_base
    from rip_studies import ident_compare as ic

    if (args.file is None) == (args.plant_class is None):
        raise UsageError('rip ident compare: give a params FILE or --class NAME (one of them)')
    if args.draws < 1 or args.seed < 0 or args.delay < 0 or not args.rate > 0:
        raise UsageError('--draws must be >= 1, --seed and --delay >= 0, --rate > 0')
    online = {'both': (True, False), 'true': (True,), 'false': (False,)}[args.online_model]
    condition = ic.ControlLoop(args.rate, args.delay)
    if args.file:
        result = ic.compare_file(load_base(args.file), condition, online, args.seed)
    else:
        result = ic.compare_class(ic.PLANT_CLASSES[args.plant_class], args.draws, args.seed,
                                  condition, online, args.true_model,
                                  args.workers or default_workers())
    if args.json:
        print(json.dumps(result))
        return 0
    if args.file:
        print(f'twin of {args.file}: {args.rate:g} Hz, delay {args.delay}')
    else:
        print(f'class {result["class"]} ({result["description"]}): {result["draws"]} draws, '
              f'seed {result["seed"]}, {args.rate:g} Hz, delay {args.delay}; identified at '
              f'{ic.IDENT_RATE_HZ:g} Hz, worst |error| % ' + ', '.join(
                  f'{n} {100 * e:.2f}' for n, e in result['worst_identification_error'].items())
              + (f'; identification failed on draws {result["identification_failed"]}'
                 if result['identification_failed'] else ''))
    print(f'{"model":10s} {"online":6s} {"balanced":>9s} {"never":>5s} {"falls":>5s} '
          f'{"swing-up p50/p95 s":>18s} {"rms e1 p50/p95 rad":>19s} {"max|q1| p95":>11s} '
          f'{"sat p50":>7s}  not balanced')
    for s in result['summary']:
        print(f'{s["model"]:10s} {str(s["online_model"]).lower():6s} '
              f'{s["balanced"]:>4d}/{s["runs"]:<4d} {s["never_caught"]:>5d} {s["falls"]:>5d} '
              f'{ic.fmt(s["swing_up_time_p50_s"]):>8s}/{ic.fmt(s["swing_up_time_p95_s"]):<9s} '
              f'{ic.fmt(s["rms_e1_p50_rad"]):>9s}/{ic.fmt(s["rms_e1_p95_rad"]):<9s} '
              f'{ic.fmt(s["max_abs_q1_p95_rad"]):>11s} '
              f'{_percent(s["saturation_p50"]):>7s}'
              f'  {s["not_balanced_draws"]}')
    for online_model, p in result['paired'].items():
        print(f'online_model {str(online_model).lower()}: the identified P balance draws '
              f'{p["rescued"]} the nominal P do not, and lose {p["lost"]}')
    print(f'{result["wall_time_s"]:.1f} s wall')
    return 0


def _percent(share: float | None) -> str:
    from rip_studies.ident_compare import fmt
    return '-' if share is None else f'{fmt(100 * share)}%'
