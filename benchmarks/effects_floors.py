# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""The rig's effects against the balance laws: balanced fraction and tracking, per effect.

Runs `rip scenario sweep swing-up` (swing-up, catch, then tracking 0.5 sin(0.5 t), scored
over the last 20 s of 40; 4000-count encoders; each P of every draw in [0.8, 1.2]) at one
control rate and delay, for every balance law given, under no effect, each effect of
docs/how-to/rig-effects.md alone, and all of them together. It prints per law and effect:
  - the balanced fraction (floor: 1.0 for every effect, alone and together);
  - rms e1, median over the draws;
  - the tracking check per draw: rms e1 under the effect at most 1.5 times the same draw's
    without it, plus 0.01 rad (draws balanced in both), the draws that fail it and the worst
    margin (rms e1 - 1.5 rms e1 without - 0.01, negative: met);
and the sweep's simulated seconds per wall second with the effects on (floor: 2000 at
100 Hz on a 2-core machine); a final JSON line with the figures.

With --told the controller is told the effects as `rip ident fit` would (a params file's
arm_friction_compensation, deadzone_compensation and pendulum_offset), TOLD_SHARE of each
true value: an identification at the edge of its floor, 10 % low. --set KEY=VALUE (the
sweep's own, repeatable) changes a parameter for every condition, e.g. a gain (k3=40): the
tracking check then compares each draw with its own run at that gain without the effect.

    python benchmarks/effects_floors.py [--rate 100] [--delay 1] [--draws 100]
                                        [--laws adaptive exact lqr] [--told] [--workers N]
                                        [--set KEY=VALUE ...]
"""

import argparse
import json
import os

from rip_bringup.cli import build_parser
from rip_bringup.sweep import Progress, default_workers, execute, plan_sweep

FLOOR_THROUGHPUT = 2000.0
TRACKING_RATIO, TRACKING_SLACK = 1.5, 0.01   # rms e1 <= 1.5 x without + 0.01 rad
NONE = 'none'
ALONE = ('coulomb_arm=0.05', 'coulomb_pendulum=0.002',
         'coulomb_arm=0.05+coulomb_pendulum=0.002+stiction_ratio=1.5', 'deadzone=0.03',
         'pendulum_zero_offset=0.03', 'pendulum_zero_offset=-0.03', 'arm_zero_offset=0.1',
         'arm_zero_offset=-0.1', 'arm_spring=0.01',
         'push_rate=0.2+push_torque=0.05+push_duration=0.1')
TOGETHER = ('coulomb_arm=0.05+coulomb_pendulum=0.002+stiction_ratio=1.5+deadzone=0.03'
            '+arm_spring=0.01+pendulum_zero_offset=0.03+arm_zero_offset=0.1'
            '+push_rate=0.2+push_torque=0.05+push_duration=0.1')
EFFECTS = (NONE, *ALONE, TOGETHER)
TOLD_SHARE = 0.9
TOLD = {'coulomb_arm': 'arm_friction_compensation', 'deadzone': 'deadzone_compensation',
        'pendulum_zero_offset': 'pendulum_offset'}


def told(spec: str) -> str:
    """`spec` with what identification would tell the controller of its effects."""
    if spec == NONE:
        return spec
    items = dict(item.split('=') for item in spec.split('+'))
    extra = [f'{TOLD[k]}={TOLD_SHARE * float(v):g}' for k, v in items.items() if k in TOLD]
    return '+'.join([spec, *extra])


def tracking(runs, baseline) -> dict:
    """The per-draw tracking check of the module docstring against the runs without effect."""
    base = {r.draw: r for r in baseline}
    margins = []
    for r in runs:
        b = base[r.draw]
        if r.balanced and b.balanced and r.rms_e1_rad is not None and b.rms_e1_rad is not None:
            margins.append((r.rms_e1_rad - TRACKING_RATIO * b.rms_e1_rad - TRACKING_SLACK,
                            r.draw))
    failed = sorted(d for m, d in margins if m > 0.0)
    worst = max(margins) if margins else (None, None)
    return {'tracking_failed_draws': failed, 'tracking_worst_margin_rad': worst[0],
            'tracking_worst_draw': worst[1]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--rate', default='100')
    ap.add_argument('--delay', default='1')
    ap.add_argument('--draws', default='100')
    ap.add_argument('--laws', nargs='+', default=['adaptive', 'exact', 'lqr'])
    ap.add_argument('--seed', default='2024')
    ap.add_argument('--told', action='store_true',
                    help='tell the controller the effects as identification would')
    ap.add_argument('--workers', type=int, default=default_workers())
    ap.add_argument('--set', action='append', default=[], metavar='KEY=VALUE',
                    help='a parameter for every condition (the sweep\'s --set)')
    args = ap.parse_args()
    effects = [told(e) for e in EFFECTS] if args.told else list(EFFECTS)
    argv = ['scenario', 'sweep', 'swing-up', '--draws', args.draws, '--seed', args.seed,
            '--rates', args.rate, '--delays', args.delay, '--counts', '4000',
            '--spread', '0.2', '--set', 'frequency=0.5', '--law', *args.laws,
            '--effects', *effects, *(w for s in args.set for w in ('--set', s))]
    plan = plan_sweep(build_parser().parse_args(argv))
    load_before = os.getloadavg()
    result, per_condition = execute(plan, args.workers, None, Progress(len(plan.tasks)))
    load_after = os.getloadavg()
    runs = {(c.law, c.effects): r for c, r in zip(plan.conditions, per_condition)}
    rows = []
    for law in args.laws:
        for effects in (told(e) for e in EFFECTS) if args.told else EFFECTS:
            entry = next(c for c in result['conditions']
                         if c['law'] == law and c['effects'] == effects)
            row = {'law': law, 'effects': effects,
                   'balanced_fraction': entry['balanced_fraction'],
                   'failed_draws': [d['draw'] for d in entry['failed_draws']],
                   'rms_e1_p50_rad': entry['rms_e1_p50_rad']}
            if effects != NONE:
                row.update(tracking(runs[(law, effects)], runs[(law, NONE)]))
            rows.append(row)
    with_effects = [r for c, rs in zip(plan.conditions, per_condition) if c.effects != NONE
                    for r in rs]
    sim = sum(r.sim_time_s for r in with_effects)
    busy = sum(r.wall_time_s for r in with_effects)
    print(f'rip {" ".join(argv[1:])}  ({args.workers} workers)')
    print(f'{"law":9s} {"effects":44s} {"balanced":>8s} {"rms e1 p50":>10s} '
          f'{"tracking: failed draws, worst margin":>38s}')
    for r in rows:
        worst = r.get('tracking_worst_margin_rad')
        track = ('-' if r['effects'] == NONE else
                 f'{len(r["tracking_failed_draws"])}, {worst:+.4f} rad (draw '
                 f'{r["tracking_worst_draw"]})' if worst is not None else 'no pair')
        print(f'{r["law"]:9s} {r["effects"][:44]:44s} {r["balanced_fraction"]:8.2f} '
              f'{r["rms_e1_p50_rad"] or float("nan"):10.4f} {track:>38s}')
    rate = result['sim_s_per_wall_s']
    print(f'sweep: {result["runs"]} runs, {result["sim_time_s"]:.0f} simulated s in '
          f'{result["wall_time_s"]:.1f} s wall: {rate:.0f} sim s per wall s (floor '
          f'{FLOOR_THROUGHPUT:g}); the runs with effects: {sim / busy:.0f} sim s per s of '
          f'loop per worker; load {load_before[0]:.2f} -> {load_after[0]:.2f}')
    print(json.dumps({
        'rate_hz': float(args.rate), 'delay_samples': int(args.delay),
        'draws': int(args.draws), 'seed': int(args.seed), 'reference': '0.5 sin(0.5 t)',
        'controller_told': TOLD_SHARE if args.told else None,
        'set': ' '.join(args.set),
        'conditions': rows,
        'sim_s_per_wall_s': rate, 'effects_sim_s_per_loop_s': sim / busy,
        'throughput_floor': FLOOR_THROUGHPUT, 'workers': args.workers,
        'load_before': load_before[0], 'load_after': load_after[0]}))


if __name__ == '__main__':
    main()
