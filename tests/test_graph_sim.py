# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""The simulated set as a user runs it: `rip launch sim`, real processes, real DDS (loopback).

One set serves the module, in order: swing-up and tracking, live tuning through the standard
parameter services, `rip param`, and finally Ctrl-C (SIGINT) of `rip launch`.

The set starts with autostart off and the test starts the swing-up (controller/start) once
its probe sees the hanging pendulum: Fast DDS's localhost discovery between an existing and
a new participant takes up to one announcement period (about 3 s, measured) on this machine,
and the probe must not miss the start.

The watchdogs are relaxed here (LOAD_TOLERANT): with other test suites running on the two
cores, a 1 kHz Python loop sees stalls of 50-60 ms (measured), which the default 20 ms /
50 ms timeouts rightly treat as a fault. test_graph_watchdog.py tests the defaults.
"""

import math
import signal
import time
from types import SimpleNamespace

import numpy as np
import pytest
import yaml
from rclpy.parameter import parameter_dict_from_yaml_file
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectoryPoint

from graph_helpers import (DEEP, RIP, ParameterServices, alive, arm_errors, launched_pids,
                           no_traceback, rip, stamp_offset, states, wrap)
from node_processes import NodeProcess, Probe, wait_until
from rip_msgs import names
from rip_msgs.convert import reference_time_ns, reference_to_tuple
from rip_msgs.qos import LATCHED_QOS
from rip_studies.scenarios import SCENARIOS

CONTROLLER = '/rip/controller'
LOAD_TOLERANT = ('--set', 'controller.stale_timeout=0.5', '--set', 'plant.command_timeout=0.2')
REFERENCE = '/rip/reference'
SWING_UP_FLOOR_NS = int(next(f.value for f in SCENARIOS['swing-up'].floors
                             if f.metric == 'swing_up_time_s') * 1e9)   # the scenario's floor


@pytest.fixture(scope='module')
def sim(tmp_path_factory):
    probe = Probe('sim_probe')
    rec = SimpleNamespace(
        states=probe.subscribe(JointState, names.JOINT_STATES, DEEP),
        reference=probe.subscribe(JointTrajectoryPoint, names.REFERENCE, DEEP),
        mode=probe.subscribe(String, names.MODE, LATCHED_QOS))
    launch = NodeProcess([*RIP, 'launch', 'sim', *LOAD_TOLERANT, '--set',
                          'controller.autostart=false'], tmp_path_factory.mktemp('sim'), 'launch')
    services = ParameterServices()
    yield SimpleNamespace(probe=probe, rec=rec, launch=launch,
                          services=services)
    services.close()
    launch.stop()
    probe.close()


def modes(sim):
    return [(t, m.data) for t, m in sim.probe.snapshot(sim.rec.mode)]


def test_swings_up_from_hanging_balances_and_tracks(sim):
    """Judged on the plant's own stamps; the waits are liveness bounds for a loaded machine."""
    assert wait_until(lambda: sim.rec.states and modes(sim), 30.0), 'no joint_states / mode'
    assert modes(sim)[-1][1] == 'IDLE'
    hanging = states(sim.probe.snapshot(sim.rec.states))
    assert all(abs(s[2][1] - math.pi) < 1e-6 and abs(s[2][0]) < 1e-6 and s[3] == 0.0
               for s in hanging), 'hanging at rest with zero torque before the start'
    answer = sim.services.call_trigger('/rip/' + names.CONTROLLER_START)
    assert answer.success, answer.message
    assert wait_until(lambda: any(m == 'BALANCE' for _, m in modes(sim)), 60.0), \
        f'no BALANCE: modes {modes(sim)}\n{sim.launch.stderr[-3000:]}'
    caught_arrival = next(t for t, m in modes(sim) if m == 'BALANCE')
    assert [m for _, m in modes(sim)] == ['IDLE', 'SWING_UP', 'BALANCE']
    # the catch at the latest when its mode message arrived, in plant time
    samples = states(sim.probe.snapshot(sim.rec.states))
    caught = int((caught_arrival - stamp_offset(samples)) * 1e9)
    pushed = next((s[1] for s in samples if s[3] != 0.0), None)   # the swing-up's first torque
    assert pushed is not None and pushed < caught, 'no torque before the catch'
    assert caught - pushed < SWING_UP_FLOOR_NS, 'the swing-up took longer than its floor'
    assert wait_until(lambda: states(sim.probe.snapshot(sim.rec.states))[-1][1]
                      >= caught + 6_500_000_000, 60.0), 'the plant stopped publishing'
    samples = states(sim.probe.snapshot(sim.rec.states))

    # a repeated BALANCE is a hand-back to the LQR: still balancing
    assert {m for t, m in modes(sim) if t >= caught_arrival} == {'BALANCE'}, 'balance was not held'
    window = [s for s in samples if caught + 3_000_000_000 <= s[1] <= caught + 6_500_000_000]
    # the loop ran at 1 kHz in the plant's time: samples 1 ms apart (a starved plant
    # integrates the periods it missed and sends one sample, a busy probe may miss some; the
    # median spacing says the loop's rate, not how fast the machine is)
    assert np.median(np.diff([s[1] for s in window])) == pytest.approx(1e6, rel=1e-3)
    q2 = np.array([wrap(s[2][1]) for s in window])
    assert np.max(np.abs(q2)) < 0.1
    errors = arm_errors(window, samples, sim.probe.snapshot(sim.rec.reference))
    arm = [x[0] for _, _, x, _ in window]
    assert float(np.sqrt(np.mean(np.square(errors)))) < 0.1, 'arm does not follow q_d'
    assert np.ptp(arm) > 0.4, 'the arm should swing with the 0.5 rad sine'


