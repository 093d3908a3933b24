# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""Identification: experiment plus fit over ROS, and the floors on seeded perturbed plants.

1. graph: `rip launch sim --experiment ident --lockstep --record` (plant, experiment node,
   recorder as processes) on a plant with P scaled by seeded U[0.7, 1.3] factors and rig
   sensors (4000 counts/rev, 0.001 rad noise, velocities from counts) at --rate Hz, then
   `rip ident fit --json`: wall times and errors (floor: experiment plus fit < 120 s);
2. headless: rip_ident.trials on --seeds seeded plants at 100 Hz and 1 kHz (or --rates):
   worst relative errors (floors P1..P5 3 %, P6, P7 20 %), share of true P inside the
   intervals (>= 90 %), worst rms twin errors on the held-out 10 s (<= 0.05 rad);
3. motor: rip_ident.trials.run_motor_trial on --seeds seeded plants and motors (Kt, Ke, R, A
   x U[0.8, 1.2] on the rig, the driver converting with its defaults) at 100 and 250 Hz (or
   --rates): worst errors of the fit from the volts with the rig's datasheet (floors as in
   2., the share inside its intervals included), of the identifiable combinations P_i / a
   and (P6 + b) / a with the default datasheet (floors 3 % for P1..P5, 5 % for the damping,
   20 % for P7), and of the fit from the driver's effort.

Run inside `source scripts/bootstrap` (LOCALHOST discovery). Last line: JSON.
    python benchmarks/ident.py [--seeds 20] [--first-seed 0] [--rate 250] [--no-graph] [--no-motor]
                               [--rates 100 250 1000]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from rip_ident.trials import perturbed_plant, run_motor_trial, run_trial
from rip_model.regressor import NAMES


def graph_run(rate: float, seed: int) -> dict:
    true = perturbed_plant(seed)
    with tempfile.TemporaryDirectory() as tmp:
        bag = Path(tmp) / 'bag'
        sets = [f'plant.sample_rate={rate}', 'plant.counts_per_rev=4000',
                'plant.angle_noise_std=0.001', 'plant.velocity_from_angles=true',
                'plant.velocity_cutoff_hz=30.0', f'plant.seed={seed}',
                *(f'plant.{k}={v!r}' for k, v in true.as_dict().items())]
        cmd = [sys.executable, '-m', 'rip_bringup.cli', 'launch', 'sim', '--experiment', 'ident',
               '--lockstep', '--record', str(bag)]
        for s in sets:
            cmd += ['--set', s]
        start = time.perf_counter()
        launch = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
        t_exp = time.perf_counter() - start
        if launch.returncode != 0:
            raise SystemExit(f'launch failed ({launch.returncode}): {launch.stderr[-2000:]}')
        start = time.perf_counter()
        fit = subprocess.run([sys.executable, '-m', 'rip_bringup.cli', 'ident', 'fit', str(bag),
                              '--json', '--out', str(Path(tmp) / 'my_rig.yaml')],
                             capture_output=True, text=True, timeout=300)
        t_fit = time.perf_counter() - start
        if fit.returncode != 0:
            raise SystemExit(f'fit failed: {fit.stderr}')
        result = json.loads(fit.stdout.strip().splitlines()[-1])
    truth = true.as_dict()
    return {'rate_hz': rate, 'experiment_wall_s': round(t_exp, 1), 'fit_wall_s': round(t_fit, 1),
            'total_wall_s': round(t_exp + t_fit, 1),
            'rel_error_pct': {n: round(100 * (result[n] - truth[n]) / truth[n], 3) for n in NAMES},
            'validation_rms_rad': result['validation_rms_rad']}


def sweep(rate: float, seeds: range) -> dict:
    start = time.perf_counter()
    rows = [run_trial(s, rate) for s in seeds]
    wall = time.perf_counter() - start
    worst = {n: round(100 * max(abs(r['rel_error'][n]) for r in rows), 3) for n in NAMES}
    inside = sum(sum(r['inside'].values()) for r in rows) / (7 * len(rows))
    val = {k: round(max(r['validation_rms_rad'][k] for r in rows), 4) for k in ('arm', 'pendulum')}
    ok = (all(worst[n] <= 3.0 for n in NAMES[:5]) and all(worst[n] <= 20.0 for n in NAMES[5:])
          and inside >= 0.9 and max(val.values()) <= 0.05)
    return {'rate_hz': rate, 'seeds': [seeds.start, seeds.stop - 1], 'worst_rel_error_pct': worst,
            'coverage': round(inside, 3), 'worst_validation_rms_rad': val,
            'wall_per_trial_s': round(wall / len(seeds), 2), 'floors_met': ok}


