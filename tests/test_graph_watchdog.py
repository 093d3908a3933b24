# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""Failures of the graph, with the default watchdogs: a killed controller, a killed plant,
re-arming from SAFE, and SIGTERM to `rip launch`.

Times are compared on the samples' stamps (the plant's sample times, system clock), not on
when the test's probe got them, so a probe that lags under load cannot fake a late zero.
"""

import signal
import time
from types import SimpleNamespace

import pytest
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, String

from graph_helpers import DEEP, RIP, ParameterServices, alive, launched_pids, no_traceback, states
from node_processes import NodeProcess, Probe, wait_until
from rip_msgs import names
from rip_msgs.qos import LATCHED_QOS

WATCHDOG_BOUND_S = 0.05
SETTLED_NS = 500_000_000   # the samples judged after a kill: stamped up to this late [ns]
STALE_TIMEOUT_S = 0.5
# The controller's stale_timeout is relaxed: with other suites running on the two cores the
# plant process stalls for 50-60 ms now and then (measured), which the default 50 ms rightly
# calls a fault; the plant's command watchdog keeps its default 20 ms.
CONTROLLER = ('rip_controller.controller_node', '--ros-args', '-p', f'stale_timeout:={STALE_TIMEOUT_S}')


def test_sigterm_stops_rip_launch_cleanly(tmp_path):
    probe = Probe('sigterm_probe')
    try:
        js = probe.subscribe(JointState, names.JOINT_STATES, DEEP)
        launch = NodeProcess([*RIP, 'launch', 'sim'], tmp_path, 'launch')
        try:
            assert wait_until(lambda: len(js) > 100, 15.0), 'the set should run'
            pids = launched_pids(launch.stdout)
            assert len(pids) == 3 and all(alive(p) for p in pids.values())
            launch.send(signal.SIGTERM)
            assert launch.wait(15) == 0, launch.stderr[-2000:]
            out, err = launch.stdout, launch.stderr
        finally:
            launch.stop()
    finally:
        probe.close()
    assert 'SIGTERM received' in out and 'all nodes stopped cleanly' in out
    assert no_traceback(out, err)
    assert not any(alive(p) for p in pids.values())


@pytest.fixture(scope='module')
def graph(tmp_path_factory):
    log_dir = tmp_path_factory.mktemp('watchdog')
    probe = Probe('watchdog_probe')
    g = SimpleNamespace(
        probe=probe, log_dir=log_dir, services=ParameterServices(),
        states=probe.subscribe(JointState, names.JOINT_STATES, DEEP),
        mode=probe.subscribe(String, names.MODE, LATCHED_QOS),
        diagnostics=probe.subscribe(Float64, names.diagnostic_topic('Wf_norm'), DEEP),
        processes=[])

    def start(module, *args):
        *ros_args, name = args
        proc = NodeProcess.python_module(module, *ros_args, log_dir=log_dir, name=name)
        g.processes.append(proc)
        return proc
    g.start = start
    g.reference = start('rip_controller.reference_node', 'reference')
    g.plant = start('rip_sim.plant_node', 'plant')
    yield g
    for proc in g.processes:
        proc.stop()
    g.services.close()
    probe.close()


def recent_efforts(g, seconds):
    now = time.monotonic()
    return [s[3] for s in states(g.probe.snapshot(g.states)) if s[0] > now - seconds]


def test_killing_the_controller_zeroes_the_applied_torque_within_50_ms(graph):
    controller = graph.start(*CONTROLLER, 'controller')
    assert wait_until(lambda: sum(e != 0.0 for e in recent_efforts(graph, 0.5)) > 300, 20.0), \
        'the controller should be driving the plant'
    killed_ns = time.time_ns()
    controller.send(signal.SIGKILL)
    # judged on the plant's stamps up to 0.5 s after the kill, once the probe has them: on a
    # loaded machine the probe's Python executor runs a second or more behind the 1 kHz topic
    # (measured) while the plant keeps sampling on time
    assert wait_until(lambda: any(s[1] > killed_ns + SETTLED_NS
                                  for s in states(graph.probe.snapshot(graph.states))), 20.0), \
        'the plant should go on sampling after the controller died'
    samples = states(graph.probe.snapshot(graph.states))
    before = [s for s in samples if killed_ns - 200_000_000 < s[1] < killed_ns]
    late = [s for s in samples
            if killed_ns + WATCHDOG_BOUND_S * 1e9 < s[1] <= killed_ns + SETTLED_NS]
    assert any(s[3] != 0.0 for s in before)
    # of 450 periods: a starved plant sends one sample per late tick (46 % fewer at load 12)
    assert len(late) > 150 and all(s[3] == 0.0 for s in late), \
        [(round((s[1] - killed_ns) / 1e6, 1), s[3]) for s in late if s[3] != 0.0][:5]
    assert controller.wait(5) == -signal.SIGKILL


def test_stale_state_goes_safe_and_reset_rearms(graph):
    graph.plant.send(signal.SIGKILL)  # the unpowered arm has spun past arm_limit: start afresh
    graph.plant = graph.start('rip_sim.plant_node', 'plant2')
    graph.start(*CONTROLLER, 'controller2')
    assert wait_until(lambda: sum(e != 0.0 for e in recent_efforts(graph, 0.3)) > 200, 20.0)
    seen = len(graph.probe.snapshot(graph.mode))
    graph.plant.send(signal.SIGKILL)
    assert wait_until(lambda: any(m.data == 'SAFE' for _, m in graph.probe.snapshot(graph.mode)[seen:]),
                      5.0), 'the controller should go SAFE without joint_states'

    graph.plant = graph.start('rip_sim.plant_node', 'plant3')   # samples again, still SAFE
    restarted, restarted_ns = time.monotonic(), time.time_ns()
    assert wait_until(lambda: len(recent_efforts(graph, 0.3)) > 200 and any(  # controller sees them
        t > restarted for t, _ in graph.probe.snapshot(graph.diagnostics)), 20.0)
    time.sleep(0.3)
    # judged on the new plant's stamps: a probe running behind on a loaded machine still
    # receives the killed plant's last (driven) samples after the restart
    after = [s[3] for s in states(graph.probe.snapshot(graph.states)) if s[1] > restarted_ns]
    assert len(after) > 200 and all(e == 0.0 for e in after)
    assert graph.probe.snapshot(graph.mode)[-1][1].data == 'SAFE'

    answer = graph.services.call_trigger('/rip/' + names.CONTROLLER_RESET)
    assert answer.success and 'SAFE -> IDLE' in answer.message, answer.message
    assert wait_until(lambda: sum(e != 0.0 for e in recent_efforts(graph, 0.3)) > 200, 10.0), \
        'after the reset the controller should swing up again'
    assert graph.probe.snapshot(graph.mode)[-1][1].data in ('SWING_UP', 'BALANCE')
