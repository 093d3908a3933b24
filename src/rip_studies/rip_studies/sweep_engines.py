# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The robustness sweep's engines: its runs on this machine's cores or on a Dask cluster.

`execute(plan, ...)` runs a SweepPlan (the conditions and their runs, rip_studies.sweep_runs)
and returns the result record with the statistics of each condition
(rip_studies.sweep_plan.summarize). Runs go to a process pool (`workers` processes, each
with one BLAS thread) or, with `cluster`, to a Dask distributed scheduler whose workers have
the rip packages installed; each run is a pure function of its set-up, so identical seeds
give identical results on either engine. On a cluster the runs go in small chunks, and the
scheduler forgets each chunk once its results arrived: a worker's death costs only its
unfinished chunks, which the other workers run again. A lost scheduler, or no worker for
WORKER_WAIT_S, is a ClusterError saying how many runs had finished.

`progress` is anything with `advance(n)`, `done` and `total` (rip_bringup.sweep.Progress
draws it on a terminal).
"""

from __future__ import annotations

import asyncio
import logging
import math
import os
import signal
import time
from dataclasses import dataclass
from typing import NoReturn

from rip_studies.errors import ClusterError
from rip_studies.metrics import finite_or_none
from rip_studies.sweep_axes import Condition
from rip_studies.sweep_plan import summarize
from rip_studies.sweep_runs import SweepRun, SweepTask, run_chunk

BLAS_THREAD_VARIABLES = ('OPENBLAS_NUM_THREADS', 'OMP_NUM_THREADS', 'MKL_NUM_THREADS')
MAX_CHUNK = 8                # runs per task sent to a worker
CLUSTER_MAX_CHUNK = 2        # on a cluster: a worker's death loses at most this many per thread
CHUNKS_PER_SLOT = 4          # load balance: at least this many chunks per worker
CONNECT_TIMEOUT_S = 10.0
WORKER_WAIT_S = 60.0         # the longest wait for a worker [s], at the start or when none is left
POLL_S = 1.0                 # the workers are looked at after this long without a result [s]
LOST_SCHEDULER = 'lost the connection to the scheduler'


@dataclass
class SweepPlan:
    scenario: str
    conditions: list[Condition]
    tasks: list[SweepTask]
    rejected: dict[float, int]                       # spread -> rejected attempts
    factors: dict[float, list[tuple[float, ...]]]    # spread -> factors of draw i
    draws: int
    seed: int
    duration: float
    score_from: float


def _quiet_interrupt() -> None:
    """
    Start a pool worker that ends at once and silently on Ctrl-C.

    Ctrl-C is SIGINT to the whole process group; the parent reports the interruption.
    """
    signal.signal(signal.SIGINT, lambda *_: os._exit(128 + signal.SIGINT))


def chunked(tasks: list[SweepTask], slots: int,
            max_chunk: int = MAX_CHUNK) -> list[list[SweepTask]]:
    size = max(1, min(max_chunk, math.ceil(len(tasks) / (max(1, slots) * CHUNKS_PER_SLOT))))
    return [tasks[i:i + size] for i in range(0, len(tasks), size)]


def default_workers() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:   # pragma: no cover - not on Linux
        return os.cpu_count() or 1


def run_local(tasks, workers: int, progress) -> list[SweepRun]:
    """In this process (workers == 1) or on a pool of `workers` processes."""
    # imported here: every `rip` command builds this module's parser, few need a pool
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from multiprocessing import get_context
    if workers == 1:
        results = []
        for chunk in chunked(tasks, 1):
            results.extend(run_chunk(chunk))
            progress.advance(len(chunk))
        return results
    chunks = chunked(tasks, workers)
    # one BLAS thread per worker: the runs are single-threaded, and a worker's idle BLAS
    # threads spin after each small solve, taking the cores the other workers need
    for name in BLAS_THREAD_VARIABLES:
        os.environ.setdefault(name, '1')
    pool = ProcessPoolExecutor(max_workers=min(workers, len(chunks)),
                               mp_context=get_context('spawn'), initializer=_quiet_interrupt)
    results = []
    try:
        futures = {pool.submit(run_chunk, chunk): len(chunk) for chunk in chunks}
        for future in as_completed(futures):
            results.extend(future.result())
            progress.advance(futures[future])
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown()
    return results


def run_dask(tasks, address: str, progress) -> list[SweepRun]:
    """
    On the Dask distributed scheduler at `address`; its workers need the rip packages.

    ClusterError when the scheduler is lost, or no worker is connected for WORKER_WAIT_S s.
    """
    try:
        from distributed import Client
    except ImportError:
        raise ClusterError(
            '--cluster needs the dask distributed package (requirements.txt)') from None
    # the sweep reports the cluster's failures itself, in one line: distributed's client
    # logs them too, as warnings and tracebacks (a result lost with its worker, the
    # reconnection cancelled when the client closes)
    client_log = logging.getLogger('distributed.client')
    level = client_log.level
    client_log.setLevel(logging.CRITICAL)
    try:
        return asyncio.run(_on_cluster(Client, tasks, address, progress))
    finally:
        client_log.setLevel(level)


async def _on_cluster(client_type, tasks, address: str, progress) -> list[SweepRun]:
    """run_dask's work, with a client of `client_type` (distributed.Client)."""
    try:
        client = await client_type(address, asynchronous=True, timeout=CONNECT_TIMEOUT_S)
    except (OSError, TimeoutError, ValueError) as exc:
        raise ClusterError(f'--cluster {address}: cannot reach a Dask scheduler ({exc})') from None
    async with client:
        await _wait_for_worker(client, address, progress)
        slots = sum((await client.nthreads()).values())
        return await _collect(client, chunked(tasks, slots, CLUSTER_MAX_CHUNK), address,
                              progress)


