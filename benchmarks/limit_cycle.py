# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""The stick-slip cycle of each balance law under dry friction and a dead-zone.

Balancing a still reference (q_d = 0) from q2 = 0.1 rad for 30 s, with the arm's Coulomb
friction 0.05 N m, stiction 1.5 and a motor dead-zone of 0.03 N m on the true plant and
4000-count encoders, at 1 kHz and at 100 Hz with one sample of delay. Prints, per law and
told the losses or not (`fed`: both fed forward, rip_controller.compensation, the values
identified exactly; not told: the controller's defaults, which learn the arm's friction
online and feed that forward), the peak-to-peak arm and pendulum angles after 10 s: on the
paper's P, and the worst over --draws drawn plants (each P in [0.8, 1.2], seed 2024), with
the draws that did not stay balanced. Floor on the paper's P, with the friction learnt or
identified and fed in: arm <= 0.08 rad, pendulum <= 0.012 rad peak to peak. A final JSON
line with the figures.

    python benchmarks/limit_cycle.py [--draws 20] [--laws adaptive exact lqr]
"""

import argparse
import json
import math

import numpy as np

from rip_controller.closed_loop import ClosedLoopSetup, run_closed_loop
from rip_controller.gains import ControllerParams
from rip_controller.reference import ReferenceParams
from rip_model.effects import PlantEffects
from rip_model.params import PlantParams
from rip_sim.sensors import rig_sensors
from rip_studies.metrics import BALANCE
from rip_studies.sweep_plan import draw_plant

LOSSES = PlantEffects(coulomb_arm=0.05, stiction_ratio=1.5, deadzone=0.03)
FLOOR = {'arm': 0.08, 'pendulum': 0.012}
RATES = ((1000.0, 0), (100.0, 1))


def cycle(plant: PlantParams, rate: float, delay: int, law: str, fed: bool,
          seed: int) -> dict:
    sensors = rig_sensors(rate, delay_samples=delay, seed=seed)
    controller = ControllerParams(law=law, control_rate=rate, delay_samples=delay,
                                  arm_friction_compensation=LOSSES.coulomb_arm if fed else 0.0,
                                  deadzone_compensation=LOSSES.deadzone if fed else 0.0)
    setup = ClosedLoopSetup(plant=plant, sensors=sensors, controller=controller,
                            effects=LOSSES, duration=30.0, initial_state=(0.0, 0.1, 0.0, 0.0),
                            reference=ReferenceParams(type='constant', amplitude=0.0))
    s = run_closed_loop(setup).series
    late = s['time'] >= 10.0
    q2 = np.remainder(s['q2'][late] + math.pi, 2.0 * math.pi) - math.pi
    return {'arm': float(np.ptp(s['q1'][late])), 'pendulum': float(np.ptp(q2)),
            'balanced': bool(np.all(s['mode'][late] == BALANCE))}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--draws', type=int, default=20)
    ap.add_argument('--laws', nargs='+', default=['adaptive', 'exact', 'lqr'])
    args = ap.parse_args()
    nominal = PlantParams()
    plants = [draw_plant(nominal, 0.2, 2024, i).plant for i in range(args.draws)]
    rows = []
    print(f'{"law":9s} {"fed":5s} {"rate":>8s}  {"paper P: arm, pendulum p-p [rad]":>34s}  '
          f'{"worst of draws: arm, pendulum":>30s}  lost draws')
    for law in args.laws:
        for fed in (False, True):
            for rate, delay in RATES:
                paper = cycle(nominal, rate, delay, law, fed, 1)
                drawn = [cycle(p, rate, delay, law, fed, i) for i, p in enumerate(plants)]
                kept = [d for d in drawn if d['balanced']]
                row = {'law': law, 'fed_forward': fed, 'rate_hz': rate, 'delay_samples': delay,
                       'arm_pp_rad': paper['arm'], 'pendulum_pp_rad': paper['pendulum'],
                       'balanced': paper['balanced'],
                       'floor_met': (paper['balanced'] and paper['arm'] <= FLOOR['arm']
                                     and paper['pendulum'] <= FLOOR['pendulum']),
                       'draws_worst_arm_pp_rad': max((d['arm'] for d in kept), default=None),
                       'draws_worst_pendulum_pp_rad': max((d['pendulum'] for d in kept),
                                                          default=None),
                       'draws_median_arm_pp_rad': (float(np.median([d['arm'] for d in kept]))
                                                   if kept else None),
                       'draws_lost': [i for i, d in enumerate(drawn) if not d['balanced']]}
                rows.append(row)
                worst = ('-' if row['draws_worst_arm_pp_rad'] is None else
                         f'{row["draws_worst_arm_pp_rad"]:.3f}, '
                         f'{row["draws_worst_pendulum_pp_rad"]:.4f}')
                print(f'{law:9s} {str(fed).lower():5s} {rate:6g}Hz  '
                      f'{paper["arm"]:16.3f}, {paper["pendulum"]:.4f}'
                      f'{"" if paper["balanced"] else " (fell)":7s}  {worst:>30s}  '
                      f'{row["draws_lost"]}')
    print(json.dumps({'effects': {'coulomb_arm': LOSSES.coulomb_arm,
                                  'stiction_ratio': LOSSES.stiction_ratio,
                                  'deadzone': LOSSES.deadzone},
                      'counts_per_rev': 4000, 'draws': args.draws, 'floor': FLOOR,
                      'cycles': rows}))


if __name__ == '__main__':
    main()
