"""Optional real-time scheduling and CPU affinity of a node (rip_core.runtime.apply_scheduling).

Each case runs in a child process, so the test process keeps its own scheduling. Where the
system permits SCHED_FIFO (CAP_SYS_NICE or RLIMIT_RTPRIO) it must be in force afterwards;
where not, the refusal is one line naming the variable, and the process runs on unchanged.
A process outside the loop (the recorder, the live view) never takes SCHED_FIFO.
"""

import json
import os
import subprocess
import sys

CHILD = '''
import json, os, sys
from rip_core.runtime import apply_scheduling
refused = apply_scheduling('node', json.loads(sys.argv[1]), loop=sys.argv[2] == 'loop')
print(json.dumps({'refused': refused, 'fifo': os.sched_getscheduler(0) == os.SCHED_FIFO,
                  'cpus': sorted(os.sched_getaffinity(0))}))
'''


def scheduled(environ: dict, role: str = 'loop') -> dict:
    out = subprocess.run([sys.executable, '-c', CHILD, json.dumps(environ), role], check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out)


def test_nothing_asked_nothing_changed():
    got = scheduled({})
    assert got == {'refused': [], 'fifo': False, 'cpus': sorted(os.sched_getaffinity(0))}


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
    got = scheduled({'RIP_RT_PRIORITY': '1', 'RIP_CPUS': str(cpu)}, role='recorder')
    assert got == {'refused': [], 'fifo': False, 'cpus': [cpu]}


def test_the_loops_own_cpus_take_the_place_of_rip_cpus_for_the_loop_only():
    first, last = min(os.sched_getaffinity(0)), max(os.sched_getaffinity(0))
    environ = {'RIP_CPUS': str(first), 'RIP_LOOP_CPUS': str(last)}
    assert scheduled(environ)['cpus'] == [last]
    assert scheduled(environ, role='recorder')['cpus'] == [first]