async def _collect(client, chunks, address: str, progress) -> list[SweepRun]:
    """
    Run `chunks` on the cluster; return their runs' results in the order they arrive.

    A chunk's future is released once its result is read (_fetch), so that the scheduler
    forgets it: a worker's death costs only the chunks whose results had not arrived. After
    POLL_S s without a result, the workers are looked at (_wait_for_worker).
    """
    fetches = {asyncio.ensure_future(_fetch(client.submit(run_chunk, chunk, pure=False)))
               for chunk in chunks}
    results = []
    while fetches:
        done, fetches = await asyncio.wait(fetches, timeout=POLL_S,
                                           return_when=asyncio.FIRST_COMPLETED)
        if not done:
            await _wait_for_worker(client, address, progress)
        for fetch in done:
            runs = fetch.result()
            if isinstance(runs, Exception):
                _reraise(runs, address, progress)
            results.extend(runs)
            progress.advance(len(runs))
    return results


async def _fetch(future) -> list[SweepRun] | Exception:
    """
    Return a chunk's results, or the exception reading them raised; release its future.

    Returned, not raised: _collect raises the first it reads (_reraise), and a task's
    exception nobody reads, as the other fetches' when the sweep stops, would be logged.
    """
    try:
        return await future
    except Exception as exc:
        return exc
    finally:
        future.release()


def _reraise(exc: Exception, address: str, progress) -> NoReturn:
    """Raise what reading a chunk's result raised: a ClusterError if the cluster failed."""
    from distributed import KilledWorker
    from distributed.client import FutureCancelledError
    if isinstance(exc, FutureCancelledError):
        what = (LOST_SCHEDULER if exc.reason == 'scheduler-connection-lost'
                else f'the runs were cancelled ({exc.reason})')
    elif isinstance(exc, KilledWorker):
        what = ('each worker that ran a chunk of runs died (the scheduler\'s allowed-failures: '
                f'{exc.allowed_failures})')
    elif isinstance(exc, OSError):
        what = LOST_SCHEDULER
    else:
        raise exc
    raise _stopped(address, progress, what) from None


async def _wait_for_worker(client, address: str, progress) -> None:
    """Return once a worker is connected; ClusterError after WORKER_WAIT_S s without one."""
    if client.status != 'running':
        raise _stopped(address, progress, LOST_SCHEDULER)
    try:
        await client.wait_for_workers(1, timeout=WORKER_WAIT_S)
    except TimeoutError:
        raise _stopped(address, progress, f'no worker for {WORKER_WAIT_S:g} s') from None
    except OSError:
        raise _stopped(address, progress, LOST_SCHEDULER) from None


def _stopped(address: str, progress, what: str) -> ClusterError:
    """Return the error that ends a sweep on the cluster: `what`, after how many runs."""
    return ClusterError(f'--cluster {address}: {what}; {progress.done} of {progress.total} '
                        'runs had finished')


def execute(plan: SweepPlan, workers: int, cluster: str | None, progress) -> dict:
    """Run the plan; return the JSON-ready result and each condition's runs (SweepRun)."""
    start = time.perf_counter()
    if cluster:
        results = run_dask(plan.tasks, cluster, progress)
    else:
        results = run_local(plan.tasks, workers, progress)
    wall = time.perf_counter() - start
    results.sort(key=lambda r: r.task_id)
    per_condition = [[] for _ in plan.conditions]
    for r in results:
        per_condition[r.condition].append(r)
    conditions = []
    for cond, runs in zip(plan.conditions, per_condition):
        entry = cond.as_dict()
        entry.update(summarize(runs, plan.rejected[cond.spread]))
        entry['failed_draws'] = [{'draw': i, 'factors': [round(f, 4) for f in
                                                         plan.factors[cond.spread][i]]}
                                 for i in entry['failed_draws']]
        conditions.append(entry)
    sim = sum(r.sim_time_s for r in results)
    return finite_or_none({
        'scenario': plan.scenario,
        'seed': plan.seed,
        'draws_per_condition': plan.draws,
        'duration_s': plan.duration,
        'score_from_s': plan.score_from,
        'engine': f'dask {cluster}' if cluster else f'processes x{workers}',
        'conditions': conditions,
        'runs': len(results),
        'sim_time_s': sim,
        'sim_s_per_wall_s': sim / wall if wall > 0 else None,
        'wall_time_s': wall,
    }), per_condition
