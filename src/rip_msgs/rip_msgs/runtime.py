"""
The main() of every node of the stack: init, spin, clean shutdown on Ctrl-C and SIGTERM.

Executor: RIP_EXECUTOR=events (default) runs rclpy.experimental.EventsExecutor, the C++
event queue of rclpy 7.1; RIP_EXECUTOR=single runs the classic SingleThreadedExecutor. All
callbacks of a node run on one thread either way. Measured on this 2-core machine with the
1 kHz simulated set (benchmarks/graph_latency.py prints the current figures): the three
nodes use about 106 % of a core with EventsExecutor against 144 % with the
SingleThreadedExecutor, and the loop misses several times fewer samples.

Shutdown: SIGINT and SIGTERM set a flag that ends the spin loop, which then returns within
SPIN_SLICE_S; the node's destroy_node() runs (a node that owns a file or hardware finishes
it there), rclpy shuts down and the exit code is 0, without a traceback. rclpy's own signal
handlers are not installed: EventsExecutor.spin() does not return on them (measured with
rclpy 7.1.6: the process hangs on SIGINT and SIGTERM), and a KeyboardInterrupt raised
inside a callback is logged with its stack by the executor. A node with a `done` future
(the lock-step plant with a stop time) also ends, with code 0, when that future completes.
A configuration the node refuses at start-up (a bad params file, -p value) is one line on
stderr and exit code 2. A fatal signal inside rclpy or the DDS library (SIGSEGV, SIGABRT)
prints the Python stack of every thread on stderr first (faulthandler), which the launch
shows under the node's name.

Scheduling (optional, before rclpy starts its threads, which inherit it): RIP_RT_PRIORITY=N
runs the process under SCHED_FIFO at priority N (1-99), RIP_CPUS=0,1 pins it to those CPUs.
Where the system does not permit it (no CAP_SYS_NICE or RLIMIT_RTPRIO, a CPU not in the
allowed set) the node says so in one line on stderr and runs on unchanged.
"""

from __future__ import annotations

import faulthandler
import os
import signal
import sys

import rclpy
from rclpy.exceptions import ParameterException
from rclpy.executors import SingleThreadedExecutor
from rclpy.signals import SignalHandlerOptions

from rip_msgs import transport
from rip_msgs.scheduling import request_fifo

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


PRIORITY_ENV = 'RIP_RT_PRIORITY'
CPUS_ENV = 'RIP_CPUS'


def apply_scheduling(name: str, environ=os.environ) -> list[str]:
    """Apply RIP_RT_PRIORITY and RIP_CPUS to this process; return what was refused, a line each."""
    refused = []
    priority, cpus = environ.get(PRIORITY_ENV, ''), environ.get(CPUS_ENV, '')
    if priority:
        try:
            value = int(priority)
            reason = (request_fifo(value) if 1 <= value <= 99
                      else f'{value} is not a priority')
        except ValueError as exc:
            reason = str(exc)
        if reason is not None:
            refused.append(f'{name}: {PRIORITY_ENV}={priority} (SCHED_FIFO) not applied: '
                           f'{reason}; running with the default scheduler (needs '
                           'CAP_SYS_NICE or an RLIMIT_RTPRIO, and 1-99)')
    if cpus:
        try:
            os.sched_setaffinity(0, {int(c) for c in cpus.split(',')})
        except (ValueError, OSError) as exc:
            refused.append(f'{name}: {CPUS_ENV}={cpus} not applied: '
                           f'{getattr(exc, "strerror", None) or exc}; running on every CPU '
                           f'allowed ({sorted(os.sched_getaffinity(0))})')
    return refused


def spin_node(name: str, make_node, config_errors: tuple[type[Exception], ...] = ()) -> int:
    """
    Build node `name` with `make_node()` and spin it until a stop signal; returns the exit code.

    `config_errors` are the exceptions by which the node refuses its configuration.
    """
    return spin_nodes(name, [make_node], config_errors)


def spin_nodes(name: str, makers, config_errors: tuple[type[Exception], ...] = ()) -> int:
    """
    Spin the nodes `maker()` for each of makers in one executor, as spin_node spins one.

    The process `name` ends when any node's `done` future completes (or on a stop signal);
    the nodes are removed and destroyed in reverse order of creation.
    """
    stop = []

    def on_signal(signum, frame):
        stop.append(signum)

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    faulthandler.enable()   # a crash in rclpy or DDS leaves its Python stack on stderr
    for line in apply_scheduling(name):
        print(line, file=sys.stderr)
    transport.init(args=sys.argv, signal_handler_options=SignalHandlerOptions.NO)
    nodes = []
    executor = None
    code = 0
    try:
        for make_node in makers:
            nodes.append(make_node())
        executor = make_executor()
        for node in nodes:
            executor.add_node(node)
        done = [node.done for node in nodes if getattr(node, 'done', None) is not None]
        while not stop and not any(future.done() for future in done):
            executor.spin_once(timeout_sec=SPIN_SLICE_S)
    except (ParameterException, *config_errors) as exc:
        print(f'{name}: configuration refused: {exc}', file=sys.stderr)
        code = 2
    finally:
        # the executor lets go of the node before the node is destroyed: an event that
        # reaches it meanwhile (a peer killed, a subscription unmatched) must not find its
        # handler half torn down (a segfault in the event handler's teardown was seen)
        if executor is not None:
            for node in reversed(nodes):
                executor.remove_node(node)
            executor.shutdown()
        for node in reversed(nodes):
            node.destroy_node()
        rclpy.try_shutdown()
    return code
