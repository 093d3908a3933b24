# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
`rip scenario sweep --cluster` when the cluster fails: a Dask scheduler and workers of their own.

Each is a separate process in a session of its own (`python -m distributed.cli.dask_*`,
every port on 127.0.0.1), SIGKILLed mid-sweep as a crash would end it; the sweep is the
`rip` command in a process of its own too, with WORKER_WAIT_S cut to WAIT_S. The workers
count the runs they finish (COUNT_RUNS, a worker preload), so that a test sees how many
runs a dead worker's death had the others compute again. Liveness timeouts only: the tests
assert what happened, never how fast.
"""

import collections
import contextlib
import json
import os
import re
import signal
import subprocess
import sys
import time

import pytest

from rip_studies.sweep_engines import CLUSTER_MAX_CHUNK

pytest.importorskip('distributed')

RUNS = 60
# 60 runs of about 0.1 s each: the sweep lasts seconds, so the kills land mid-sweep
SWEEP = ['paper-case1', '--draws', str(RUNS), '--duration', '60', '--score-from', '1',
         '--json']
WAIT_S = 3.0            # the sweep's WORKER_WAIT_S here
LIVENESS_S = 60.0       # the longest any step may take before the test fails
LOCAL = ['--host', '127.0.0.1', '--dashboard-address', '127.0.0.1:0', '--no-dashboard']
# the sweep, with a shorter wait for a worker than the command's
LAUNCH = ('import sys; import rip_studies.sweep_engines as engines; engines.WORKER_WAIT_S = '
          'float(sys.argv.pop(1)); from rip_bringup.cli import main; sys.exit(main())')
# A worker preload: one line `pid task_id` per run the worker finished, in $RUN_LOG.
COUNT_RUNS = '''
import os

import rip_studies.sweep_runs as sweep


def dask_setup(worker):
    run_task = sweep.run_task
    if run_task.__name__ == 'counted':
        return

    def counted(task):
        result = run_task(task)
        with open(os.environ['RUN_LOG'], 'a') as log:
            log.write(f'{os.getpid()} {task.task_id}\\n')
        return result

    sweep.run_task = counted
'''


def wait_until(condition, what: str) -> None:
    deadline = time.monotonic() + LIVENESS_S
    while not condition():
        if time.monotonic() > deadline:
            pytest.fail(f'{what}: not within {LIVENESS_S:g} s')
        time.sleep(0.05)


def kill(proc: subprocess.Popen) -> None:
    """SIGKILL the process group of `proc` (its own session), as a crash would end it."""
    with contextlib.suppress(ProcessLookupError):
        os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(timeout=LIVENESS_S)


class Cluster:
    """A scheduler and `workers` workers (one thread each), in `directory`."""

    def __init__(self, directory, workers: int, scheduler_env: dict):
        self.dir = directory
        self.env = {**os.environ, 'RUN_LOG': str(directory / 'runs.log'),
                    'DASK_TEMPORARY_DIRECTORY': str(directory)}   # scratch space
        self.procs = []
        (directory / 'count_runs.py').write_text(COUNT_RUNS)
        scheduler_file = str(directory / 'scheduler.json')
        self.scheduler = self._start('scheduler', [
            '-m', 'distributed.cli.dask_scheduler', *LOCAL, '--port', '0',
            '--scheduler-file', scheduler_file], {**self.env, **scheduler_env})
        self.workers = [self._start(f'worker{i}', [
            '-m', 'distributed.cli.dask_worker', *LOCAL, '--nthreads', '1', '--no-nanny',
            '--preload', str(directory / 'count_runs.py'), '--scheduler-file', scheduler_file])
            for i in range(workers)]
        wait_until(self._address, 'the scheduler file')
        self.address = self._address()

    def _address(self) -> str | None:
        try:
            return json.loads((self.dir / 'scheduler.json').read_text())['address']
        except (OSError, ValueError, KeyError):     # not written yet, or half written
            return None

    def _start(self, name: str, argv: list[str], env: dict | None = None):
        with open(self.dir / f'{name}.log', 'w') as log:
            proc = subprocess.Popen([sys.executable, *argv], stdout=log,
                                    stderr=subprocess.STDOUT, env=env or self.env,
                                    start_new_session=True)
        self.procs.append(proc)
        return proc

    def sweep(self, *argv: str) -> subprocess.Popen:
        """Start the sweep on this cluster; its stderr goes to sweep.err (see `stderr`)."""
        with open(self.dir / 'sweep.err', 'w') as err:
            proc = subprocess.Popen(
                [sys.executable, '-c', LAUNCH, str(WAIT_S), 'scenario', 'sweep', *argv,
                 '--cluster', self.address], stdout=subprocess.PIPE, stderr=err, text=True,
                env=self.env, start_new_session=True)
        self.procs.append(proc)
        return proc

    def stderr(self) -> str:
        return (self.dir / 'sweep.err').read_text()

    def runs(self) -> list[tuple[int, int]]:
        """(worker pid, task id) of each run the workers finished, in order."""
        try:
            text = (self.dir / 'runs.log').read_text()
        except FileNotFoundError:
            return []
        return [tuple(map(int, line.split())) for line in text.split('\n')[:-1]]  # whole lines

    def close(self) -> None:
        for proc in self.procs:
            kill(proc)


@pytest.fixture
def cluster(tmp_path):
    """Start a cluster with cluster(workers=2, **scheduler_env); every process ends after."""
    clusters = []

    def start(workers: int = 2, **scheduler_env):
        clusters.append(Cluster(tmp_path, workers, scheduler_env))
        return clusters[-1]

    try:
        yield start
    finally:
        for c in clusters:
            c.close()


def finish(c: Cluster, sweep: subprocess.Popen) -> str:
    """Wait for the sweep's end; return its one line on stderr besides the progress lines."""
    stdout, _ = sweep.communicate(timeout=LIVENESS_S)
    err = c.stderr()
    lines = [line for line in err.splitlines() if not line.startswith('sweep: ')]
    assert 'Traceback' not in err and len(lines) == 1, err
    assert stdout == ''
    return lines[0]


