"""The loop first: `rip launch` in real time runs the loop's processes under SCHED_FIFO.

Where the system permits it (tried in a thread of its own, as the launcher does), the plant,
reference and controller of a real `rip launch sim --record` run under SCHED_FIFO at
rip_core.scheduling.LOOP_PRIORITY on the last CPU, and the recorder under the default
scheduler on every CPU; where not, the launch says so in its one set line and every node
runs with the default. The loop's processes, and only they, hold the CPU latency request
(an open /dev/cpu_dma_latency) where it is permitted. Lock-step passes neither on;
RIP_RT_PRIORITY=0, RIP_CPU_LATENCY_US=off and values of the user's own are kept.
"""

import os
import signal

from graph_helpers import RIP, launched_pids
from node_processes import NodeProcess, ros_env, wait_until

from rip_bringup.launch import loop_scheduling
from rip_core.scheduling import (CPU_LATENCY_ENV, CPUS_ENV, LOOP_CPUS_ENV, LOOP_PRIORITY,
                                 PRIORITY_ENV, cpu_latency_refused, fifo_refused,
                                 holds_cpu_latency)

LOOP = ('plant', 'reference', 'controller')


def test_lockstep_passes_no_priority_and_a_users_own_is_kept():
    env = {PRIORITY_ENV: '70'}
    assert 'not passed on' in loop_scheduling(env, lockstep=True) and env == {}
    env = {PRIORITY_ENV: '0'}
    assert loop_scheduling(env, lockstep=False).startswith(
        f'the default scheduler ({PRIORITY_ENV}=0); ')
    assert env[PRIORITY_ENV] == '0'
    env = {PRIORITY_ENV: '70'}
    assert '70 (as set)' in loop_scheduling(env, lockstep=False) and env[PRIORITY_ENV] == '70'
    cpus = sorted(os.sched_getaffinity(0))
    if len(cpus) > 1:   # pinned as with the launch's own priority, unless CPUs are given
        assert env[LOOP_CPUS_ENV] == str(cpus[-1])
        env = {PRIORITY_ENV: '70', CPUS_ENV: str(cpus[0])}
        loop_scheduling(env, lockstep=False)
        assert LOOP_CPUS_ENV not in env
    env = {PRIORITY_ENV: '0', CPU_LATENCY_ENV: '0'}
    assert 'not passed on' in loop_scheduling(env, lockstep=True) and env == {}
    env = {PRIORITY_ENV: '0', CPU_LATENCY_ENV: 'off'}
    assert loop_scheduling(env, lockstep=False).endswith(f'idle CPUs may halt ({CPU_LATENCY_ENV}'
                                                         '=off)')
    assert env[CPU_LATENCY_ENV] == 'off'
    env = {PRIORITY_ENV: '0', CPU_LATENCY_ENV: '20'}
    assert f'{CPU_LATENCY_ENV}=20 us (as set)' in loop_scheduling(env, lockstep=False)
    assert env[CPU_LATENCY_ENV] == '20'
    env = {PRIORITY_ENV: '0', CPU_LATENCY_ENV: 'fast'}   # said once here, not by each node
    assert 'fast is neither a number of microseconds nor off, not passed on' in loop_scheduling(
        env, lockstep=False)
    assert CPU_LATENCY_ENV not in env
    env = {PRIORITY_ENV: '0'}
    said = loop_scheduling(env, lockstep=False)
    if cpu_latency_refused() is None:
        assert env[CPU_LATENCY_ENV] == '0' and 'idle CPUs poll instead of halting' in said
    else:
        assert CPU_LATENCY_ENV not in env and 'no CPU latency request permitted' in said
    env = {PRIORITY_ENV: ' '}   # blank: as if unset
    said = loop_scheduling(env, lockstep=False)
    assert 'as set' not in said and env.get(PRIORITY_ENV, str(LOOP_PRIORITY)) == str(
        LOOP_PRIORITY)


def test_the_permission_check_leaves_the_caller_as_it_was():
    before = (os.sched_getscheduler(0), os.sched_getparam(0).sched_priority)
    fifo_refused(LOOP_PRIORITY)
    assert (os.sched_getscheduler(0), os.sched_getparam(0).sched_priority) == before
    assert fifo_refused(1000) is not None   # no such priority: refused, with the reason


def test_a_real_time_launch_schedules_the_loop_and_not_the_recorder(tmp_path):
    permitted = fifo_refused(LOOP_PRIORITY) is None
    latency = cpu_latency_refused() is None
    env = {k: v for k, v in ros_env().items() if k not in (PRIORITY_ENV, CPU_LATENCY_ENV)}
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
    finally:
        launch.send(signal.SIGINT)
        code = launch.wait(60)
        out, err = launch.stdout, launch.stderr
        launch.stop()
    assert code == 0, err
    assert policy['recorder'] == os.SCHED_OTHER
    assert cpus['recorder'] == os.sched_getaffinity(0)
    assert held == {'recorder': False, **{n: latency for n in LOOP}}
    assert ('idle CPUs poll instead of halting' if latency
            else 'no CPU latency request permitted') in out
    if permitted:
        assert all(policy[n] == os.SCHED_FIFO and priority[n] == LOOP_PRIORITY for n in LOOP)
        last = {max(os.sched_getaffinity(0))}
        assert all(cpus[n] == last for n in LOOP) or len(os.sched_getaffinity(0)) == 1
        assert f'SCHED_FIFO at priority {LOOP_PRIORITY}' in out
    else:
        assert all(policy[n] == os.SCHED_OTHER for n in LOOP)
        assert 'the loop runs with the default scheduler: SCHED_FIFO not permitted' in out
        assert 'not applied' not in err   # the launch said it once, not each node
