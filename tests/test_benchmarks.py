# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""Every benchmark ends its output with one JSON line of its figures, so runs can be compared.

Each script's last print is print(json.dumps(...)) (read from its source); the cheap ones run
here with tiny durations and their last line of output is parsed.
"""

import ast
import importlib.util
import json
import os
import shlex
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rip_studies.metrics import MODES

BENCHMARKS = Path(__file__).resolve().parent.parent / 'benchmarks'


def last_print(source: str) -> ast.Call:
    prints = [node for node in ast.walk(ast.parse(source)) if isinstance(node, ast.Call)
              and isinstance(node.func, ast.Name) and node.func.id == 'print']
    return max(prints, key=lambda node: (node.lineno, node.col_offset))


@pytest.mark.parametrize('script', sorted(p.name for p in BENCHMARKS.glob('*.py')))
def test_the_last_print_is_a_json_line(script):
    call = last_print((BENCHMARKS / script).read_text())
    arg = call.args[0] if len(call.args) == 1 and not call.keywords else None
    assert (isinstance(arg, ast.Call) and isinstance(arg.func, ast.Attribute)
            and arg.func.attr == 'dumps' and getattr(arg.func.value, 'id', '') == 'json'), (
        f'{script}: the last print (line {call.lineno}) is not print(json.dumps(...))')


def final_json(script: str, *args: str) -> dict:
    env = {**os.environ, 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}
    done = subprocess.run([sys.executable, str(BENCHMARKS / script), *args], env=env,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_bag_analyze_on_a_two_second_bag():
    figures = final_json('bag_analyze.py', '--duration', '2', '--repeat', '1')
    assert figures['benchmark'] == 'bag_analyze' and figures['samples'] == 2000   # 2 s, 1 kHz


def test_effects_floors_on_two_draws():
    figures = final_json('effects_floors.py', '--draws', '2', '--laws', 'adaptive', '--told',
                         '--workers', '1')
    rows = figures['conditions']
    assert len(rows) == 12 and rows[0]['effects'] == 'none'
    assert 'arm_friction_compensation=0.045' in rows[1]['effects']
    assert all(0.0 <= r['balanced_fraction'] <= 1.0 for r in rows)
    assert all('tracking_failed_draws' in r for r in rows[1:])


def test_effects_floors_sets_a_parameter_for_every_condition():
    # no pumping: the pendulum starts hanging at rest and is never caught, under any effect
    figures = final_json('effects_floors.py', '--draws', '1', '--laws', 'lqr', '--workers', '1',
                         '--set', 'swing_gain=0')
    assert figures['set'] == 'swing_gain=0'
    assert [r['balanced_fraction'] for r in figures['conditions']] == [0.0] * 12


def test_limit_cycle_on_the_paper_plant_and_one_draw():
    figures = final_json('limit_cycle.py', '--draws', '1', '--laws', 'exact')
    cycles = figures['cycles']
    assert [(c['fed_forward'], c['rate_hz']) for c in cycles] == [
        (False, 1000.0), (False, 100.0), (True, 1000.0), (True, 100.0)]
    assert all(c['floor_met'] for c in cycles if c['fed_forward'])   # tests/test_rig_losses


def test_driver_timing_against_the_stand_ins_briefly():
    figures = final_json('driver_timing.py', '--no-sim', '--standin-duration', '0.2',
                         '--rates', '250', '--timings', 'hardware,software')
    runs = figures['standin']
    assert [(r['timing'], r['cycles'], r['answers']) for r in runs] == [
        ('hardware', 50, 50), ('software', 50, 50)]
    for r in runs:   # every answer is accounted for once
        assert r['answers'] == (r['written_in_cycle'] + r['stale'] + r['written_in_next_cycle']
                                + r['written_after_cycle'])
    assert set(figures['floors']['hardware_commands_within_their_cycle']) == {'250'}


def soak_module():
    spec = importlib.util.spec_from_file_location('soak', BENCHMARKS / 'soak.py')
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_soak_counts_falls_after_catches_and_entries_into_safe():
    """The soak's judges on a series built by hand (a real run is the benchmark's business:
    its floor needs SCHED_FIFO, which the suite's namespace does not grant)."""
    soak = soak_module()
    balance, swing = soak.BALANCE, MODES.index('SWING_UP')
    # caught at 1, out at 3 (a fall); caught at 5, out at 7 (a fall); caught at 9, held
    mode = np.array([swing, balance, balance, balance, swing, balance, balance, balance,
                     swing, balance, balance])
    q2 = np.array([3.0, 0.1, 0.2, 0.9, 2.0, 0.1, 0.2, 0.8, 1.5, 0.1, 0.05])
    assert soak.falls({'mode': mode, 'q2': q2}, 0.7) == 2
    assert soak.falls({'mode': mode, 'q2': np.minimum(q2, 0.5)}, 0.7) == 0
    assert soak.safe_entries(['SWING_UP', 'BALANCE', 'SAFE', 'SAFE', 'IDLE', 'SAFE']) == 2
    assert soak.safe_entries(['SWING_UP', 'BALANCE']) == 0


