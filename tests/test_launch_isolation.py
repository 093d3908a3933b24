# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""Node sets that cannot cross-talk by accident, and leave nothing behind.

Real `rip launch sim` processes (real time, the default set) on the test run's domain:
a second launch while one runs must refuse within 5 s, naming the running set, and start
nothing; after the first one ends the domain is free again; a SIGKILL of a launch must take all its nodes with it within 5 s.
"""

import signal
import time

from graph_helpers import RIP, alive, kill_group, launched_pids, rip
from node_processes import NodeProcess, wait_until


def _startup_s() -> float:
    """Wall time of a `rip launch` that stops at its first check: the Python start-up and
    imports, which a loaded machine stretches from a fraction of a second to many."""
    started = time.monotonic()
    assert rip('launch', 'sim', '--duration', 'nan').returncode == 2
    return time.monotonic() - started


def _started(launch: NodeProcess) -> dict[str, int]:
    assert wait_until(lambda: len(launched_pids(launch.stdout)) == 3, 60), launch.stderr
    return launched_pids(launch.stdout)


def test_a_second_launch_on_the_domain_refuses_naming_the_running_set(tmp_path):
    first = NodeProcess([*RIP, 'launch', 'sim'], tmp_path, 'first')
    second = None
    try:
        pids = _started(first)
        # the running set is in the graph once its controller logs its first mode change
        assert wait_until(lambda: 'SWING_UP' in first.stdout + first.stderr, 60)
        startup = _startup_s()
        started = time.monotonic()
        second = NodeProcess([*RIP, 'launch', 'sim'], tmp_path, 'second')
        code = second.wait(30)
        took = time.monotonic() - started
        assert code == 2, second.stderr
        # the floor is 5 s; the domain lock answers at once, so beyond start-up it takes none
        assert took < 5.0 + 1.5 * startup, (took, startup)
        line, = second.stderr.strip().splitlines()
        assert line.startswith('rip launch: error: ROS_DOMAIN_ID='), line
        assert (f'is in use by `rip launch sim` (pid {first.proc.pid}, nodes /rip/plant, '
                '/rip/reference, /rip/controller)') in line
        assert 'started' not in second.stdout
        assert all(alive(pid) for pid in pids.values())   # the first set is untouched
        first.send(signal.SIGINT)
        assert first.wait(30) == 0, first.stderr
        # the domain is free again: a launch gets past the lock (to its input check)
        third = rip('launch', 'sim', '--set', 'controller.nosuch=1', timeout=120)
        assert 'unknown parameter' in third.stderr and 'in use' not in third.stderr
    finally:
        first.stop()
        if second is not None:
            second.stop()


def test_sigkill_of_the_launch_leaves_no_node_behind(tmp_path):
    launch = NodeProcess([*RIP, 'launch', 'sim'], tmp_path, 'launch')
    pids = {}
    try:
        pids = _started(launch)
        assert wait_until(lambda: 'SWING_UP' in launch.stdout + launch.stderr, 60)
        startup = _startup_s()        # how slow the machine is now (a node's stop is alike)
        launch.proc.kill()                                   # SIGKILL, the launcher only
        launch.wait(5)
        assert wait_until(lambda: not any(alive(p) for p in pids.values()), 5.0 + startup), \
            {n: p for n, p in pids.items() if alive(p)}
    finally:
        launch.stop()
        for pid in pids.values():
            kill_group(pid)
