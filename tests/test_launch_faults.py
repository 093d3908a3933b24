# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""A node that dies during a lock-step recording: the set says which, stops, and the bag opens.

Real `rip launch sim --lockstep --record` processes on the test run's domain; once the run
is under way (the controller has left IDLE, so the recorder has every topic) one node gets
SIGKILL, as an out-of-memory kill or a crash does. In lock-step a dead node would otherwise
hold the loop for ever: the plant waits for a command, the controller for a reference, the
recorder for samples. The launch must notice, stop the others (SIGINT: zero torque, bag
finished), end with one line naming the node and exit code 2, leave no node behind, and
the recording must be readable and lose nothing it received: no sequence gap, no topic
joined late (`rip bag info`'s completeness report); `rip bag recover`-able when the recorder
was the one killed. A report that a slow node's parameters did not come in time is allowed:
on a loaded machine a node can be that slow, and the bag says so.
"""

import signal
import time

import pytest

from graph_helpers import RIP, alive, kill_group, launched_pids, rip
from node_processes import NodeProcess, wait_until

SET = ('plant', 'reference', 'controller', 'recorder')


@pytest.mark.parametrize('victim', SET)
def test_a_killed_node_stops_the_set_naming_it_and_the_bag_opens(tmp_path, victim):
    bag = tmp_path / 'bag'
    launch = NodeProcess([*RIP, 'launch', 'sim', '--lockstep', '--duration', '600',
                          '--record', str(bag)], tmp_path, 'launch')
    pids = {}
    try:
        assert wait_until(lambda: len(launched_pids(launch.stdout)) == len(SET), 60), \
            launch.stderr
        pids = launched_pids(launch.stdout)
        assert wait_until(lambda: 'SWING_UP' in launch.stdout + launch.stderr, 120), \
            launch.stderr[-3000:]
        time.sleep(1.0)                       # samples flowing, a chunk or two in the bag
        killed_at = time.monotonic()
        kill_group(pids[victim])              # SIGKILL of that node only
        code = launch.wait(60)
        took = time.monotonic() - killed_at
        print(f'{victim} killed: the launch ended {took:.2f} s later')
        assert code == 2, launch.stderr[-3000:]
        assert f'[launch] {victim} exited with code -{int(signal.SIGKILL)}: stopping the set' \
            in launch.stdout
        last = launch.stderr.strip().splitlines()[-1]
        assert last == f'rip launch: error: {victim} exited with code -{int(signal.SIGKILL)}', last
        assert 'Traceback' not in launch.stdout + launch.stderr
        assert wait_until(lambda: not any(alive(p) for p in pids.values()), 10), \
            {n: p for n, p in pids.items() if alive(p)}
    finally:
        launch.stop()
        for pid in pids.values():
            kill_group(pid)
    if victim == 'recorder':                  # not closed: the flushed chunks are kept
        info = rip('bag', 'info', str(bag), timeout=300)
        assert info.returncode == 2 and 'rip bag recover' in info.stderr, info.stderr
        assert rip('bag', 'recover', str(bag), timeout=300).returncode == 0
    info = rip('bag', 'info', str(bag), timeout=300)
    assert info.returncode == 0, info.stderr
    assert '/rip/joint_states' in info.stdout and '/rip/torque_cmd' in info.stdout
    allowed = ('no parameters of',) + (('no recorder report',) if victim == 'recorder' else ())
    problems = [line for line in info.stdout.splitlines() if line.startswith('  - ')]
    assert all(p[4:].startswith(allowed) for p in problems), info.stdout
