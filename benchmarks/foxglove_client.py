# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The live view through Foxglove's own client library: decoding, schemas, parameter pushes.

    python benchmarks/foxglove_client.py [--duration 30] [--changes 5] [--domain N]

Needs Node.js (18 or later) and npm: the client is `FoxgloveClient` of @foxglove/ws-protocol
(benchmarks/foxglove_client/, versions pinned in its package-lock.json, installed there with
`npm ci` on the first run). Starts `rip launch sim --live --live-port 0 --live-params` and
the client (check.mjs) on the port the view took, with the subprotocol the view's server
speaks (foxglove.sdk.v1). The client subscribes to every channel and to the parameter
updates of controller.k3 and reference.amplitude, parses every JSON message and checks it
against its channel's JSON Schema. Meanwhile this script changes controller.k3 --changes
times from ROS (a node of its own calling the controller's set_parameters service, one a
second, as `rip param set` or `ros2 param set` do) and measures the time from each request
to the client's parameterValues carrying the value (one wall clock: both on this
machine). Then once more with the older subprotocol name alone (foxglove.websocket.v1, the
library's default), which the server refuses.
Floors: JSON messages checked, some of them with a null (the diagnostics before the catch),
0 decode errors, 0 schema mismatches, every ROS-side change pushed within 1 s, the old
subprotocol refused. The last line is JSON.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from rip_live.live_node import SERVING
from rip_msgs import names

RIP = [sys.executable, '-m', 'rip_bringup.cli']
CLIENT = Path(__file__).resolve().parent / 'foxglove_client'
PUSH_FLOOR_S = 1.0
START_TIMEOUT_S = 60.0
K3_VALUES = (20.0, 22.0, 24.0, 26.0, 28.0, 30.0, 32.0, 34.0)


def client_ready() -> str:
    """Install the pinned client where missing; return the node executable."""
    node, npm = shutil.which('node'), shutil.which('npm')
    if node is None or npm is None:
        raise SystemExit('foxglove_client: needs Node.js and npm on PATH (the client is '
                         'the JavaScript library @foxglove/ws-protocol)')
    if not (CLIENT / 'node_modules' / '@foxglove' / 'ws-protocol').is_dir():
        subprocess.run([npm, 'ci', '--no-audit', '--no-fund'], cwd=CLIENT, check=True,
                       stdout=subprocess.DEVNULL)
    return node


def wait_for_port(log: Path, launch: subprocess.Popen) -> int:
    deadline = time.monotonic() + START_TIMEOUT_S
    while time.monotonic() < deadline and launch.poll() is None:
        found = SERVING.search(log.read_text())
        if found:
            return int(found.group('port'))
        time.sleep(0.2)
    raise SystemExit(f'foxglove_client: the live view did not start:\n{log.read_text()[-2000:]}')


def events(text: str) -> list[dict]:
    return [json.loads(line) for line in text.splitlines() if line.startswith('{')]


class RosSide:
    """A ROS node of this process that sets controller.k3 through the controller's service."""

    def __init__(self) -> None:
        import rclpy
        from rclpy.parameter_client import AsyncParameterClient
        from rip_core import transport
        transport.init()
        self.rclpy = rclpy
        self.node = rclpy.create_node('foxglove_client_benchmark')
        self.client = AsyncParameterClient(self.node, f'{names.NAMESPACE}/{names.CONTROLLER_NODE}')
        if not self.client.wait_for_services(START_TIMEOUT_S):
            raise SystemExit('foxglove_client: the controller\'s parameter services did not '
                             'answer')

    def set_k3(self, value: float) -> float:
        """Set k3; return the wall time the request left [s]."""
        from rclpy.parameter import Parameter
        sent = time.time()
        future = self.client.set_parameters([Parameter('k3', value=value)])
        self.rclpy.spin_until_future_complete(self.node, future, timeout_sec=10.0)
        if not future.done() or not future.result().results[0].successful:
            raise SystemExit(f'foxglove_client: k3 = {value} was not set')
        return sent

    def close(self) -> None:
        self.node.destroy_node()
        self.rclpy.try_shutdown()


def run_client(node: str, port: int, seconds: float, subprotocol: str,
               changes: int, ros: RosSide | None) -> tuple[list[dict], list[tuple[float, float]]]:
    """The client's events, and (request time, value) of each change made from ROS."""
    client = subprocess.Popen([node, 'check.mjs', str(port), str(seconds), subprotocol],
                              cwd=CLIENT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                              text=True)
    made = []
    time.sleep(3.0)   # connected and subscribed
    for value in K3_VALUES[:changes]:
        made.append((ros.set_k3(value), value))
        time.sleep(1.0)
    out, _ = client.communicate(timeout=seconds + 30)
    got = events(out)
    if client.returncode != 0 or not any(e['event'] == 'summary' for e in got):
        raise SystemExit(f'foxglove_client: the client failed (exit {client.returncode}):\n'
                         f'{out[-2000:]}')
    return got, made


def push_delays(got: list[dict], made: list[tuple[float, float]]) -> list[float | None]:
    """Per change: seconds from the set to the first push carrying the value (None: never)."""
    pushes = [(e['t'], e['values'].get('controller.k3')) for e in got
              if e['event'] == 'parameterValues' and e.get('id') is None]
    return [next((round(t - set_at, 4) for t, v in pushes if v == value and t >= set_at - 0.05),
                 None) for set_at, value in made]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--duration', type=float, default=30.0,
                        help='seconds the client stays connected')
    parser.add_argument('--changes', type=int, default=5, choices=range(1, len(K3_VALUES) + 1),
                        help='changes of controller.k3 made from ROS')
    parser.add_argument('--domain', type=int, help='ROS_DOMAIN_ID (default: the '
                        'environment\'s, else one of 40-89)')
    args = parser.parse_args()
    node = client_ready()
    load_start = os.getloadavg()[0]
    domain = (args.domain if args.domain is not None
              else int(os.environ.get('ROS_DOMAIN_ID') or 40 + os.getpid() % 50))
    os.environ['ROS_DOMAIN_ID'] = str(domain)   # the launch's and this process's node's
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    env = dict(os.environ)
    with tempfile.TemporaryDirectory(prefix='foxglove_client_') as scratch:
        log = Path(scratch) / 'launch.log'
        with open(log, 'w') as out:
            launch = subprocess.Popen(
                [*RIP, 'launch', 'sim', '--live', '--live-port', '0', '--live-params',
                 '--duration', str(args.duration + 40)], env=env, stdout=out,
                stderr=subprocess.STDOUT, start_new_session=True)
        try:
            port = wait_for_port(log, launch)
            ros = RosSide()
            try:
                got, made = run_client(node, port, args.duration, 'foxglove.sdk.v1',
                                       args.changes, ros)
            finally:
                ros.close()
            old, _ = run_client(node, port, 5.0, 'foxglove.websocket.v1', 0, None)
        finally:
            if launch.poll() is None:
                launch.send_signal(2)
                launch.wait(30)
    summary = next((e for e in got if e['event'] == 'summary'), {})
    delays = push_delays(got, made)
    old_connected = any(e['event'] == 'serverInfo' for e in old)
    old_refused = not old_connected and any(e['event'] in ('error', 'close') for e in old)
    figures = {
        'benchmark': 'foxglove_client', 'duration_s': args.duration, 'domain': domain,
        'load': [round(load_start, 2), round(os.getloadavg()[0], 2)],
        'client': '@foxglove/ws-protocol FoxgloveClient (package-lock.json)',
        'server_info': next((e for e in got if e['event'] == 'serverInfo'), None),
        'messages': summary.get('messages'), 'decode_errors': summary.get('decode_errors'),
        'schema_mismatches': summary.get('schema_mismatches'),
        'mismatch_examples': summary.get('mismatch_examples'),
        'push_delays_s': delays, 'old_subprotocol_refused': old_refused,
        'old_subprotocol_events': [{k: v for k, v in e.items() if k != 't'} for e in old
                                   if e['event'] != 'summary'],
    }
    figures.update(json_messages=summary.get('json_messages'),
                   with_null=summary.get('with_null'))
    figures['floor_met'] = (
        bool(summary.get('json_messages')) and bool(summary.get('with_null'))
        and summary.get('decode_errors') == 0 and summary.get('schema_mismatches') == 0
        and all(d is not None and d <= PUSH_FLOOR_S for d in delays) and old_refused)
    print(f'{sum((summary.get("messages") or {}).values())} messages, '
          f'{summary.get("decode_errors")} decode errors, {summary.get("schema_mismatches")} '
          f'schema mismatches; pushes after {delays} s; foxglove.websocket.v1 '
          f'{"refused" if old_refused else "NOT refused"}')
    print(json.dumps(figures))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
