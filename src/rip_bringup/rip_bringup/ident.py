"""`rip ident fit BAG... [--out FILE] [--json] [--plot DIR] [--base FILE]`: identify P1..P7.

Reads the joint_states (angles, applied torque) and the experiment phases of each bag
(recorded with `rip launch sim|rig --experiment ident --record DIR`), fits P1..P7 by weighted
least squares on the regressor of the equations of motion (rip_ident.fit), reports every P
with the half-width of its 95 % interval, the residuals and the rms angle errors of the
identified model simulated over the held-out part with the recorded torque, and writes the
params file (the plant's P for the twin, the controller's model.P*). Nothing is written when
the fit fails. A bag without the phases is fitted whole but for its last 11 s, held out.
"""

from __future__ import annotations

import argparse
import json

from rip_bringup.errors import RipToolError


class IdentFitError(RipToolError):
    """The identification failed (bad bag, too little excitation, no valid P)."""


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
    f.add_argument('--cutoff', type=float, default=None, metavar='HZ',
                   help='cut-off of the fit\'s low-pass [Hz] (default 6)')
    f.set_defaults(run=run_fit)


def run_fit(args) -> int:
    from rip_ident import smoothing
    from rip_ident.bagio import read_bag
    from rip_ident.errors import IdentError
    from rip_ident.fit import identify
    from rip_ident.paramfile import load_base, write_params
    from rip_sim.regressor import NAMES

    try:
        base = load_base(args.base) if args.base else None
        recordings = [read_bag(b) for b in args.bags]
        result = identify(recordings, args.cutoff or smoothing.DEFAULT_CUTOFF_HZ)
        written = write_params(args.out, result, base) if args.out else None
        plots = []
        if args.plot:
            from rip_ident.plots import plot_validation
            plots = plot_validation(result, args.plot)
    except IdentError as exc:
        raise IdentFitError(str(exc)) from exc
    if args.json:
        print(json.dumps({**result.as_json(), 'out': str(written) if written else None,
                          'plots': [str(p) for p in plots]}))
        return 0
    print(f'{"":4s} {"value":>11s} {"95% +-":>10s} {"rel":>7s}')
    for n in NAMES:
        rel = result.ci[n] / abs(result.P[n]) * 100 if result.P[n] else float('inf')
        print(f'{n:4s} {result.P[n]:11.5g} {result.ci[n]:10.2g} {rel:6.2f}%')
    r, v = result.residual_rms, result.validation_rms
    print(f'residual rms: arm {r["arm"]:.4g} N m, pendulum {r["pendulum"]:.4g} N m '
          f'({result.rows} rows, {result.outliers} outliers dropped)')
    print(f'twin on the held-out part: rms arm {v["arm"]:.4f} rad, pendulum '
          f'{v["pendulum"]:.4f} rad')
    for p in plots:
        print(f'plot: {p}')
    if written:
        print(f'wrote {written}')
    return 0
