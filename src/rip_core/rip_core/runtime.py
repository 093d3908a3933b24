# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The main() of every node of the stack: init, spin, clean shutdown on Ctrl-C and SIGTERM.

Executor: RIP_EXECUTOR=events (default) runs rclpy.experimental.EventsExecutor, the C++
event queue of rclpy 7.1; RIP_EXECUTOR=single runs the classic SingleThreadedExecutor. All
callbacks of a node run on one thread either way. The EventsExecutor costs the loop's nodes
less CPU and the loop fewer missed samples (benchmarks/graph_latency.py compares the two;
its figures are on the results pages (docs/results/)).

Life of a node, the same for every node of the stack (hooks optional, looked up by name):
  1. build     make_node(); a configuration error here (config_errors or rclpy's
               ParameterException: a bad params file, -p value) is one line on stderr,
               `<name>: configuration refused: <reason>`, and exit code 2.
  2. start     node.start(), once the node is in the executor and the executor has taken
               its first events (the first spin holds the GIL ~0.1 s); it runs in the
               executor's thread and may start the node's own threads (the driver's cycle,
               the recorder's capture). It refuses a configuration as build does.
  3. spin      until SIGINT or SIGTERM (a flag the loop looks at every SPIN_SLICE_S) or
               until a node's `done` future completes (the lock-step plant at its stop time,
               a recorder's --duration, the driver's cycle thread ending). A `done` that
               ends with an exception (the driver's cycle failed, the recorder's disk is
               full) is raised from spin_node after the teardown, for the node's main() to
               report with its own exit code. A stop signal while a node is built ends
               the process once that node is built, before the next build and the start;
               the signal is not raised into the build, which may be compiling a kernel
               (an exception raised inside numba's compiler breaks it). The signal itself
               calls node.stopping() at once (in the signal handler: it may only set
               flags), before the spin ends: a launch stops every node together, and what
               a node measures of the loop (the plant's misses) must end before its peers
               do.
  4. teardown  the executor lets go of the nodes (remove_node, shutdown), then node.finish()
               (stop the node's threads, zero an output, close a file, write a report: the
               context is still up, so it may log and publish), then destroy_node(), each in
               reverse order of creation, then rclpy shuts down. finish() runs for every
               node that was built, also after a refused start or a failure.
The exit code is 0 after a signal or a `done` without an exception, without a traceback.
rclpy's own signal handlers are not installed: EventsExecutor.spin() does not return on
them (with rclpy 7.1.6 the process hangs on SIGINT and SIGTERM), and a
KeyboardInterrupt raised inside a callback is logged with its stack by the executor.
A fatal signal inside rclpy or the DDS library (SIGSEGV, SIGABRT) prints the Python stack
of every thread on stderr first (faulthandler), which the launch shows under the node's
name.

Scheduling, before rclpy starts its threads (which inherit it): a process of the loop
(spin_node(..., stage=LoopStage...): the simulated plant, the reference, the controller, the
identification experiment; the composed set by its first node's) reads its LoopScheduling
parameters (rip_core.scheduling: realtime_priority, cpus, cpu_latency_us) from its command
line as rcl will give them to the node (rip_core.ros_args), with the RIP_* overrides, and
applies them: by default SCHED_FIFO at LOOP_PRIORITY less its stage (the plant at it, the
controller one and the reference two below: rip_core.scheduling), the last CPU, and a CPU wake-up
latency request of 0 us, so `ros2 run` and `ros2 launch` get what `rip launch` gets. Once the
node is built it logs one line saying what applied and what the system refused (no
CAP_SYS_NICE or RLIMIT_RTPRIO, a CPU not allowed, no write access to /dev/cpu_dma_latency),
and the process runs on without it. The others (recorder, live view, player) keep the
default scheduler, so that they never take a CPU from the loop; RIP_CPUS=0,1 pins them (and
the loop's, unless RIP_LOOP_CPUS or its cpus parameter says otherwise). The driver schedules
its own threads by its realtime_priority parameter.
"""

from __future__ import annotations

import faulthandler
import os
import signal
import sys

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.exceptions import ParameterException
from rclpy.executors import SingleThreadedExecutor
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future

from rip_core import transport
from rip_core.errors import RosArgsError, SchedulingError
from rip_core.params import values
from rip_core.ros_args import node_name, parameter_values
from rip_core.scheduling import (CPU_LATENCY_DEVICE, CPUS_ENV, SCHEDULING_ENVS, LoopScheduling,
                                 LoopStage, cpu_set, hold_cpu_latency, request_fifo,
                                 scheduling_from)
from rip_msgs.names import NAMESPACE

EXECUTORS = ('events', 'single')
SPIN_SLICE_S = 0.1   # longest wait inside the executor before the stop flag is looked at [s]


def make_executor():
    kind = os.environ.get('RIP_EXECUTOR', 'events')
    if kind == 'events':
        from rclpy.experimental import EventsExecutor
        return EventsExecutor()
    if kind == 'single':
        return SingleThreadedExecutor()
    raise SystemExit(f'RIP_EXECUTOR must be one of {", ".join(EXECUTORS)}, got {kind!r}')


def apply_scheduling(name: str, environ=os.environ) -> list[str]:
    """Apply RIP_CPUS to a process outside the loop; return what was refused, one line each."""
    cpus = environ.get(CPUS_ENV, '').strip()
    if not cpus:
        return []
    chosen = cpu_set(cpus, os.sched_getaffinity(0))
    reason = _set_cpus(chosen) if chosen is not None else 'not a list of CPUs'
    if reason is None:
        return []
    return [f'{name}: {CPUS_ENV}={cpus} not applied: {reason}; running on every CPU allowed '
            f'({_cpu_text(os.sched_getaffinity(0))})']


def apply_loop_scheduling(wanted: LoopScheduling,
                          stage: LoopStage = LoopStage.SAMPLE) -> tuple[str, bool]:
    """
    Apply `wanted` to this thread (and the threads it starts) and this process, at `stage`.

    Returns the one line that says what applied, and whether the system refused anything.
    """
    refused = False
    priority = stage.priority(wanted.realtime_priority)
    fifo = priority > 0
    reason = request_fifo(priority)   # also the 1 ns timer slack
    below = (f' (realtime_priority {wanted.realtime_priority} less '
             f'{wanted.realtime_priority - priority}: the {stage.name.lower()} stage)'
             if fifo and priority != wanted.realtime_priority else '')
    if reason is None:
        said = (f'SCHED_FIFO priority {priority}{below}' if fifo
                else 'the default scheduler (realtime_priority 0)')
    else:
        refused, fifo = True, False
        said = (f'the default scheduler: SCHED_FIFO {priority}{below} refused '
                f'({reason}; needs CAP_SYS_NICE or an RLIMIT_RTPRIO)')
    allowed = os.sched_getaffinity(0)
    chosen = cpu_set(wanted.cpus, allowed, fifo)
    cpu_reason = _set_cpus(chosen) if chosen != allowed else None
    if cpu_reason is None:
        said += f', {_cpu_text(os.sched_getaffinity(0))}'
    else:
        refused = True
        said += (f', {_cpu_text(allowed)}: cpus {wanted.cpus!r} refused ({cpu_reason})')
    if wanted.cpu_latency_us < 0:
        said += ', no CPU latency request'
    else:
        latency_reason = hold_cpu_latency(wanted.cpu_latency_us)
        if latency_reason is None:
            said += f', CPU wake-up latency {wanted.cpu_latency_us} us held'
        else:
            refused = True
            said += (f', idle CPUs may halt: CPU latency request {wanted.cpu_latency_us} us '
                     f'refused ({latency_reason}; needs write access to {CPU_LATENCY_DEVICE})')
    return said, refused


def _set_cpus(cpus: set[int]) -> str | None:
    """Pin this process to `cpus`; return why not (a phrase), None when done."""
    try:
        os.sched_setaffinity(0, cpus)
    except (ValueError, OSError) as exc:
        return getattr(exc, 'strerror', None) or str(exc)
    return None


def _cpu_text(cpus) -> str:
    """Return 'CPU 1' or 'CPUs 0,1'."""
    listed = ','.join(str(c) for c in sorted(cpus))
    return f'CPU {listed}' if len(cpus) == 1 else f'CPUs {listed}'


def wanted_scheduling(argv: list[str], node: str,
                      environ=os.environ) -> tuple[LoopScheduling, list[str]]:
    """
    Return the LoopScheduling that argv and the RIP_* overrides give node `node` (in /rip).

    With the lines that say which overrides were bad; a params file that cannot be read
    leaves the defaults (the node refuses the file when it is built).
    """
    fqn = node_name(argv, node, NAMESPACE)
    try:
        values = parameter_values(argv, fqn)
    except RosArgsError:
        values = {}
    return scheduling_from(values, environ)


def _overridden(environ=os.environ) -> bool:
    """Say whether a RIP_* variable overrides a LoopScheduling parameter in this process."""
    return any(environ.get(env, '').strip() for env in SCHEDULING_ENVS)


def _check_declared(nodes, applied: LoopScheduling) -> None:
    """
    Warn when a built node's own LoopScheduling parameters differ from what applied.

    Not when a RIP_* variable overrides them (a bad one included): then they differ by intent.
    """
    if _overridden():
        return
    for node in nodes:
        for key, value in applied.as_parameters().items():
            if node.has_parameter(key) and node.get_parameter(key).value != value:
                node.get_logger().warning(
                    f'{key} is {node.get_parameter(key).value!r} here, but the process was '
                    f'scheduled with {value!r} (the first node\'s parameters)')


def after_queued(node, callback, *args) -> None:
    """
    Run callback(*args) after the events already queued in the node's executor.

    For output that is not the loop's (diagnostics, display copies), sent after a command:
    in the composed set, where a node's callbacks share a thread with its peers', the
    command's arrival at the plant (queued when it was published) is taken first by the
    EventsExecutor; the SingleThreadedExecutor runs tasks before its next wait, so there it
    only moves the publishes out of the callback. Run at once when the node is in no
    executor; a task still queued when the process stops is dropped (one control step's
    diagnostics at most).
    """
    executor = node.executor
    if executor is None:
        callback(*args)
    else:
        executor.create_task(callback, *args)


def spin_node(name: str, make_node, config_errors: tuple[type[Exception], ...] = (),
              args: list[str] | None = None, stage: LoopStage | None = None) -> int:
    """
    Build node `name` with `make_node()`, run it as the module doc says; return the exit code.

    `config_errors` are the exceptions by which the node refuses its configuration; `args`
    the command line for rclpy (default sys.argv); `stage`: the process's place in the loop,
    scheduled by the node's LoopScheduling parameters; None for a process outside the loop.
    """
    return spin_nodes(name, [make_node], config_errors, args,
                      None if stage is None else name, stage or LoopStage.SAMPLE)


def spin_nodes(name: str, makers, config_errors: tuple[type[Exception], ...] = (),
               args: list[str] | None = None, scheduled_by: str | None = None,
               stage: LoopStage = LoopStage.SAMPLE) -> int:
    """
    Run the nodes `maker()` for each of makers in one executor, as spin_node runs one.

    The process `name` ends when any node's `done` future completes (or on a stop signal).
    `scheduled_by`: the node (in /rip) whose LoopScheduling parameters schedule the process
    as one of the loop's, at `stage`; None for a process outside the loop.
    """
    stop = []
    nodes = []

    def on_signal(signum, frame):
        stop.append(signum)
        for node in nodes:
            if hasattr(node, 'stopping'):
                node.stopping()

    previous = {sig: signal.signal(sig, on_signal) for sig in (signal.SIGINT, signal.SIGTERM)}
    faulthandler.enable()   # a crash in rclpy or DDS leaves its Python stack on stderr
    argv = sys.argv if args is None else args
    if scheduled_by is None:
        for line in apply_scheduling(name):
            print(line, file=sys.stderr)
    else:
        wanted, bad = wanted_scheduling(argv, scheduled_by)
        said, refused = apply_loop_scheduling(wanted, stage)
    done = []
    executor = None
    try:
        transport.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
        try:
            for make_node in makers:
                nodes.append(make_node())
                if stop:   # asked to stop while building (a first build compiles for seconds)
                    return 0
            if scheduled_by is not None:
                for node in nodes:   # a bad cpus: refused here, as a range by the descriptor
                    LoopScheduling.of(values(node.get_parameters(
                        [n for n in LoopScheduling.names() if node.has_parameter(n)])))
                logger = nodes[0].get_logger()
                for line in bad:
                    logger.warning(line)
                (logger.warning if refused or bad else logger.info)(f'scheduling: {said}')
                _check_declared(nodes, wanted)
            executor = make_executor()
            for node in nodes:
                executor.add_node(node)
            executor.spin_once(timeout_sec=0.0)
            for node in nodes:
                if hasattr(node, 'start'):
                    node.start()
        except (ParameterException, SchedulingError, *config_errors) as exc:
            print(f'{name}: configuration refused: {exc}', file=sys.stderr)
            return 2
        done = [node.done for node in nodes if getattr(node, 'done', None) is not None]
        _spin(executor, nodes[0], done, stop)
    finally:
        _teardown(executor, nodes)
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    # after the teardown: a `done` may also fail while finish() stops the node's thread
    failure = next((f.exception() for f in done if f.done() and f.exception() is not None),
                   None)
    if failure is not None:
        raise failure
    return 0


def _spin(executor, node, done: list, stop: list) -> None:
    """
    Step 3 of the module doc: spin until a `done` completes or `stop` holds a signal.

    The EventsExecutor runs its callbacks in its own loop (spin_until_future_complete), not
    one event per call from here: about a tenth less CPU in the 1 kHz loop. It returns at
    the slice's end only when its queue is empty, which a composed lock-step set never
    lets it be, so a steady timer on `node` looks at the stop flag every SPIN_SLICE_S (a
    signal handler only sets the flag: a Future's lock is not re-entrant). The
    SingleThreadedExecutor keeps one event per call: it would add a callback to the
    future at every call and every callback, for the whole run.
    """
    if isinstance(executor, SingleThreadedExecutor):
        while not stop and not any(future.done() for future in done):
            executor.spin_once(timeout_sec=SPIN_SLICE_S)
        return
    ended = Future()

    def end(_=None) -> None:
        if not ended.done():
            ended.set_result(None)

    for future in done:
        future.add_done_callback(end)
    watch = node.create_timer(SPIN_SLICE_S, lambda: end() if stop else None,
                              clock=Clock(clock_type=ClockType.STEADY_TIME))
    try:
        while not stop and not ended.done():
            executor.spin_until_future_complete(ended, timeout_sec=SPIN_SLICE_S)
    finally:
        node.destroy_timer(watch)


def _teardown(executor, nodes) -> None:
    """Step 4 of the module doc; finish() and destroy_node() run even if a step before failed."""
    try:
        # the executor lets go of the node before the node is destroyed: an event that
        # reaches it meanwhile (a peer killed, a subscription unmatched) must not find its
        # handler half torn down (a segfault in the event handler's teardown was seen)
        if executor is not None:
            for node in reversed(nodes):
                executor.remove_node(node)
            executor.shutdown()
    finally:
        try:
            for node in reversed(nodes):
                if hasattr(node, 'finish'):
                    node.finish()
        finally:
            for node in reversed(nodes):
                node.destroy_node()
            rclpy.try_shutdown()
