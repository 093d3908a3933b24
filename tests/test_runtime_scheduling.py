# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""Real-time scheduling and CPU affinity of a node (rip_core.runtime, rip_core.scheduling).

Each case runs in a child process, so the test process keeps its own scheduling. A process
of the loop applies its LoopScheduling parameters (from its --ros-args, with the RIP_*
overrides) before rclpy starts: where the system permits SCHED_FIFO (CAP_SYS_NICE or
RLIMIT_RTPRIO) it must be in force afterwards; where not, the one line says so and the
process runs on unchanged. A process outside the loop (the recorder, the live view) never
takes SCHED_FIFO; RIP_CPUS pins it. The CPU latency request is an open /dev/cpu_dma_latency,
held by a process of the loop for its life: the kernel's aggregate reads back the value
while it lives and the default once it has ended.
"""

import json
import os
import subprocess
import sys

import pytest

from rip_core.scheduling import (CPU_LATENCY_DEVICE, LoopScheduling, LoopStage,
                                 cpu_latency_refused, cpu_set, fifo_refused, hold_cpu_latency,
                                 scheduling_from)

CHILD = '''
import json, os, sys
from rip_core.runtime import apply_loop_scheduling, apply_scheduling, wanted_scheduling
from rip_core.scheduling import LoopStage, holds_cpu_latency
environ, ros = json.loads(sys.argv[1]), json.loads(sys.argv[3])
role, _, stage = sys.argv[2].partition(':')
if role == 'loop':
    wanted, bad = wanted_scheduling(['--ros-args', *ros], 'node', environ)
    said, refused = apply_loop_scheduling(wanted, LoopStage[stage or 'SAMPLE'])
    lines = bad + [said]
else:
    lines, refused = apply_scheduling('node', environ), None
print(json.dumps({'lines': lines, 'refused': refused,
                  'fifo': os.sched_getscheduler(0) == os.SCHED_FIFO,
                  'priority': os.sched_getparam(0).sched_priority,
                  'cpus': sorted(os.sched_getaffinity(0)), 'latency_held': holds_cpu_latency()}))
'''
ALLOWED = sorted(os.sched_getaffinity(0))


def scheduled(environ: dict, role: str = 'loop', ros: list[str] = ()) -> dict:
    out = subprocess.run([sys.executable, '-c', CHILD, json.dumps(environ), role,
                          json.dumps(list(ros))], check=True, capture_output=True,
                         text=True).stdout
    return json.loads(out)


def test_a_loop_process_asks_for_fifo_the_last_cpu_and_the_latency_request_by_default():
    got = scheduled({})
    fifo = fifo_refused(50) is None
    latency = cpu_latency_refused() is None
    [line] = got['lines']
    assert got['fifo'] is fifo and got['latency_held'] is latency
    assert got['refused'] is not (fifo and latency)
    assert got['cpus'] == ([ALLOWED[-1]] if fifo else ALLOWED)
    assert line.startswith('SCHED_FIFO priority 50, ' if fifo else
                           'the default scheduler: SCHED_FIFO 50 refused (')
    assert ('CPU wake-up latency 0 us held' if latency else 'CPU latency request 0 us refused'
            ) in line


def test_each_stage_of_the_loop_runs_a_step_below_the_one_it_answers():
    # the plant at realtime_priority, the controller one and the reference two steps below,
    # never below 1; 0 is the default scheduler at every stage
    assert [stage.priority(50) for stage in LoopStage] == [50, 49, 48]
    assert [stage.priority(2) for stage in LoopStage] == [2, 1, 1]
    assert [stage.priority(0) for stage in LoopStage] == [0, 0, 0]
    fifo = fifo_refused(49) is None
    for stage, priority in (('ANSWER', 49), ('FEED', 48)):
        got = scheduled({}, f'loop:{stage}')
        assert got['priority'] == (priority if fifo else 0)
        note = f'(realtime_priority 50 less {50 - priority}: the {stage.lower()} stage)'
        assert got['lines'][0].startswith(f'SCHED_FIFO priority {priority} {note}, ' if fifo
                                          else f'the default scheduler: SCHED_FIFO {priority} '
                                          f'{note} refused (')
    got = scheduled({}, 'loop:FEED', ros=['-p', 'realtime_priority:=0'])
    assert got['priority'] == 0 and 'less' not in got['lines'][0]


def test_the_parameters_schedule_the_process_as_rcl_gives_them():
    cpu = ALLOWED[0]
    got = scheduled({}, ros=['-p', 'realtime_priority:=1', '-p', f'cpus:={cpu}',
                             '-p', 'cpu_latency_us:=-1'])
    assert got['cpus'] == [cpu] and got['latency_held'] is False
    assert got['fifo'] is (fifo_refused(1) is None)
    assert got['priority'] == (1 if got['fifo'] else 0)
    assert got['lines'][0].endswith(f'CPU {cpu}, no CPU latency request')
    got = scheduled({}, ros=['-p', 'realtime_priority:=0', '-p', 'cpus:=auto'])
    assert not got['fifo'] and got['cpus'] == ALLOWED
    assert got['lines'][0].startswith('the default scheduler (realtime_priority 0), ')


def test_the_overrides_win_and_bad_ones_are_named_and_left_out():
    cpu = ALLOWED[-1]
    got = scheduled({'RIP_RT_PRIORITY': '0', 'RIP_LOOP_CPUS': str(cpu),
                     'RIP_CPU_LATENCY_US': 'off'}, ros=['-p', 'realtime_priority:=7'])
    assert not got['fifo'] and got['cpus'] == [cpu] and not got['latency_held']
    got = scheduled({'RIP_RT_PRIORITY': 'high', 'RIP_CPU_LATENCY_US': 'fast',
                     'RIP_LOOP_CPUS': 'x'}, ros=['-p', 'realtime_priority:=0',
                                                 '-p', 'cpu_latency_us:=-1', '-p', 'cpus:=all'])
    assert got['lines'][:3] == ['RIP_RT_PRIORITY=high is not a value of realtime_priority, '
                                'not applied',
                                'RIP_LOOP_CPUS=x is not a value of cpus, not applied',
                                'RIP_CPU_LATENCY_US=fast is not a value of cpu_latency_us, not '
                                'applied']
    assert not got['fifo'] and got['cpus'] == ALLOWED and not got['latency_held']


def test_what_the_system_refuses_is_one_line_and_changes_nothing():
    got = scheduled({}, ros=['-p', 'realtime_priority:=0', '-p', 'cpus:=4096',
                             '-p', 'cpu_latency_us:=-1'])
    [line] = got['lines']
    assert got['refused'] and got['cpus'] == ALLOWED and '\n' not in line
    assert "cpus '4096' refused (Invalid argument)" in line


def test_values_of_the_wrong_kind_are_left_at_their_defaults_for_the_node_to_refuse():
    assert scheduling_from({'realtime_priority': 100, 'cpus': 'x', 'cpu_latency_us': 'a'},
                           {}) == (LoopScheduling(), [])
    assert scheduling_from({'realtime_priority': True}, {})[0] == LoopScheduling()
    assert cpu_set('auto', {0, 3}) == {3} and cpu_set('auto', {0, 3}, fifo=False) == {0, 3}
    assert cpu_set('all', {0, 3}) == {0, 3} and cpu_set(' 1,2 ', {0}) == {1, 2}
    assert cpu_set('', {0}) is None and cpu_set('-1', {0}) is None


def test_a_process_outside_the_loop_keeps_the_default_scheduler():
    cpu = ALLOWED[0]
    got = scheduled({'RIP_RT_PRIORITY': '1', 'RIP_CPUS': str(cpu), 'RIP_CPU_LATENCY_US': '0'},
                    role='recorder')
    assert got == {'lines': [], 'refused': None, 'fifo': False, 'priority': 0, 'cpus': [cpu],
                   'latency_held': False}
    [line] = scheduled({'RIP_CPUS': '4096'}, role='recorder')['lines']
    assert line.startswith('node: RIP_CPUS=4096 not applied: ')


def test_the_loops_own_cpus_take_the_place_of_rip_cpus_for_the_loop_only():
    first, last = ALLOWED[0], ALLOWED[-1]
    environ = {'RIP_CPUS': str(first), 'RIP_LOOP_CPUS': str(last)}
    assert scheduled(environ)['cpus'] == [last]
    assert scheduled(environ, role='recorder')['cpus'] == [first]
    assert scheduled({'RIP_CPUS': str(first)})['cpus'] == [first]


def test_the_kernel_sees_the_request_while_the_process_lives_and_not_after():
    if cpu_latency_refused() is not None or not os.access(CPU_LATENCY_DEVICE, os.R_OK):
        pytest.skip(f'{CPU_LATENCY_DEVICE} not writable and readable here (the refusal: above)')
    before = aggregate_latency_us()
    if before <= 7:
        pytest.skip(f'another process holds a request of {before} us: 7 would not show')
    holder = subprocess.Popen(
        [sys.executable, '-c', 'import sys; from rip_core.scheduling import hold_cpu_latency; '
         'print(hold_cpu_latency(7), flush=True); sys.stdin.read()'],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == 'None'
        assert aggregate_latency_us() == min(before, 7)
    finally:
        holder.communicate('')
    assert aggregate_latency_us() == before   # dropped by the kernel at the holder's end


def aggregate_latency_us() -> int:
    """The kernel's CPU latency bound now: the least of every request held [us]."""
    with open(CPU_LATENCY_DEVICE, 'rb') as device:
        return int.from_bytes(device.read(4), sys.byteorder, signed=True)


def test_the_request_is_the_value_in_the_kernels_four_bytes_and_a_failed_write_holds_none(
        tmp_path):
    device = tmp_path / 'cpu_dma_latency'
    device.touch()
    out = subprocess.run(
        [sys.executable, '-c', 'import os, sys; from rip_core import scheduling as s; '
         'print(s.hold_cpu_latency(7, sys.argv[1]), len(s._held)); '
         'print(s.hold_cpu_latency(7, "/dev/full"), len(s._held))', str(device)],
        check=True, capture_output=True, text=True).stdout.splitlines()
    assert out == ['None 1', '/dev/full: No space left on device 1']
    assert device.read_bytes() == (7).to_bytes(4, sys.byteorder, signed=True)


def test_bad_latency_values_and_devices_are_reported_without_a_request():
    assert 'is not a latency' in hold_cpu_latency(-1)
    assert hold_cpu_latency(0, device='/nonexistent/cpu_dma_latency') == (
        '/nonexistent/cpu_dma_latency: No such file or directory')
