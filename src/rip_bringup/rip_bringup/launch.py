# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
`rip launch SET`: start a node set as separate processes, stream their logs, stop it cleanly.

Sets (NODE_SETS):
  sim  plant (rip_sim), reference and controller (rip_controller); params/sim.yaml
  rig  the DAQ driver (rip_driver) in place of the plant; params/rig.yaml (250 Hz);
       --backend nidaqmx (the card, default of rig.yaml) or sim (the model behind the driver)

Every node runs as `python -m MODULE --ros-args --params-file FILE -p NAME:=VALUE ...` in
its own process group; its stdout and stderr come out here line by line, prefixed with the
node's name. DDS stays on this machine unless ROS_AUTOMATIC_DISCOVERY_RANGE is already set
(e.g. to SUBNET, for multi-host use): LOCALHOST discovery, over loopback UDP only
(rip_core.transport), the launch's own graph probe included.

Scheduling: the loop's processes (plant, controller or experiment, reference, the composed
set) schedule themselves by their LoopScheduling parameters (rip_core.scheduling,
rip_core.runtime): by default SCHED_FIFO at rip_core.scheduling.LOOP_PRIORITY on the last
CPU, the controller one step and the reference two below it (a command preempts the
controller's work after it), holding a CPU wake-up latency request of 0 us, so that the
recorder, the live view and everything else on the machine wait for the loop and not the
other way round, and the loop's threads wake each other on one CPU; both cut the loop's CPU
and its late answers (benchmarks/graph_latency.py; docs/concepts/realtime.md).
The launch tries the priority and the request first, in a thread of its own, and says in
one line what the loop runs with; what the system does not permit it passes on as not asked
for (realtime_priority 0, cpu_latency_us -1), so that it is said once and not by each node.
Set them per node with --set plant.realtime_priority=0 or in the params file, for every
loop process at once with RIP_RT_PRIORITY, RIP_LOOP_CPUS and RIP_CPU_LATENCY_US (off = -1).
The driver's cycle thread has its own realtime_priority parameter. Lock-step has no
deadline: its processes get the default scheduler and make no request, and the RIP_*
overrides are not passed on.

Rig: the driver is a managed (lifecycle) node. The launch starts it with autostart false
and walks it through (rip_bringup.lifecycle_walk): configure (the card opens, the encoders
are read, 0 V; the launch says what they read), then activate; when the set stops it
deactivates the driver first, which brakes the arm to rest, and then stops the nodes. A
transition the driver refuses (no card: its reason in its log) stops the set (exit 2).

--lockstep (sim only): the plant advances one sample per command and publishes /clock, the
other nodes run with use_sim_time:=true; the graph is deterministic and runs as fast as it
can. --duration S is set time: wall seconds in real time, simulated seconds in lock-step
(the plant stops at S and the set ends).

Before starting, the launch claims its domain (a lock per network namespace and domain) and
looks for nodes with its names in the graph (graphcheck); it refuses, naming the running
set, when either is taken: two sets on one domain would cross-talk. Every
node dies with the launch, SIGKILL of the launch included (processes: PR_SET_PDEATHSIG).

The set ends on Ctrl-C, SIGTERM, --duration, or when any node exits; then every node gets
SIGINT, SIGTERM after 5 s, SIGKILL after 3 more (processes.STOP_STAGES).

Before anything starts, the params file and every --set are checked against the nodes' own
parameter tables (rip_bringup.paramcheck: shape, unknown names with a suggestion, types,
ranges, the controller's gain conditions) and --duration is bounded; a bad one is one line,
exit code 2. Exit code 0 when
it was stopped and every node exited cleanly; a node that exited on its own with an error
or had to be killed is reported as an error (exit code 2).

--record [DIR] adds the MCAP recorder (rip_bag.recorder_node, `-o DIR` when given) to the
set; in lock-step the plant then waits for both the controller and the recorder before its
first sample (lockstep_subscribers: matched readers of joint_states), and the recorder
subscribes to joint_states only after every other loop topic has matched, so the bag has
every topic of the run from t = 0.

--live [--live-port N] [--live-params] [--live-bind ADDR] adds the Foxglove live view
(rip_live.live_node, node `live`; options in rip_bringup.live).
--experiment ident: the plant or the driver with rip_ident's experiment node in place of
reference and controller (it drives torque_cmd, ends with zero torque and the arm at rest,
then exits, which ends the set); with --record the bag is what `rip ident fit` reads.

A node set is a tuple of the registry's entries (rip_bringup.registry: name, module, its part
in the loop);
a new set is one more entry in NODE_SETS, a new node one more entry in the registry.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from rip_bag.msgdef import share_directories
from rip_bringup import compose
from rip_bringup.assignments import parse_assignments
from rip_bringup.compose import PROCESS as COMPOSE_PROCESS
from rip_bringup.errors import InputFileError, RipToolError, UsageError
from rip_bringup.graphcheck import DomainInUseError, DomainLock, GraphProbe
from rip_bringup.inputs import (MAX_SIM_DURATION_S, MAX_WALL_DURATION_S, check_duration,
                                number, writable_dir)
from rip_bringup.lifecycle_walk import LifecycleWalk
from rip_bringup.live import add_live_arguments, live_parameters
from rip_bringup.paramcheck import (CORE_CHECKS, check_loop_scheduling,
                                    check_parameter, load_params_file)
from rip_bringup.processes import POLL_S, ProcessSet
from rip_bringup.registry import (CONTROLLER, DRIVER, IDENT_EXPERIMENT, LIVE, PLANT, RECORDER,
                                  REFERENCE, NodeEntry)
from rip_core import kernel_cache, transport
from rip_core.scheduling import (CPU_LATENCY_ENV, LOOP_CPU_LATENCY_US, LOOP_CPUS_ENV,
                                 LOOP_PRIORITY, NO_LATENCY_REQUEST, PRIORITY_ENV,
                                 LoopScheduling, cpu_latency_refused, fifo_refused)
from rip_driver.backends import BACKENDS
from rip_msgs import names as rip_names


class NodeSetError(RipToolError):
    """A node of the set failed (exited with an error, or did not stop when asked)."""


@dataclass(frozen=True)
class NodeSet:
    nodes: tuple[NodeEntry, ...]   # rip_bringup.registry
    params_file: str             # default params file in rip_bringup/params
    lockstep: bool               # whether --lockstep is possible
    backend_node: str | None = None   # the node whose `backend` parameter --backend sets
    composable: bool = False     # whether --compose runs its nodes in one process
    managed: str | None = None   # the lifecycle node the launch walks to active (lifecycle_walk)


COMPOSE_MODULE = compose.__name__
PRECOMPILE_MODULE = 'rip_controller.precompile'

# --experiment NAME: these nodes replace everything but the set's first node (plant/driver).
EXPERIMENTS = {'ident': (IDENT_EXPERIMENT,)}


def lockstep_recording(nodes: tuple[NodeEntry, ...]) -> tuple[str, ...]:
    """
    Return the recorder's arguments in lock-step.

    It takes joint_states last, after the topics the set's other nodes publish have matched, so
    the plant's start gate (its joint_states readers) also waits for those
    (rip_bag.recorder, "Lock-step start").
    """
    required = [topic for spec in nodes for topic in spec.publishes]
    return ('--subscribe-last', rip_names.JOINT_STATES, '--require', *required)


NODE_SETS = {
    'sim': NodeSet((PLANT, REFERENCE, CONTROLLER), 'sim.yaml', lockstep=True, composable=True),
    'rig': NodeSet((DRIVER, REFERENCE, CONTROLLER), 'rig.yaml', lockstep=False,
                   backend_node=DRIVER.name, managed=DRIVER.name),
}


def params_dir() -> Path:
    """
    Return the directory of the parameter files.

    rip_bringup/params of the source tree, else share/rip_bringup/params of the first prefix
    that has it: AMENT_PREFIX_PATH (a sourced colcon install), then sys.prefix.
    """
    here = Path(__file__).resolve().parent.parent / 'params'
    if here.is_dir():
        return here
    installed = [share / 'rip_bringup' / 'params' for share in share_directories()]
    return next((p for p in installed if p.is_dir()), installed[-1])


def node_overrides(items: list[str] | None, names: list[str]) -> dict[str, dict[str, object]]:
    """--set NODE.PARAM=VALUE items -> {node: {param: value}}."""
    out: dict[str, dict[str, object]] = {n: {} for n in names}
    for key, value in parse_assignments(items).items():
        node, sep, param = key.partition('.')
        if not sep or not param:
            raise UsageError(f'--set expects NODE.PARAM=VALUE, got {key!r}')
        if node not in out:
            raise UsageError(f'--set: no node {node!r} in this set ({", ".join(names)})')
        out[node][param] = value
    return out


def ros_value(value: object) -> str:
    """Return a parsed --set value as the YAML text of `-p NAME:=VALUE`."""
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, (list, tuple)):
        if any(isinstance(v, float) for v in value):   # one element type: doubles
            value = [float(v) if isinstance(v, int) and not isinstance(v, bool) else v
                     for v in value]
        return '[' + ', '.join(ros_value(v) for v in value) + ']'
    return repr(value) if isinstance(value, float) else str(value)