def motor_sweep(rate: float, seeds: range) -> dict:
    start = time.perf_counter()
    rows = [run_motor_trial(s, rate) for s in seeds]
    wall = time.perf_counter() - start

    def worst(key):
        return {n: round(100 * max(abs(r['rel_error'][key][n]) for r in rows), 3) for n in NAMES}
    ratios = {n: round(100 * max(abs(r['ratio_error'][n]) for r in rows), 3)
              for n in rows[0]['ratio_error']}
    true_sheet = worst('volts, true datasheet')
    val = round(max(max(r['validation_rms_rad']['volts, true datasheet'].values()) for r in rows), 4)
    inside = (sum(sum(r['inside']['volts, true datasheet'].values()) for r in rows)
              / (7 * len(rows)))
    ok = (all(true_sheet[n] <= 3.0 for n in NAMES[:5]) and all(true_sheet[n] <= 20.0 for n in NAMES[5:])
          and inside >= 0.9
          and all(ratios[n] <= 3.0 for n in NAMES[:5]) and ratios['P6+b'] <= 5.0
          and ratios['P7'] <= 20.0 and val <= 0.05)
    return {'rate_hz': rate, 'seeds': [seeds.start, seeds.stop - 1],
            'worst_rel_error_pct_true_datasheet': true_sheet,
            'worst_ratio_error_pct_default_datasheet': ratios,
            'worst_rel_error_pct_from_effort': worst('effort'),
            'coverage_true_datasheet': round(inside, 3), 'worst_validation_rms_rad': val,
            'wall_per_trial_s': round(wall / len(seeds), 2), 'floors_met': ok}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--seeds', type=int, default=20, help='plants per rate')
    ap.add_argument('--first-seed', type=int, default=0, help='seeds first .. first + seeds - 1')
    ap.add_argument('--rate', type=float, default=250.0, help='graph run sampling rate [Hz]')
    ap.add_argument('--no-graph', action='store_true')
    ap.add_argument('--no-motor', action='store_true')
    ap.add_argument('--rates', type=float, nargs='+', metavar='HZ',
                    help='sampling rates of both sweeps (default: 100 and 1000 Hz headless, '
                    '100 and 250 Hz motor)')
    args = ap.parse_args()
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    out = {}
    if not args.no_graph:
        g = graph_run(args.rate, seed=101 + args.first_seed)
        print(f'graph, lock-step at {g["rate_hz"]:g} Hz: experiment {g["experiment_wall_s"]} s '
              f'+ fit {g["fit_wall_s"]} s = {g["total_wall_s"]} s wall (floor 120 s)')
        print(f'  errors %: {g["rel_error_pct"]}; twin rms {g["validation_rms_rad"]}')
        out['graph'] = g
    for rate in args.rates or (100.0, 1000.0):
        s = sweep(rate, seeds)
        print(f'headless {rate:g} Hz, seeded plants {s["seeds"][0]}..{s["seeds"][1]}: worst |error| % '
              f'{s["worst_rel_error_pct"]}, coverage {s["coverage"]:.3f}, worst twin rms '
              f'{s["worst_validation_rms_rad"]}, {s["wall_per_trial_s"]} s per trial, '
              f'floors {"met" if s["floors_met"] else "NOT met"}')
        out[f'headless_{int(rate)}hz'] = s
    for rate in (() if args.no_motor else args.rates or (100.0, 250.0)):
        m = motor_sweep(rate, seeds)
        print(f'motor {rate:g} Hz, seeded plants and motors {m["seeds"][0]}..{m["seeds"][1]}: worst |error| % with '
              f'the rig\'s datasheet {m["worst_rel_error_pct_true_datasheet"]} (coverage '
              f'{m["coverage_true_datasheet"]:.3f}); identifiable '
              f'combinations with the default datasheet {m["worst_ratio_error_pct_default_datasheet"]}; '
              f'from the driver\'s effort {m["worst_rel_error_pct_from_effort"]}; worst twin rms '
              f'{m["worst_validation_rms_rad"]} rad, {m["wall_per_trial_s"]} s per trial, floors '
              f'{"met" if m["floors_met"] else "NOT met"}')
        out[f'motor_{int(rate)}hz'] = m
    print(json.dumps(out))


if __name__ == '__main__':
    main()