def finished_runs(line: str, c: Cluster, what: str) -> int:
    """The runs `line` says had finished; it must say `what` happened, on `c`."""
    match = re.fullmatch(rf'rip scenario: error: --cluster {re.escape(c.address)}: '
                         rf'{re.escape(what)}; (\d+) of {RUNS} runs had finished', line)
    assert match, line
    return int(match[1])


def some_runs_arrived(c: Cluster) -> None:
    """Wait for the sweep's first progress line: some results reached it."""
    wait_until(lambda: 'sweep: ' in c.stderr(), 'a progress line')


def test_lost_scheduler_is_one_line_and_exit_code_2(cluster):
    c = cluster()
    sweep = c.sweep(*SWEEP)
    some_runs_arrived(c)
    kill(c.scheduler)
    line = finish(c, sweep)
    assert sweep.returncode == 2
    assert 0 < finished_runs(line, c, 'lost the connection to the scheduler') < RUNS


def test_no_worker_left_ends_the_sweep_after_the_wait(cluster):
    c = cluster()
    sweep = c.sweep(*SWEEP)
    some_runs_arrived(c)
    for worker in c.workers:
        kill(worker)
    line = finish(c, sweep)
    assert sweep.returncode == 2
    assert 0 < finished_runs(line, c, f'no worker for {WAIT_S:g} s') < RUNS


def test_no_worker_at_the_start(cluster):
    c = cluster(workers=0)
    sweep = c.sweep(*SWEEP)
    line = finish(c, sweep)
    assert sweep.returncode == 2
    assert finished_runs(line, c, f'no worker for {WAIT_S:g} s') == 0


def test_a_dead_worker_costs_only_its_unfinished_chunks(cluster):
    """
    The results that had arrived are not computed again: of the dead worker's runs (four
    chunks and a run), the others redo at most two chunks, the one it was running and one
    whose result may have been on its way; all of them were redone when the client held
    every future to the end.
    """
    c = cluster()
    victim = c.workers[0]
    sweep = c.sweep(*SWEEP)
    wait_until(lambda: sum(pid == victim.pid for pid, _ in c.runs()) > 4 * CLUSTER_MAX_CHUNK,
               'four chunks and a run on the first worker')
    kill(victim)
    stdout, _ = sweep.communicate(timeout=LIVENESS_S)
    assert sweep.returncode == 0, c.stderr()
    assert 'Traceback' not in c.stderr()
    result = json.loads(stdout)
    assert result['runs'] == RUNS and result['conditions'][0]['draws'] == RUNS
    executions = collections.Counter(task for _, task in c.runs())
    assert sorted(executions) == list(range(RUNS))
    assert sum(executions.values()) <= RUNS + 2 * CLUSTER_MAX_CHUNK, executions


def test_a_chunk_that_kills_its_workers_is_one_line(cluster):
    # the scheduler gives a task up at the first death of a worker running it
    c = cluster(DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES='0')
    sweep = c.sweep(*SWEEP)
    wait_until(lambda: any(pid == c.workers[0].pid for pid, _ in c.runs()),
               'a run on the first worker')
    kill(c.workers[0])
    line = finish(c, sweep)
    assert sweep.returncode == 2
    assert finished_runs(line, c, "each worker that ran a chunk of runs died (the scheduler's "
                                  'allowed-failures: 0)') < RUNS
