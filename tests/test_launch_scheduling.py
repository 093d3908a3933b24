# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""The loop first: `rip launch` in real time runs the loop's processes under SCHED_FIFO.

Where the system permits it (tried in a thread of its own, as the launcher does), the plant,
reference and controller of a real `rip launch sim --record` run under SCHED_FIFO at
rip_core.scheduling.LOOP_PRIORITY on the last CPU, and the recorder under the default
scheduler on every CPU; where not, the launch says so in its one set line, passes the
default scheduler on as the loop's realtime_priority parameter, and every node runs with
it. The loop's processes, and only they, hold the CPU latency request (an open
/dev/cpu_dma_latency) where it is permitted. Lock-step passes the default scheduler and no
request; the RIP_* overrides of the user's own are kept in real time.
"""

import os
import signal
from pathlib import Path

from graph_helpers import RIP, launched_pids
from node_processes import NodeProcess, ros_env, wait_until

from rip_bringup.launch import loop_scheduling
from rip_core.scheduling import (CPU_LATENCY_ENV, LOOP_PRIORITY, PRIORITY_ENV, SCHEDULING_ENVS,
                                 LoopScheduling, cpu_latency_refused, fifo_refused,
                                 holds_cpu_latency)

LOOP = ('plant', 'reference', 'controller')


def test_lockstep_passes_the_default_scheduler_and_a_users_own_is_kept():
    env = {PRIORITY_ENV: '70', CPU_LATENCY_ENV: '0'}
    said, passed = loop_scheduling(env, lockstep=True)
    assert 'not passed on' in said and env == {}
    assert passed == {'realtime_priority': 0, 'cpus': 'all', 'cpu_latency_us': -1}
    env = {PRIORITY_ENV: '70', CPU_LATENCY_ENV: 'off'}
    said, passed = loop_scheduling(env, lockstep=False)
    assert f'{PRIORITY_ENV}=70 (as set)' in said and f'{CPU_LATENCY_ENV}=off (as set)' in said
    assert passed == {} and env == {PRIORITY_ENV: '70', CPU_LATENCY_ENV: 'off'}
    said, passed = loop_scheduling({}, lockstep=False)
    if fifo_refused(LOOP_PRIORITY) is None:
        assert f'SCHED_FIFO at priority {LOOP_PRIORITY} on the last CPU' in said
        assert 'realtime_priority' not in passed
    else:
        assert 'SCHED_FIFO not permitted' in said and passed['realtime_priority'] == 0
    if cpu_latency_refused() is None:
        assert 'idle CPUs poll instead of halting' in said and 'cpu_latency_us' not in passed
    else:
        assert 'no CPU latency request permitted' in said and passed['cpu_latency_us'] == -1
    LoopScheduling.of(passed)   # what is passed on is a valid value


def test_the_permission_check_leaves_the_caller_as_it_was():
    before = (os.sched_getscheduler(0), os.sched_getparam(0).sched_priority)
    fifo_refused(LOOP_PRIORITY)
    assert (os.sched_getscheduler(0), os.sched_getparam(0).sched_priority) == before
    assert fifo_refused(1000) is not None   # no such priority: refused, with the reason


def housekeeping_threads(pid: int) -> dict[str, tuple[int, int]]:
    """{name: (policy, priority)} of a process's Fast DDS timed-events and sender threads."""
    out = {}
    for tid in os.listdir(f'/proc/{pid}/task'):
        name = Path(f'/proc/{pid}/task/{tid}/comm').read_text().strip()
        if name.startswith(('dds.ev', 'dds.asyn')):
            out[f'{name}/{tid}'] = (os.sched_getscheduler(int(tid)),
                                    os.sched_getparam(int(tid)).sched_priority)
    return out


def test_a_real_time_launch_schedules_the_loop_and_not_the_recorder(tmp_path):
    permitted = fifo_refused(LOOP_PRIORITY) is None
    latency = cpu_latency_refused() is None
    env = {k: v for k, v in ros_env().items() if k not in SCHEDULING_ENVS}
    launch = NodeProcess([*RIP, 'launch', 'sim', '--record', str(tmp_path / 'bag')], tmp_path,
                         'launch', env=env)
    try:
        assert wait_until(lambda: len(launched_pids(launch.stdout)) == 4, 60), launch.stderr
        # every node has applied its scheduling once the controller steps
        assert wait_until(lambda: 'SWING_UP' in launch.stdout + launch.stderr, 60)
        pids = launched_pids(launch.stdout)
        policy = {name: os.sched_getscheduler(pid) for name, pid in pids.items()}
        priority = {name: os.sched_getparam(pid).sched_priority for name, pid in pids.items()}
        cpus = {name: os.sched_getaffinity(pid) for name, pid in pids.items()}
        held = {name: holds_cpu_latency(pid) for name, pid in pids.items()}
        housekeeping = {name: housekeeping_threads(pid) for name, pid in pids.items()}
    finally:
        launch.send(signal.SIGINT)
        code = launch.wait(60)
        out, err = launch.stdout, launch.stderr
        launch.stop()
    assert code == 0, err
    assert policy['recorder'] == os.SCHED_OTHER
    assert set(housekeeping['recorder'].values()) == {(os.SCHED_OTHER, 0)}, housekeeping
    assert cpus['recorder'] == os.sched_getaffinity(0)
    assert held == {'recorder': False, **{n: latency for n in LOOP}}
    assert ('idle CPUs poll instead of halting' if latency
            else 'no CPU latency request permitted') in out
    if permitted:
        assert all(policy[n] == os.SCHED_FIFO for n in LOOP)
        # the command's way first: plant, then controller, then reference
        assert priority == {'recorder': 0, 'plant': LOOP_PRIORITY,
                            'controller': LOOP_PRIORITY - 1,
                            'reference': LOOP_PRIORITY - 2}, priority
        # Fast DDS's timed-events and sender threads: above every other job, below the loop
        assert all(housekeeping[n] and set(housekeeping[n].values()) == {(os.SCHED_FIFO, 1)}
                   for n in LOOP), housekeeping
        last = {max(os.sched_getaffinity(0))}
        assert all(cpus[n] == last for n in LOOP) or len(os.sched_getaffinity(0)) == 1
        assert f'SCHED_FIFO at priority {LOOP_PRIORITY}' in out
    else:
        assert all(policy[n] == os.SCHED_OTHER for n in LOOP)
        assert 'the loop runs with the default scheduler: SCHED_FIFO not permitted' in out
        assert 'refused' not in err   # the launch said it once, not each node
    assert all(f'[{n}] ' in out + err and 'scheduling: ' in out + err for n in LOOP)