def test_results_page_is_made_from_the_json_lines(tmp_path):
    folder = tmp_path / '2026-01-02'
    folder.mkdir()
    (folder / 'soak.json').write_text('progress line\n' + json.dumps(
        {'benchmark': 'soak', 'floor_met': True, 'runs': [{'run': 1, 'falls': 0},
                                                          {'run': 2, 'falls': 0}]}))
    (folder / 'soak.cmd').write_text('python benchmarks/soak.py --runs 2\n')
    (folder / 'kernels.json').write_text(json.dumps(
        {'benchmark': 'kernel_identity', 'digests': {'scenario a': {'x': 'ab', 'y': 'ab'}}}))
    assert final_json('results_page.py', str(folder))['sections'] == ['kernels', 'soak']
    page = (tmp_path / '2026-01-02.md').read_text()
    assert '| digests | x | y |' in page and '| scenario a | ab | ab |' in page
    assert '| run | falls |' in page and '| 2 | 0 |' in page
    assert 'python benchmarks/soak.py --runs 2' in page and '| floor_met | True |' in page


def test_record_keeps_the_figures_with_how_when_and_where_they_ran(tmp_path):
    folder = tmp_path / '2026-01-03'
    study = ('import json; print("progress"); '
             'print(json.dumps({"benchmark": "study", "balanced": 0.98}))')
    done = final_json('record.py', str(folder / 'study'), '--', sys.executable, '-c', study)
    kept = json.loads((folder / 'study.json').read_text())
    assert kept['figures'] == {'benchmark': 'study', 'balanced': 0.98}
    assert done['written'] == str(folder / 'study.json') and kept['run']['exit_code'] == 0
    assert shlex.split(kept['run']['command'])[-1] == study and kept['run']['commit']
    assert f'{os.cpu_count()} CPUs' in kept['run']['machine']
    final_json('results_page.py', str(folder))
    page = (tmp_path / '2026-01-03.md').read_text()
    assert f'at commit `{kept["run"]["commit"]}`' in page and '| balanced | 0.98 |' in page
    # a command without a JSON line last: nothing written, exit 2
    silent = subprocess.run([sys.executable, str(BENCHMARKS / 'record.py'), str(folder / 'x'),
                             '--', sys.executable, '-c', 'print("no json")'],
                            capture_output=True, text=True, timeout=60)
    assert silent.returncode == 2 and not (folder / 'x.json').exists()
    assert 'printed no JSON line last' in silent.stderr
    missing = subprocess.run([sys.executable, str(BENCHMARKS / 'record.py'), str(folder / 'y'),
                              '--', 'no-such-command-here'], capture_output=True, text=True,
                             timeout=60)
    assert missing.returncode == 2 and 'cannot run no-such-command-here' in missing.stderr
