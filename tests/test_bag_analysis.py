# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""`rip bag analyze` and `rip bag rerun` on a recorded lock-step run and on the fixture.

The run: `rip launch sim --lockstep --duration 8 --record DIR`, the sim set (paper gains,
ideal sensors at 1 kHz, hanging start so swing-up, sine reference) - the headless
ClosedLoopSetup(duration=8) defaults. Expected agreement with the headless run: the states
are the headless ones (tests/test_graph_lockstep.py), so rms_e1 and max |q2| agree to
METRIC_TOLERANCE (relative; measured: equal to the last digit); the bag's torque is the
applied one (effort, one sample behind the command) and its mode the latest received before
the sample (one or a few samples behind: the latched mode message takes its own path to
the recorder), so rms_u agrees to 1e-2 relative, swing_up_time to MODE_LAG_S.
The plant starts only when the recorder has matched every loop topic, so the bag is complete
from t = 0 (no flaky coverage); the rerun pairs commands through the applied torque in the
next sample (effort) and must reproduce every one to ROUND_OFF.
"""

import csv
import dataclasses
import json
import shutil
from collections import defaultdict

import numpy as np
import pytest

from functools import partial

import bag_checks
from bag_checks import FIXTURE

# analyze and rerun read a 8 s, 1 kHz bag twice over (completeness, then the series): seconds
# on a quiet machine, more than a minute with the load at 13 on 2 cores
rip = partial(bag_checks.rip, timeout=300)
from graph_helpers import RIP
from node_processes import NodeProcess
from rip_bag import layout, msgdef
from rip_bag.bag_metadata import Topic
from rip_bag.reader import BagReader
from rip_bag.writer import BagWriter
from rip_controller.closed_loop import ClosedLoopSetup, run_closed_loop
from rip_msgs import names
from rip_studies.loop_topics import read_recording
from rip_studies.metrics import run_metrics
from rip_studies.recorded_run import events, latest_index, paired_index, series
from rip_studies.rerun import ROUND_OFF, rerun

DURATION = 8.0
METRIC_TOLERANCE = 1e-6
MODE_LAG_S = 0.01        # the mode message reaches the recorder up to a few samples late
MODE_AGREEMENT = 0.995   # per-sample mode agreement of the rerun, for the same reason


@pytest.fixture(scope='module')
def run(tmp_path_factory):
    """(bag directory, headless metrics of the same set-up)."""
    tmp = tmp_path_factory.mktemp('lockstep')
    launch = NodeProcess([*RIP, 'launch', 'sim', '--lockstep',
                          '--duration', str(DURATION), '--record', str(tmp / 'run')],
                         tmp, 'launch')
    try:
        code = launch.wait(300)     # lock-step runs at the pace of a starved recorder on a busy machine
    finally:
        launch.stop()
    assert code == 0, launch.stderr[-3000:]
    headless = run_metrics(run_closed_loop(ClosedLoopSetup(duration=DURATION)).series, 0.0,
                           1.0).as_dict()
    return tmp / 'run', headless


def _json(*args):
    result = rip('bag', *args)
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout)


def _lost(bag) -> int:
    with BagReader(bag) as reader:
        return int(dict(reader.metadata())['rip_recording']['lost_total'])


def test_analyze_agrees_with_the_headless_run(run):
    bag, headless = run
    got = _json('analyze', str(bag), '--json')
    assert got['balanced'] is headless['balanced'] is True
    for metric in ('rms_e1_rad', 'max_abs_q2_rad'):
        assert got[metric] == pytest.approx(headless[metric], rel=METRIC_TOLERANCE)
    assert got['rms_u_Nm'] == pytest.approx(headless['rms_u_Nm'], rel=1e-2)
    assert abs(got['swing_up_time_s'] - headless['swing_up_time_s']) <= MODE_LAG_S
    assert got['u_max_Nm'] == 1.0 and 0.0 < got['saturation_fraction'] < 1.0
    timing = got['loop_timing']
    assert timing['period_p50_s'] == pytest.approx(0.001)
    # the plant started only when the recorder had matched every loop topic: nothing missed
    assert timing['samples'] == 8000 and timing['gaps'] == 0
    assert timing['command_coverage'] == 1.0
    assert got['recording'] == {'complete': True, 'problems': []}


def test_analyze_writes_figures_and_one_csv_per_topic(run, tmp_path):
    bag, _ = run
    got = _json('analyze', str(bag), '--json', '--plot', str(tmp_path / 'fig'),
                '--csv', str(tmp_path / 'csv'))
    assert sorted(p.name for p in (tmp_path / 'fig').glob('*.png')) == ['adaptation.png',
                                                                       'tracking.png']
    with BagReader(bag) as reader:
        counts = {name: t.message_count for name, t in reader.topics.items()}
    with open(tmp_path / 'csv' / 'rip__joint_states.csv') as f:
        rows = list(csv.reader(f))
    assert rows[0] == ['log_time_ns', 'stamp_ns', 'q1', 'q2', 'dq1', 'dq2', 'effort']
    timing = got['loop_timing']
    recorded = timing['samples'] + timing['resent_samples']
    assert len(rows) - 1 == counts['/rip/joint_states'] == recorded
    assert len(got['csv']) == sum(1 for n in counts.values() if n)


def test_rerun_reproduces_the_recorded_commands(run):
    bag, _ = run
    assert _lost(bag) == 0, 'the recorder reported losses (machine overloaded?)'
    result = rip('bag', 'rerun', str(bag))
    assert result.returncode == 0 and 'reproduced within round-off' in result.stdout
    got = _json('rerun', str(bag), '--json')
    # paired through the applied torque in the next sample: every sample but the last
    assert got['samples'] == 8000 and got['compared'] == got['expected'] == 7999
    assert got['pairing'] == 'effort' and got['reproduced'] is True
    assert got['max_abs_diff_Nm'] < ROUND_OFF and got['differing'] == 0
    assert got['same_transitions'] and got['mode_agreement'] >= MODE_AGREEMENT


def test_rerun_with_other_gains_reports_differences(run):
    bag, _ = run
    result = rip('bag', 'rerun', str(bag), '--set', 'k3=30')
    assert result.returncode == 1 and 'NOT reproduced' in result.stdout
    got = json.loads(rip('bag', 'rerun', str(bag), '--set', 'k3=30', '--json').stdout)
    assert got['differing'] > 100 and got['max_abs_diff_Nm'] > 1e-3
    assert got['overrides'] == {'k3': 30}


def test_rerun_does_not_depend_on_the_recorded_commands_or_their_order(run):
    bag, _ = run
    with BagReader(bag) as reader:
        rec = read_recording(reader)
    assert rerun(rec).reproduced
    # no torque_cmd at all, or in a scrambled receive order: the same verdict
    none = dataclasses.replace(rec, command_log_ns=rec.command_log_ns[:0],
                               command=rec.command[:0])
    scrambled = dataclasses.replace(rec, command_log_ns=rec.command_log_ns[::-1].copy())
    for variant in (none, scrambled):
        result = rerun(variant)
        assert result.reproduced and result.pairing == 'effort' and result.compared == 7999


def test_rerun_of_a_recording_with_samples_missing_is_not_reproduced(run):
    bag, _ = run
    with BagReader(bag) as reader:
        rec = read_recording(reader)
    keep = np.ones(len(rec.stamp_ns), dtype=bool)
    keep[[100, 4000]] = False
    cut = dataclasses.replace(rec, sample_log_ns=rec.sample_log_ns[keep],
                              stamp_ns=rec.stamp_ns[keep], state=rec.state[keep],
                              effort=rec.effort[keep])
    result = rerun(cut)
    assert not result.reproduced and result.compared < result.expected == 7997
    assert 'misses data' in result.format()


def _copy_bag(src, dst, drop):
    """A copy of bag `src` at `dst` without the messages for which drop(topic, k) is true
    (k counts from 0 per topic); metadata records copied."""
    counts = defaultdict(int)
    with BagReader(src) as reader, BagWriter(layout.new_bag(dst)) as out:
        channels = {name: out.add_topic(Topic(name, t.type, t.offered_qos, t.type_hash),
                                        msgdef.message_definition(t.type))
                    for name, t in reader.topics.items()}
        for m in reader.raw():
            k = counts[m.topic]
            counts[m.topic] += 1
            if not drop(m.topic, k):
                out.write(channels[m.topic], m.data, m.log_time, m.publish_time, m.sequence)
        for name, data in reader.metadata():
            out.add_metadata(name, data)


def test_a_recording_that_misses_data_says_so(run, tmp_path):
    bag, _ = run
    js, cmd = names.qualified(names.JOINT_STATES), names.qualified(names.TORQUE_CMD)
    _copy_bag(bag, tmp_path / 'holes',
              lambda topic, k: (topic == cmd and k < 50) or (topic == js and k in (10, 11)))
    info = rip('bag', 'info', str(tmp_path / 'holes'))
    assert info.returncode == 0, info.stderr
    assert 'INCOMPLETE' in info.stdout
    assert f'{cmd}: the first 50 messages were published before' in info.stdout
    assert f'{js}: 2 messages missing' in info.stdout
    analyzed = rip('bag', 'analyze', str(tmp_path / 'holes'), '--json')
    problems = json.loads(analyzed.stdout)['recording']['problems']
    assert 'misses data' in analyzed.stderr
    assert any('2 samples missing (gaps in the stamps)' in p for p in problems)
    assert any('torque_cmd: 7950 commands recorded for 7998 samples' in p for p in problems)
    rerun_result = rip('bag', 'rerun', str(tmp_path / 'holes'))
    assert rerun_result.returncode == 1 and 'NOT reproduced' in rerun_result.stdout
    # the untouched copy is complete
    _copy_bag(bag, tmp_path / 'whole', lambda topic, k: False)
    assert 'complete:   yes' in rip('bag', 'info', str(tmp_path / 'whole')).stdout


def test_rerun_refuses_bad_gains_in_one_line():
    result = rip('bag', 'rerun', str(FIXTURE), '--set', 'k1=-1')
    assert result.returncode == 2 and 'Traceback' not in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1


def test_analyze_of_a_truncated_bag_is_one_line_exit_2(tmp_path):
    cut = tmp_path / 'cut'
    cut.mkdir()
    data = (FIXTURE / 'small_run_0.mcap').read_bytes()
    (cut / 'cut_0.mcap').write_bytes(data[:len(data) // 2])
    result = rip('bag', 'analyze', str(cut))
    assert result.returncode == 2 and 'Traceback' not in result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and 'is truncated' in lines[0], result.stderr


def test_fixture_series_events_and_alignment():
    with BagReader(FIXTURE) as bag:
        rec = read_recording(bag)
    s = series(rec)
    assert len(s['time']) == 300 and s['time'][1] == pytest.approx(0.005)
    assert np.allclose(s['q1'], 0.005 * np.arange(300))
    assert list(np.unique(s['mode'])) == [0, 1, 2]          # IDLE, SWING_UP, BALANCE
    assert np.isnan(s['y']).all()                           # no diagnostics recorded
    (t, label), = events(rec)
    assert label == 'fake_graph phase=second_half' and 0.0 < t < 1.5
    # the fake graph is not on sim time: q_d is the latest reference by log time, carried
    # forward to the sample's log time along the point's own derivatives, as the controller
    idx = latest_index(rec.reference_log_ns, rec.sample_log_ns)
    row = np.clip(idx, 0, None)
    dt = (rec.sample_log_ns - rec.reference_log_ns[row]) / 1e9
    assert np.all(dt[idx >= 0] >= 0.0) and np.all(dt < names.REFERENCE_CARRY_MAX_NS / 1e9)
    point = rec.reference[row]
    carried = point[:, 0] + point[:, 1] * dt + 0.5 * point[:, 2] * dt ** 2
    assert np.allclose(s['q_d'], np.where(idx >= 0, carried, 0.0), rtol=0.0, atol=1e-12)
    assert not np.array_equal(s['q_d'], np.where(idx >= 0, point[:, 0], 0.0))


def test_rerun_pairs_by_log_time_when_a_command_is_missing():
    with BagReader(FIXTURE) as bag:
        rec = read_recording(bag)
    assert rerun(rec).pairing == 'index' and rerun(rec).compared == 300
    lost = dataclasses.replace(rec, command_log_ns=np.delete(rec.command_log_ns, 10),
                               command=np.delete(rec.command, 10))
    result = rerun(lost)
    assert result.pairing == 'log_time' and result.compared == 299 and result.samples == 300


def test_paired_index_matches_within_a_microsecond():
    points = np.array([3_000_000, 1_000_000, 2_000_400])
    stamps = np.array([1_000_000, 2_000_000, 3_000_900, 5_000_000])
    assert list(paired_index(points, stamps)) == [1, 2, 0, -1]


def test_csv_of_the_fixture_has_a_header_per_type(tmp_path):
    shutil.copytree(FIXTURE, tmp_path / 'small_run')
    _json('analyze', str(tmp_path / 'small_run'), '--json', '--csv', str(tmp_path / 'csv'))
    headers = {p.name: next(csv.reader(open(p))) for p in (tmp_path / 'csv').glob('*.csv')}
    assert headers['rip__torque_cmd.csv'] == ['log_time_ns', 'data']
    assert headers['rip__reference.csv'] == ['log_time_ns', 'time_ns', 'q_d', 'dq_d', 'ddq_d']
    assert headers['parameter_events.csv'] == ['log_time_ns', 'node', 'name', 'value']