def compose_command(specs: tuple[NodeEntry, ...], params_file: Path,
                    parameters: dict[str, dict[str, object]], scratch: Path) -> list[str]:
    """
    Return the one process of --compose: the nodes' modules and their params files.

    Each node's -p parameters go into a params file section of its own (in `scratch`).
    """
    import yaml
    argv = [sys.executable, '-m', COMPOSE_MODULE, *(spec.module for spec in specs),
            '--ros-args', '--params-file', str(params_file)]
    overrides = {f'{rip_names.NAMESPACE}/{spec.name}': {'ros__parameters': parameters[spec.name]}
                 for spec in specs if parameters[spec.name]}
    if overrides:
        path = scratch / 'overrides.yaml'
        path.write_text(yaml.safe_dump(overrides))
        argv += ['--params-file', str(path)]
    return argv


def node_command(spec: NodeEntry, params_file: Path, parameters: dict[str, object],
                 node_args: tuple[str, ...] = ()) -> list[str]:
    argv = [sys.executable, '-m', spec.module, *node_args, '--ros-args', '--params-file',
            str(params_file)]
    for name, value in parameters.items():
        argv += ['-p', f'{name}:={ros_value(value)}']
    return argv


def plan(args, loop_parameters: dict[str, object] | None = None) -> tuple[
        tuple[NodeEntry, ...], Path, dict[str, dict[str, object]], dict[str, tuple[str, ...]]]:
    """
    Plan the set for the parsed arguments.

    Returns the nodes, the params file, each node's -p parameters and its own command-line
    arguments. `loop_parameters` go to every node of the loop (before the --set values).
    """
    node_set = NODE_SETS[args.set]
    base = node_set.nodes
    if getattr(args, 'experiment', None):
        base = base[:1] + EXPERIMENTS[args.experiment]
    nodes = base + ((RECORDER,) if args.record is not None else ())
    live = getattr(args, 'live', False)
    nodes += (LIVE,) if live else ()
    node_args = {RECORDER.name: ('-o', args.record)} if args.record else {}
    if args.record is not None and args.lockstep:
        node_args[RECORDER.name] = node_args.get(RECORDER.name, ()) + lockstep_recording(nodes)
    if args.backend and node_set.backend_node is None:
        raise UsageError(f'--backend selects the DAQ backend of the rig set; the {args.set} '
                         'set has no DAQ')
    if args.lockstep and not node_set.lockstep:
        raise UsageError(f'--lockstep needs the simulated plant; the {args.set} set has none')
    if getattr(args, 'compose', False) and not node_set.composable:
        raise UsageError(f'--compose composes the sim set; the {args.set} set runs as processes')
    if getattr(args, 'compose', False) and getattr(args, 'experiment', None):
        raise UsageError('--compose composes the sim set\'s own nodes; an --experiment runs '
                         'as processes')
    check_duration(args.duration, MAX_SIM_DURATION_S if args.lockstep else MAX_WALL_DURATION_S)
    params_file = Path(args.params) if args.params else params_dir() / node_set.params_file
    if not params_file.is_file():
        raise InputFileError(f'params file {params_file} not found')
    if args.record:
        writable_dir(str(Path(args.record).parent), '--record')
    for spec in nodes:
        if importlib.util.find_spec(spec.module) is None:
            raise UsageError(f'{spec.name} needs {spec.module}, which is not installed')
    names = [s.name for s in nodes]
    parameters: dict[str, dict[str, object]] = {
        spec.name: dict(loop_parameters or {}) if spec.loop else {} for spec in nodes}
    if args.lockstep:
        for spec in nodes:
            if spec.clock_source:
                parameters[spec.name].update(
                    lockstep=True, lockstep_subscribers=1 + (args.record is not None),
                    **({'stop_time': args.duration} if args.duration else {}))
            elif spec is not LIVE:   # the live view keeps the stamps; no /clock for it
                parameters[spec.name]['use_sim_time'] = True
    if args.backend:
        parameters[node_set.backend_node]['backend'] = args.backend
    if node_set.managed in parameters:   # walked through its lifecycle here (_run_set)
        parameters[node_set.managed]['autostart'] = False
    from_file = load_params_file(params_file, names)   # shape, names, types, ranges
    for node, values in node_overrides(args.assignments, names).items():
        for k, v in values.items():   # checked; passed on as typed (the nodes widen ints)
            check_parameter(node, k, v, f'--set {node}.{k}')
        parameters[node].update(values)
    if hasattr(args, 'live'):
        live_values = live_parameters(args, parameters.get(LIVE.name))
        if live_values is not None:
            parameters[LIVE.name].update(live_values)
    for node, check in CORE_CHECKS.items():
        if node in names:
            check({**from_file.get(node, {}), **parameters[node]}, f'{params_file} with --set')
    for spec in nodes:
        if spec.loop:
            check_loop_scheduling({**from_file.get(spec.name, {}), **parameters[spec.name]},
                                  f'{spec.name} in {params_file} with --set')
    return nodes, params_file, parameters, node_args


