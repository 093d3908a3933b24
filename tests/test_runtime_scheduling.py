"""Optional real-time scheduling and CPU affinity of a node (rip_core.runtime.apply_scheduling).

Each case runs in a child process, so the test process keeps its own scheduling. Where the
system permits SCHED_FIFO (CAP_SYS_NICE or RLIMIT_RTPRIO) it must be in force afterwards;
where not, the refusal is one line naming the variable, and the process runs on unchanged.
A process outside the loop (the recorder, the live view) never takes SCHED_FIFO. The CPU
latency request (RIP_CPU_LATENCY_US) is an open /dev/cpu_dma_latency, held by a process of
the loop for its life: the kernel's aggregate reads back the value while it lives and the
default once it has ended.
"""

import json
import os
import subprocess
import sys

import pytest

from rip_core.scheduling import CPU_LATENCY_DEVICE, cpu_latency_refused, hold_cpu_latency

CHILD = '''
import json, os, sys
from rip_core.runtime import apply_scheduling
from rip_core.scheduling import holds_cpu_latency
refused = apply_scheduling('node', json.loads(sys.argv[1]), loop=sys.argv[2] == 'loop')
print(json.dumps({'refused': refused, 'fifo': os.sched_getscheduler(0) == os.SCHED_FIFO,
                  'cpus': sorted(os.sched_getaffinity(0)),
                  'latency_held': holds_cpu_latency()}))
'''


def scheduled(environ: dict, role: str = 'loop') -> dict:
    out = subprocess.run([sys.executable, '-c', CHILD, json.dumps(environ), role], check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out)


def test_nothing_asked_nothing_changed():
    got = scheduled({})
    assert got == {'refused': [], 'fifo': False, 'cpus': sorted(os.sched_getaffinity(0)),
                   'latency_held': False}


def test_priority_and_cpus_are_applied_or_refused_in_one_line_each():
    cpu = min(os.sched_getaffinity(0))
    got = scheduled({'RIP_RT_PRIORITY': '1', 'RIP_CPUS': str(cpu)})
    assert got['cpus'] == [cpu] and not any('RIP_CPUS' in line for line in got['refused'])
    if got['fifo']:
        assert got['refused'] == []
    else:
        [line] = got['refused']
        assert line.startswith('node: RIP_RT_PRIORITY=1 (SCHED_FIFO) not applied: ')


def test_values_the_system_refuses_are_reported_and_change_nothing():
    got = scheduled({'RIP_RT_PRIORITY': 'high', 'RIP_CPUS': '4096'})
    assert got['fifo'] is False and got['cpus'] == sorted(os.sched_getaffinity(0))
    assert [line.split(' not applied')[0] for line in got['refused']] == [
        'node: RIP_RT_PRIORITY=high (SCHED_FIFO)', 'node: RIP_CPUS=4096']
    assert all('\n' not in line for line in got['refused'])


def test_a_process_outside_the_loop_keeps_the_default_scheduler():
    cpu = min(os.sched_getaffinity(0))
    got = scheduled({'RIP_RT_PRIORITY': '1', 'RIP_CPUS': str(cpu), 'RIP_CPU_LATENCY_US': '0'},
                    role='recorder')
    assert got == {'refused': [], 'fifo': False, 'cpus': [cpu], 'latency_held': False}


def test_the_loops_own_cpus_take_the_place_of_rip_cpus_for_the_loop_only():
    first, last = min(os.sched_getaffinity(0)), max(os.sched_getaffinity(0))
    environ = {'RIP_CPUS': str(first), 'RIP_LOOP_CPUS': str(last)}
    assert scheduled(environ)['cpus'] == [last]
    assert scheduled(environ, role='recorder')['cpus'] == [first]


def test_a_loop_process_holds_the_cpu_latency_request_for_its_life_or_says_why_not():
    got = scheduled({'RIP_CPU_LATENCY_US': '0'})
    refused = cpu_latency_refused()
    if refused is None:
        assert got['latency_held'] and got['refused'] == []
    else:
        assert not got['latency_held']
        [line] = got['refused']
        assert line.startswith('node: RIP_CPU_LATENCY_US=0 (CPU wake-up latency) not applied: ')
    assert scheduled({'RIP_CPU_LATENCY_US': 'off'})['latency_held'] is False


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
    got = scheduled({'RIP_CPU_LATENCY_US': 'fast'})
    [line] = got['refused']
    assert "RIP_CPU_LATENCY_US=fast (CPU wake-up latency) not applied: 'fast' is not" in line
    assert not got['latency_held']
    assert 'is not a latency' in hold_cpu_latency(-1)
    assert hold_cpu_latency(0, device='/nonexistent/cpu_dma_latency') == (
        '/nonexistent/cpu_dma_latency: No such file or directory')
