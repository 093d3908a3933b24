# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""The rig set on the simulated DAQ: `rip launch rig --backend sim` as a user runs it.

Driver (sim backend), reference and controller as separate processes at the rig set's
250 Hz; the controller and reference nodes are the very ones of the sim set. Like
test_graph_sim.py, the set starts with autostart off and the probe starts the swing-up once
it sees the hanging pendulum, and the controller's stale timeout is relaxed for a loaded
machine (the driver's own watchdog keeps its default).
"""

import math
import re
import signal
import time

import numpy as np
import pytest
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectoryPoint

from graph_helpers import (DEEP, RIP, ParameterServices, arm_errors, no_traceback,
                           stamp_offset, states, transitions, wrap)
from node_processes import NodeProcess, Probe, wait_until
from rip_msgs import names
from rip_msgs.qos import LATCHED_QOS


STARVED = 0.01   # share of the swing-up's cycles missed or left stale: no catch owed beyond
RATE_HZ = 250    # the rig set's
TIMING = re.compile(r'(\d+) cycles at .*?(\d+) missed, (\d+) stale commands not written')


def lost_cycles(texts: list[str]) -> int:
    """Cycles missed or left stale in the driver's newest driver/timing status of `texts`."""
    found = [m for m in map(TIMING.search, texts) if m]
    return int(found[-1].group(2)) + int(found[-1].group(3)) if found else 0


def test_lost_cycles_are_read_from_the_drivers_timing_status():
    line = ('hardware timing: 3713 cycles at 250 Hz, 58 late (22 held the output), 65 missed, '
            '77 stale commands not written, 0 written late')
    assert lost_cycles(['hardware timing: 3 cycles at 250 Hz, 1 late (0 held the output), '
                        '2 missed, 0 stale commands not written, 0 written late', line]) == 142
    assert lost_cycles([]) == 0


def test_rig_set_on_the_sim_backend_swings_up_balances_and_tracks(tmp_path):
    """The set catches and balances; only a loop the machine starved (the driver's own count
    of missed and stale cycles above STARVED: the suite's namespace has no SCHED_FIFO) may end
    the swing-up in SAFE instead, and then by the arm limit, braked to rest inside the
    driver's soft limit."""
    probe = Probe('rig_probe')
    js = probe.subscribe(JointState, names.JOINT_STATES, DEEP)
    refs = probe.subscribe(JointTrajectoryPoint, names.REFERENCE, DEEP)
    mode = probe.subscribe(String, names.MODE, LATCHED_QOS)
    fault = probe.subscribe(String, names.DRIVER_FAULT, LATCHED_QOS)
    timing = probe.subscribe(String, names.DRIVER_TIMING, LATCHED_QOS)
    launch = NodeProcess([*RIP, 'launch', 'rig', '--backend', 'sim', '--set',
                          'controller.autostart=false', '--set', 'controller.stale_timeout=0.5'],
                         tmp_path, 'launch')
    services = ParameterServices()
    try:
        assert wait_until(lambda: js and probe.snapshot(mode), 15.0), launch.stderr[-2000:]
        # the launch walked the driver through its lifecycle: configured (encoders), active
        assert wait_until(lambda: 'driver active: torque_cmd drives' in launch.stdout, 30.0)
        assert 'driver configured: arm q1 = +0.000 rad, pendulum q2 = +3.142 rad' in launch.stdout
        first = states(probe.snapshot(js))[0]
        assert abs(first[2][1] - math.pi) < 0.01, 'the driver reads the hanging pendulum as pi'
        lost_before = lost_cycles([m.data for _, m in probe.snapshot(timing)])
        started = time.monotonic()
        answer = services.call_trigger('/rip/' + names.CONTROLLER_START)
        assert answer.success, answer.message
        ended = lambda: [m.data for _, m in probe.snapshot(mode)   # noqa: E731
                         if m.data in ('BALANCE', 'SAFE')]
        assert wait_until(ended, 15.0), (transitions(launch.stderr), launch.stderr[-3000:])
        if ended()[0] == 'SAFE':
            time.sleep(1.5)   # the driver's status comes at most once a second
            lost = lost_cycles([m.data for _, m in probe.snapshot(timing)]) - lost_before
            share = lost / ((time.monotonic() - started) * RATE_HZ)
            assert share > STARVED, (f'SAFE with {share:.2%} of cycles missed or stale',
                                     transitions(launch.stderr))
            assert any('SAFE' in t and 'arm angle' in t for t in transitions(launch.stderr))
            time.sleep(3.0)   # the brake brings the arm to rest
            faults = [m.data for _, m in probe.snapshot(fault)]
            assert not any('soft limit' in f for f in faults), faults
            print(f'starved loop ({share:.1%} of cycles missed or stale): SAFE by the arm '
                  'limit, braked inside the soft limit')
            launch.send(signal.SIGINT)
            assert launch.wait(30) == 0, launch.stderr[-2000:]
            assert no_traceback(launch.stdout, launch.stderr)
            return
        caught_arrival = next(t for t, m in probe.snapshot(mode) if m.data == 'BALANCE')
        # judged on the driver's stamps: from 3 s to 8 s after the catch (at the latest when
        # its mode message arrived), in the driver's time
        caught = int((caught_arrival - stamp_offset(states(probe.snapshot(js)))) * 1e9)
        assert wait_until(lambda: states(probe.snapshot(js))[-1][1] >= caught + 8_000_000_000,
                          30.0), 'the driver stopped publishing'
        # BALANCE only (a repeated BALANCE is a hand-back to the LQR, still balancing)
        assert {m.data for t, m in probe.snapshot(mode) if t >= caught_arrival} == {'BALANCE'}, (
            transitions(launch.stderr))
        samples = states(probe.snapshot(js))
        window = [s for s in samples if caught + 3_000_000_000 <= s[1] <= caught + 8_000_000_000]
        assert window and window[-1][1] - window[0][1] > 4.9e9, 'joint_states over the window'
        # the loop ran at 250 Hz in the driver's time (its stamps are the clock read at each
        # cycle's encoder read, so they jitter; the median spacing says the loop's rate, not
        # how many samples a busy probe missed)
        assert np.median(np.diff([s[1] for s in window])) == pytest.approx(1e9 / RATE_HZ,
                                                                           rel=0.05)
        assert max(abs(wrap(s[2][1])) for s in window) < 0.15
        errors = arm_errors(window, samples, probe.snapshot(refs))
        assert float(np.sqrt(np.mean(np.square(errors)))) < 0.15, 'arm does not follow q_d'
        # watchdog trips of a loaded machine come and go; a latched fault would end the run
        faults = [m.data for _, m in probe.snapshot(fault)]
        assert not any('soft limit' in f for f in faults), faults
        launch.send(signal.SIGINT)
        assert launch.wait(30) == 0, launch.stderr[-2000:]
        assert no_traceback(launch.stdout, launch.stderr)
        # the arm braked to rest by the driver's deactivate before the nodes stopped
        said = launch.stdout
        assert said.index('deactivating') < said.index('driver inactive: output 0 V') < said.index(
            'all nodes stopped cleanly')
    finally:
        services.close()
        launch.stop()
        probe.close()


def test_a_driver_fault_stops_the_controller_until_both_are_reset(tmp_path):
    """A latched driver fault (the arm soft limit, lowered live below the tracking swing) puts
    the controller in SAFE within a sample period; clearing the driver alone lets no torque
    flow; controller/reset re-arms the swing-up."""
    probe = Probe('fault_probe')
    js = probe.subscribe(JointState, names.JOINT_STATES, DEEP)
    mode = probe.subscribe(String, names.MODE, LATCHED_QOS)
    fault = probe.subscribe(String, names.DRIVER_FAULT, LATCHED_QOS)
    argv = [*RIP, 'launch', 'rig', '--backend', 'sim', '--set', 'controller.stale_timeout=0.5']
    launch = NodeProcess(argv, tmp_path, 'launch')
    services = ParameterServices()
    seen = lambda: [m.data for _, m in probe.snapshot(mode)]   # noqa: E731
    try:
        # The subject is the fault chain, not the swing-up (the test above): a starved machine
        # (CI has shown 10 % missed driver cycles) may lose the first swing-up to SAFE at the
        # arm limit, where the arm stays (braked to rest beyond it, so a reset goes SAFE
        # again). Then the set is started once more, as a user would put the arm back.
        for attempt in range(2):
            start = len(seen())
            wait_until(lambda: {'BALANCE', 'SAFE'} & set(seen()[start:]), 20.0)
            if 'BALANCE' in seen()[start:] or attempt:
                break
            launch.stop()   # SIGINT, then the process group killed after 5 s
            launch = NodeProcess(argv, tmp_path, 'launch_again')
        assert 'BALANCE' in seen()[start:], (transitions(launch.stderr), launch.stderr[-3000:])
        time.sleep(3.0)
        before = len(probe.snapshot(fault))   # a lost first run's own fault is not this one
        assert services.set('/rip/driver', 'arm_soft_limit', 0.05).successful
        latched = lambda: [(t, m.data) for t, m in probe.snapshot(fault)[before:]   # noqa: E731
                           if 'soft limit' in m.data]
        assert wait_until(latched, 10.0), [m.data for _, m in probe.snapshot(fault)]
        fault_time = latched()[0][0]
        assert wait_until(lambda: seen()[-1] == 'SAFE', 2.0), seen()
        safe_time = [t for t, m in probe.snapshot(mode) if m.data == 'SAFE'][-1]
        period = 1.0 / 250.0
        # one period plus the DDS hop of the probe's own two receptions
        assert safe_time - fault_time < period + 0.02, (fault_time, safe_time)
        # the driver alone is reset: the controller keeps commanding zero torque
        assert services.set('/rip/driver', 'arm_soft_limit', 3.0).successful
        answer = services.call_trigger('/rip/' + names.DRIVER_RESET)
        assert answer.success, answer.message
        cleared = time.monotonic()
        time.sleep(1.5)
        after = [s for s in states(probe.snapshot(js)) if s[0] > cleared + 0.1]
        assert len(after) > 200 and all(s[3] == 0.0 for s in after), 'torque flowed'
        assert seen()[-1] == 'SAFE'
        # both reset: swing-up again
        assert services.call_trigger('/rip/' + names.CONTROLLER_RESET).success
        rearmed = time.monotonic()
        assert wait_until(lambda: any(s[3] != 0.0 for s in states(probe.snapshot(js))
                                      if s[0] > rearmed), 5.0)
        launch.send(signal.SIGINT)
        assert launch.wait(30) == 0, launch.stderr[-2000:]
        assert no_traceback(launch.stdout, launch.stderr)
    finally:
        services.close()
        launch.stop()
        probe.close()
