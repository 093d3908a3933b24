# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
SIGKILL one node of a lock-step recording, N times: does any other node die with it?

    python benchmarks/kill_teardown.py [--runs N] [--victim plant] [--keep DIR]

Each run is `rip launch sim --lockstep --duration 600 --record BAG`; once the controller has
left IDLE and a second has passed, the victim's process group gets SIGKILL (an
out-of-memory kill or a crash). The launch must stop the others and end naming the victim
alone (`rip launch: error: VICTIM exited with code -9`). A run counts as a casualty when
any other node ended with a signal (the launch names it too, e.g. `controller exited with
code -11`); its lines with `exited with code` are printed, and with PYTHONFAULTHANDLER=1 in the
environment the dead node's Python stack.
Per run: the launch's exit code, the seconds from the kill to the launch's end, and the
other nodes' exit codes. Last line: JSON with the counts. Use a domain of its own
(ROS_DOMAIN_ID) and, where possible, a private network namespace, as scripts/test does.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

from rip_msgs import names

RIP = [sys.executable, '-m', 'rip_bringup.cli']
SET = ('plant', 'reference', 'controller', 'recorder')
START_TIMEOUT_S = 180.0
STOP_TIMEOUT_S = 60.0


class Output:
    """The launch's stdout and stderr, read on threads, as text so far."""

    def __init__(self, proc: subprocess.Popen) -> None:
        self.parts = {'out': [], 'err': []}
        for key, stream in (('out', proc.stdout), ('err', proc.stderr)):
            threading.Thread(target=self._read, args=(key, stream), daemon=True).start()

    def _read(self, key: str, stream) -> None:
        for line in stream:
            self.parts[key].append(line)

    def text(self) -> str:
        return ''.join(self.parts['out']) + ''.join(self.parts['err'])


def wait_for(condition, timeout: float) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if condition():
            return True
        time.sleep(0.05)
    return False


def one_run(victim: str, bag: Path) -> dict:
    """Launch, kill `victim`, and say how the launch ended."""
    proc = subprocess.Popen([*RIP, 'launch', 'sim', '--lockstep', '--duration', '600',
                             '--record', str(bag)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    out = Output(proc)
    pids = {}
    try:
        def started():
            pids.update({m.group(1): int(m.group(2)) for m in re.finditer(
                r'\[launch\] started (\w+) \(pid (\d+)\)', out.text())})
            return len(pids) == len(SET)
        if not (wait_for(started, START_TIMEOUT_S)
                and wait_for(lambda: 'SWING_UP' in out.text(), START_TIMEOUT_S)):
            return {'result': 'did not start', 'tail': out.text()[-2000:]}
        time.sleep(1.0)
        killed_at = time.monotonic()
        os.killpg(pids[victim], signal.SIGKILL)
        code = proc.wait(STOP_TIMEOUT_S)
        took = time.monotonic() - killed_at
    except subprocess.TimeoutExpired:
        return {'result': 'launch did not end', 'tail': out.text()[-2000:]}
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
        for pid in pids.values():
            try:
                os.killpg(pid, signal.SIGKILL)
            except (ProcessLookupError, PermissionError):
                pass
    time.sleep(0.2)                         # the readers reach the end of the pipes
    text = out.text()
    codes = {m.group(1): int(m.group(2))
             for m in re.finditer(r'(\w+) exited with code (-?\d+)', text)}
    others = {n: c for n, c in codes.items() if n != victim and n in SET}
    casualty = any(c < 0 for c in others.values())
    lines = [line for line in text.splitlines() if 'exited with code' in line]
    if 'Fatal Python error' in text:        # faulthandler's report (PYTHONFAULTHANDLER=1)
        lines += text[text.index('Fatal Python error'):].splitlines()[:40]
    return {'result': 'casualty' if casualty else 'contained', 'launch_code': code,
            'stop_s': round(took, 2), 'others': others, 'lines': lines if casualty else []}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0].strip())
    parser.add_argument('--runs', type=int, default=20)
    parser.add_argument('--victim', choices=SET, default='plant')
    parser.add_argument('--keep', type=Path, help='keep the bags in this directory')
    args = parser.parse_args()
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    print(f'{args.runs} runs, SIGKILL of the {args.victim} ({names.NAMESPACE}), '
          f'ROS_DOMAIN_ID={os.environ.get("ROS_DOMAIN_ID", "0")}, load average '
          f'{os.getloadavg()[0]:.2f} at start', flush=True)
    counts = {'contained': 0, 'casualty': 0, 'did not start': 0, 'launch did not end': 0}
    with tempfile.TemporaryDirectory() as scratch:
        where = args.keep or Path(scratch)
        for k in range(args.runs):
            got = one_run(args.victim, where / f'run{k:03d}')
            counts[got['result']] += 1
            print(f'run {k + 1:3d}: {got["result"]:>10}  launch code {got.get("launch_code")}  '
                  f'stopped {got.get("stop_s")} s after the kill  others {got.get("others")}  '
                  f'load {os.getloadavg()[0]:.2f}', flush=True)
            for line in got.get('lines', []):
                print(f'          {line}')
            if 'tail' in got:
                print(got['tail'])
    print(json.dumps({'runs': args.runs, 'victim': args.victim, **counts,
                      'load_end': round(os.getloadavg()[0], 2)}))


if __name__ == '__main__':
    main()
