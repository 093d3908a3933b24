"""The identified file against the paper's nominal P in the controller, side by side.

For perturbed plants (the `uncertainty` scenario's draws: each P_i x U[0.7, 1.3], seed
2024), identify P from the headless experiment (rig sensors at 250 Hz), then run
`rip scenario run swing-up` and `rip scenario run rig-100hz` on that plant twice: with the
controller's model.P* the paper's nominal values, and with the identified ones. Prints a
table; the last line is JSON. The controller is whatever this checkout has.
    python benchmarks/ident_controller.py [--draws 5]
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys

from rip_bringup.scenarios import uncertain_plants
from rip_ident.fit import identify
from rip_ident.headless import run_experiment
from rip_ident.trials import rig_sensors
from rip_sim.params import PlantParams

SCENARIOS = ('swing-up', 'rig-100hz')


def scenario(name: str, plant: PlantParams, model: dict[str, float], extra=()) -> dict:
    cmd = [sys.executable, '-m', 'rip_bringup.cli', 'scenario', 'run', name, '--json']
    for item in extra:
        cmd += ['--set', item]
    for k, v in plant.as_dict().items():
        cmd += ['--set', f'{k}={v!r}']
    for k, v in model.items():
        cmd += ['--set', f'model.{k}={v!r}']
    run = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    if run.returncode not in (0, 1):
        return {'error': run.stderr.strip()[-300:]}
    r = json.loads(run.stdout.strip().splitlines()[-1])
    return {k: r.get(k) for k in ('balanced', 'swing_up_time_s', 'rms_e1_rad', 'max_abs_q2_rad',
                                  'saturation_fraction')}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--draws', type=int, default=5)
    args = ap.parse_args()
    nominal = PlantParams()
    plants, _ = uncertain_plants(nominal, args.draws)
    rows = []
    for i, (plant, _) in enumerate(plants):
        rec, _, _ = run_experiment(plant, rig_sensors(250.0, i))
        ident = identify([rec]).P
        row = {'draw': i, 'plant': plant.as_dict(), 'identified': ident}
        # The identified model may shrink the region G < 0 below the default catch angle; the
        # controller then refuses it, and the angles derived from that model are used.
        edge = math.acos(min(1.0, ident['P4'] / ident['P3']))
        angles = (f'catch_angle={0.8 * edge!r}', f'fall_angle={0.95 * edge!r}')
        for name in SCENARIOS:
            row[name] = {'nominal': scenario(name, plant, nominal.as_dict()),
                         'identified': scenario(name, plant, ident),
                         'nominal, angles of the identified G<0 region':
                             scenario(name, plant, nominal.as_dict(), angles),
                         'identified, angles of its G<0 region': scenario(name, plant, ident, angles)}
            for which in row[name]:
                r = row[name][which]
                if 'error' in r:
                    print(f'draw {i} {name:10s} {which:44s} refused: {r["error"]}', flush=True)
                    continue
                print(f'draw {i} {name:10s} {which:44s} balanced {r.get("balanced")!s:5s} '
                      f'swing-up {r.get("swing_up_time_s")} s  rms e1 {r.get("rms_e1_rad")}  '
                      f'max|q2| {r.get("max_abs_q2_rad")}  sat {r.get("saturation_fraction")}',
                      flush=True)
        rows.append(row)
    print(json.dumps(rows))


if __name__ == '__main__':
    main()