def test_reference_parameters_change_live_without_a_jump(sim):
    before = time.monotonic()
    for name, value in (('amplitude', 0.25), ('frequency', 2.0)):
        result = sim.services.set(REFERENCE, name, value)
        assert result.successful, result.reason
    changed = time.monotonic()   # both sets answered: in force in the node by now
    assert sim.services.get(REFERENCE, 'amplitude') == 0.25
    time.sleep(2.0 + 2.0)  # blend_time, then more than half a period at 2 rad/s

    points = [(t, reference_time_ns(m) / 1e9, reference_to_tuple(m)[0])
              for t, m in sim.probe.snapshot(sim.rec.reference) if t >= before - 1.0]
    # by the points' own times (a loaded probe receives them late): the offset of the node's
    # clock to ours is at most the smallest receive-minus-own time seen
    offset = min(t - own for t, own, _ in points)
    late = [q for _, own, q in points if own + offset > changed + 2.1]
    assert 0.2 < max(abs(q) for q in late) <= 0.2501
    times, q_d = np.array([p[1] for p in points]), np.array([p[2] for p in points])
    rates = np.abs(np.diff(q_d)) / np.diff(times)   # the points' own times: a lost point or a
    assert np.max(rates) < 2.0, 'q_d jumped'        # stalled node is no jump; a jump is ~100 rad/s
    assert modes(sim)[-1][1] == 'BALANCE', 'still balancing after the change'


@pytest.mark.parametrize('name, value, reason', [
    ('k3', -1.0, 'out of range'),
    ('k3', math.nan, 'out of range'),
    ('k3', 'abc', 'Wrong parameter type'),
    ('k2', 1.0, 'condition (18)'),
    ('K_f', -0.0, 'K_f must be < 0'),
    ('hidden_neurons', 20, 'read-only'),
])
def test_bad_controller_parameters_are_refused_with_a_reason(sim, name, value, reason):
    old = sim.services.get(CONTROLLER, name)
    result = sim.services.set(CONTROLLER, name, value)
    assert not result.successful
    assert reason in result.reason
    assert sim.services.get(CONTROLLER, name) == old


def test_a_whole_number_for_a_float_gain_is_accepted(sim):
    result = sim.services.set(CONTROLLER, 'k3', 20)
    assert result.successful, result.reason
    assert sim.services.get(CONTROLLER, 'k3') == 20.0
    assert isinstance(sim.services.get(CONTROLLER, 'k3'), float)


def test_one_atomic_set_of_a_gain_and_a_node_parameter_is_accepted(sim):
    # the gains are validated together, the node's own parameters beside them
    result = sim.services.set_atomically(CONTROLLER, k3=19.0, stale_timeout=0.06)
    assert result.successful, result.reason
    assert sim.services.get(CONTROLLER, 'k3') == 19.0
    assert sim.services.get(CONTROLLER, 'stale_timeout') == 0.06


def test_rip_param_against_the_running_set(sim, tmp_path):
    r = rip('param', 'set', 'controller', 'k3', '19.5')
    assert r.returncode == 0, r.stderr
    r = rip('param', 'get', '/rip/controller', 'k3')
    assert (r.returncode, r.stdout.strip()) == (0, '19.5')

    r = rip('param', 'set', 'controller', 'k2', '1.0')
    assert r.returncode == 2
    assert 'condition (18)' in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert rip('param', 'get', 'controller', 'k2').stdout.strip() == '5.0'

    r = rip('param', 'list', 'reference')
    assert r.returncode == 0, r.stderr
    assert any(line.startswith('amplitude: double') and '[rad]' in line
               for line in r.stdout.splitlines())
    assert 'rate: double [read-only]' in r.stdout

    r = rip('param', 'dump', 'controller')
    assert r.returncode == 0, r.stderr
    dumped = yaml.safe_load(r.stdout)[CONTROLLER]['ros__parameters']
    assert dumped['k3'] == 19.5 and dumped['model']['P1'] == 0.0619
    path = tmp_path / 'controller.yaml'
    path.write_text(r.stdout)
    loaded = parameter_dict_from_yaml_file(str(path), target_nodes=[CONTROLLER])
    assert loaded['k3'].value.double_value == 19.5
    assert loaded['model.P5'].value.double_value == 0.5076

    r = rip('param', '--timeout', '1', 'get', 'no_such_node', 'k3')
    assert r.returncode == 2
    assert 'node /rip/no_such_node not found' in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def test_ctrl_c_stops_the_set_cleanly(sim):
    pids = launched_pids(sim.launch.stdout)
    assert set(pids) == {'plant', 'reference', 'controller'}
    assert all(alive(p) for p in pids.values())
    sim.launch.send(signal.SIGINT)
    assert sim.launch.wait(15) == 0, sim.launch.stderr[-2000:]
    assert no_traceback(sim.launch.stdout, sim.launch.stderr)
    assert 'all nodes stopped cleanly' in sim.launch.stdout
    assert not any(alive(p) for p in pids.values())