def add_parser(subparsers) -> None:
    p = subparsers.add_parser('launch', help='start a node set (plant or driver, reference, '
                              'controller) as separate processes',
                              description=__doc__,
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('set', choices=sorted(NODE_SETS), help='node set')
    p.add_argument('--params', metavar='FILE', help='ros__parameters YAML for all nodes '
                   '(default: the set\'s file in rip_bringup/params)')
    p.add_argument('--duration', type=number(what='a duration in s'), metavar='S',
                   help='stop after S seconds (wall time; simulated time with --lockstep)')
    p.add_argument('--lockstep', action='store_true', help='deterministic simulated time, '
                   'faster than real time (sim only)')
    p.add_argument('--record', nargs='?', const='', metavar='DIR',
                   help='also record the graph into an MCAP bag (in DIR, else the recorder\'s '
                        'default place)')
    p.add_argument('--backend', choices=BACKENDS, help='rig set: the DAQ backend '
                   '(nidaqmx = the NI card, sim = the plant model behind the same driver)')
    p.add_argument('--experiment', choices=sorted(EXPERIMENTS), help='run an experiment '
                   'node in place of reference and controller (ident: rig identification)')
    p.add_argument('--compose', action='store_true', help='sim set: plant, reference and '
                   'controller in one process with one executor (still separate nodes and '
                   'topics; the recorder and the live view stay processes of their own)')
    p.add_argument('--set', dest='assignments', action='append', metavar='NODE.PARAM=VALUE',
                   help='parameter override, e.g. --set controller.k3=20 (repeatable)')
    add_live_arguments(p)
    p.set_defaults(run=run)


def say(text: str) -> None:
    print(f'[launch] {text}', flush=True)


def loop_scheduling(env: dict, lockstep: bool) -> tuple[str, dict[str, object]]:
    """
    Return what the loop runs with, in words, and the LoopScheduling parameters to pass on.

    Lock-step drops the RIP_* overrides from `env` and passes the default scheduler; in real
    time each loop node applies its own parameters, and what the system does not permit
    (tried here first) is passed as not asked for, so that it is said once here and not by
    each node; a user's override is kept.
    """
    if lockstep:
        dropped = [f'{k}={env.pop(k)}' for k in (PRIORITY_ENV, LOOP_CPUS_ENV, CPU_LATENCY_ENV)
                   if k in env]
        return ('lock-step: the default scheduler' + (f' ({", ".join(dropped)} not passed '
                                                      'on: lock-step has no deadline)'
                                                      if dropped else ''),
                LoopScheduling.default_scheduler().as_parameters())
    passed: dict[str, object] = {}
    if env.get(PRIORITY_ENV, '').strip():
        priority = f'the loop\'s processes at {PRIORITY_ENV}={env[PRIORITY_ENV].strip()} (as set)'
    else:
        refused = fifo_refused(LOOP_PRIORITY)
        if refused is None:
            priority = (f'the loop\'s processes under SCHED_FIFO at priority {LOOP_PRIORITY} on '
                        'the last CPU, each a step below the one it answers as processes '
                        '(their realtime_priority and cpus parameters)')
        else:
            passed.update(realtime_priority=0)
            priority = (f'the loop runs with the default scheduler: SCHED_FIFO not permitted '
                        f'({refused}; needs CAP_SYS_NICE or an RLIMIT_RTPRIO)')
    if env.get(CPU_LATENCY_ENV, '').strip():
        latency = f'CPU wake-up latency {CPU_LATENCY_ENV}={env[CPU_LATENCY_ENV].strip()} (as set)'
    else:
        refused = cpu_latency_refused()
        if refused is None:
            latency = (f'idle CPUs poll instead of halting while the loop runs (cpu_latency_us '
                       f'{LOOP_CPU_LATENCY_US}; -1: let them halt)')
        else:
            passed.update(cpu_latency_us=NO_LATENCY_REQUEST)
            latency = f'idle CPUs may halt: no CPU latency request permitted ({refused})'
    return f'{priority}; {latency}', passed


def run(args) -> int:
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    env = dict(os.environ)
    scheduling, loop_parameters = loop_scheduling(env, args.lockstep)
    domain = env.get('ROS_DOMAIN_ID', '0')
    node_set = NODE_SETS[args.set]
    full_names = [f'{rip_names.NAMESPACE}/{spec.name}' for spec in node_set.nodes
                  + ((RECORDER,) if args.record is not None else ())]
    advice = ('a second set would cross-talk with it; stop it, or start this one with another '
              'ROS_DOMAIN_ID')
    try:   # first, so that a second launch is refused at once, before the slower checks
        lock = DomainLock(domain, f'`rip launch {args.set}` (pid {os.getpid()}, nodes '
                                  f'{", ".join(full_names)})')
    except DomainInUseError as exc:
        raise NodeSetError(f'ROS_DOMAIN_ID={domain} is in use by {exc}: {advice}') from None
    try:
        # bad input: nothing joins DDS
        nodes, params_file, parameters, node_args = plan(args, loop_parameters)
        if kernel_cache.needs_filling():   # an edited kernel: compile now, not in the nodes
            if subprocess.run([sys.executable, '-m', PRECOMPILE_MODULE], env=env).returncode:
                say(f'python -m {PRECOMPILE_MODULE} failed: the nodes compile the kernels '
                    'themselves as they start')
        probe = GraphProbe()
        try:
            taken = probe.taken(full_names)
        finally:
            probe.close()
        if taken:
            raise NodeSetError(f'{", ".join(taken)} already running on ROS_DOMAIN_ID={domain} '
                               f'(discovery {transport.describe(env)}): {advice}')
        return _run_set(args, nodes, params_file, parameters, node_args, env, scheduling)
    finally:
        lock.release()


def _run_set(args, nodes, params_file, parameters, node_args, env, scheduling) -> int:
    env['PYTHONUNBUFFERED'] = '1'
    interrupts: list[int] = []

    def on_signal(signum, frame):
        interrupts.append(signum)

    previous = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    children = ProcessSet(env)
    walk = None
    composed = NODE_SETS[args.set].nodes if getattr(args, 'compose', False) else ()
    scratch = tempfile.TemporaryDirectory(prefix='rip-compose-') if composed else None
    try:
        if composed:
            child = children.start(COMPOSE_PROCESS, compose_command(
                composed, params_file, parameters, Path(scratch.name)))
            say(f'started {", ".join(spec.name for spec in composed)} in one process (pid '
                f'{child.proc.pid}): python -m {COMPOSE_MODULE}')
        for spec in nodes:
            if spec in composed:
                continue
            child = children.start(spec.name, node_command(spec, params_file,
                                                           parameters[spec.name],
                                                           node_args.get(spec.name, ())))
            say(f'started {spec.name} (pid {child.proc.pid}): python -m {spec.module}')
        say(f'{args.set} set, {"lock-step" if args.lockstep else "real time"}, params '
            f'{params_file}, ROS_DOMAIN_ID={env.get("ROS_DOMAIN_ID", "0")}, discovery '
            f'{transport.describe(env)}; {scheduling}')
        managed = NODE_SETS[args.set].managed
        if managed is not None and any(spec.name == managed for spec in nodes):
            walk = LifecycleWalk(managed, say)
            walk.start()
        wall_limit = (time.monotonic() + args.duration
                      if args.duration and not args.lockstep else None)
        exited = None
        while not interrupts and exited is None and (walk is None or walk.failure is None):
            if wall_limit is not None and time.monotonic() >= wall_limit:
                say(f'duration of {args.duration:g} s reached')
                break
            exited = children.first_exited()
            time.sleep(POLL_S)
        if interrupts:
            say(f'{signal.Signals(interrupts[0]).name} received: stopping the set')
        elif exited is not None:
            say(f'{exited.name} exited with code {exited.proc.returncode}: stopping the set')
        elif walk is not None and walk.failure is not None:
            say(f'{walk.failure}: stopping the set')
    finally:
        if walk is not None:   # the arm braked to rest before the nodes stop
            walk.stop(deactivate=walk.failure is None and any(
                c.name == managed and c.running() for c in children.children))
        killed = children.stop(interrupts)
        for s, handler in previous.items():
            signal.signal(s, handler)
        if scratch is not None:
            scratch.cleanup()
    # A node still starting up when asked to stop dies of the signal itself: stopped, too.
    by_signal = {-signal.SIGINT, -signal.SIGTERM}
    failed = [c for c in children.children if c not in killed and c.proc.returncode != 0
              and not (c.proc.returncode in by_signal and c.last_signal is not None)]
    if killed:
        raise NodeSetError('did not stop on SIGINT/SIGTERM and had to be killed: '
                           + ', '.join(c.name for c in killed))
    if walk is not None and walk.failure is not None:
        raise NodeSetError(walk.failure)
    if failed:
        raise NodeSetError(', '.join(f'{c.name} exited with code {c.proc.returncode}'
                                     for c in failed))
    say('all nodes stopped cleanly')
    return 0
