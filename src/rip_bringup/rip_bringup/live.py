# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The --live options of `rip launch` and `rip bag play`.

The Foxglove live view as one more node (rip_live.live_node, node `live`, its own process).

  --live               add the live view (ws://127.0.0.1:8765, read-only)
  --live-port N        its WebSocket port (0 = any free one; the node logs the one it took)
  --live-params        let the view's parameter panel set controller and reference parameters
                       (`rip launch` only: a replay has nothing to tune)
  --live-bind ADDR     listen on ADDR instead of loopback: reachable from other machines,
                       logged as a warning. Without it a non-loopback address (e.g. from
                       --set live.address=...) is refused with one line.
  --live-params-remote with --live-params and a non-loopback --live-bind: accept that anyone
                       who reaches the port may tune (without it that is refused, with the
                       safe way: a view on loopback and `ssh -L 8765:127.0.0.1:8765`)
No rclpy here.
"""

from __future__ import annotations

import os
import sys
import time
from contextlib import contextmanager

from rip_bringup.errors import RipToolError, UsageError
from rip_bringup.registry import LIVE

START_S = 3.0   # `rip bag play --live`: time the view gets to start and subscribe before playing


def add_live_arguments(parser) -> None:
    parser.add_argument('--live', action='store_true', help='also serve the Foxglove live view '
                        '(3D scene, plots, mode) on ws://127.0.0.1:8765')
    parser.add_argument('--live-port', type=int, metavar='N',
                        help='WebSocket port of the live view (default 8765; 0 = any free port)')
    parser.add_argument('--live-params', action='store_true',
                        help='live view: allow setting controller/reference parameters from '
                             'Foxglove\'s parameter panel (off: read-only)')
    parser.add_argument('--live-bind', metavar='ADDR',
                        help='live view: listen on ADDR instead of 127.0.0.1 (reachable from '
                             'other machines; logged as a warning)')
    parser.add_argument('--live-params-remote', action='store_true',
                        help='live view: permit --live-params on a non-loopback --live-bind '
                             '(anyone who reaches the port may tune; each change is logged '
                             'with its client). Safer: keep the view on loopback and forward '
                             'the port, ssh -L 8765:127.0.0.1:8765 user@rig-pc')


def live_parameters(args, overrides: dict[str, object] | None = None) -> dict[str, object] | None:
    """
    Return the live node's -p parameters for the parsed --live options (None without --live).

    `overrides` are its --set live.NAME values, checked by the same loopback rule.
    """
    from rip_live.bind import check_bind
    from rip_live.errors import BindRefused
    given = [f'--{n}' for n, v in (('live-port', args.live_port), ('live-bind', args.live_bind))
             if v is not None] + (['--live-params'] if args.live_params else []) + (
        ['--live-params-remote'] if args.live_params_remote else [])
    if not args.live:
        if given:
            raise UsageError(f'{given[0]} needs --live')
        return None
    if args.live_params_remote and not args.live_params:
        raise UsageError('--live-params-remote needs --live-params')
    if args.live_port is not None and not 0 <= args.live_port <= 65535:
        raise UsageError(f'--live-port must be 0..65535, got {args.live_port}')
    out: dict[str, object] = {}
    if args.live_port is not None:
        out['port'] = args.live_port
    if args.live_params:
        out['params'] = True
    if args.live_params_remote:
        out['params_remote'] = True
    if args.live_bind is not None:
        out.update(address=args.live_bind, allow_remote=True)
    out.update(overrides or {})
    try:
        check_bind(str(out.get('address', '127.0.0.1')), bool(out.get('allow_remote', False)),
                   bool(out.get('params', False)), bool(out.get('params_remote', False)),
                   int(out.get('port', 0)))
    except BindRefused as exc:
        raise UsageError(str(exc)) from None
    return out


def _ros_value(value: object) -> str:
    return ('true' if value else 'false') if isinstance(value, bool) else str(value)


@contextmanager
def live_view(args):
    """
    Run the live view for `rip bag play BAG --live`.

    The live node as a child process (its log prefixed [live]) for the duration of the block,
    started START_S before it; stopped like a launched node set (SIGINT, SIGTERM, SIGKILL).
    """
    if args.live and args.live_params:
        raise UsageError('--live-params: a replay has no controller or reference to tune '
                         '(the view of a bag is read-only; drop --live-params)')
    parameters = live_parameters(args)
    if parameters is None:
        yield
        return
    from rip_bringup.processes import ProcessSet
    env = dict(os.environ, PYTHONUNBUFFERED='1')
    env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    children = ProcessSet(env)
    argv = [sys.executable, '-m', LIVE.module, '--ros-args']
    for name, value in parameters.items():
        argv += ['-p', f'{name}:={_ros_value(value)}']
    child = children.start(LIVE.name, argv)
    try:
        time.sleep(START_S)
        if not child.running():
            raise RipToolError(f'the live view exited with code {child.proc.returncode}')
        yield
    finally:
        children.stop([])
