# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""Run a benchmark or a study and keep its JSON line with how, when and where it ran.

    python benchmarks/record.py docs/results/<date>/NAME -- COMMAND [ARG ...]

COMMAND is any benchmark or study that prints JSON as its last line of output (a benchmark
of benchmarks/, `rip scenario sweep ... --json`, `rip ident compare ... --json`). Its output
goes to the terminal as it comes; its last line is written to NAME.json as the object
`figures` beside `run`: the command, the date (UTC), the commit (`git describe --always
--dirty`), the machine (CPU model, CPUs, OPENBLAS_CORETYPE, Python), the 1-minute load
average before and after, the wall time and the exit code. benchmarks/results_page.py
renders both. A command that cannot start or ends without a JSON object as its last line
writes nothing and exits 2; otherwise
the exit code is the command's, and the last line says what was written, as JSON.
"""

from __future__ import annotations

import json
import os
import platform
import shlex
import subprocess
import sys
import time
from datetime import datetime, timezone
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def cpu_model() -> str:
    """The CPU's model name from /proc/cpuinfo, else the platform's word for it."""
    try:
        for line in Path('/proc/cpuinfo').read_text().splitlines():
            if line.startswith('model name'):
                return line.split(':', 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def commit() -> str:
    try:
        return subprocess.run(['git', 'describe', '--always', '--dirty'], cwd=ROOT,
                              capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return 'unknown'


def main(argv: list[str]) -> int:
    if len(argv) < 3 or argv[1] != '--':
        print(__doc__.split('\n\n')[1], file=sys.stderr)
        return 2
    target, command = Path(argv[0]), argv[2:]
    target.parent.mkdir(parents=True, exist_ok=True)
    run = {'command': shlex.join(command),
           'date': datetime.now(timezone.utc).strftime('%Y-%m-%d %H:%M UTC'),
           'commit': commit(),
           'machine': f'{cpu_model()}, {os.cpu_count()} CPUs, OPENBLAS_CORETYPE='
                      f'{os.environ.get("OPENBLAS_CORETYPE", "unset")}, Python '
                      f'{platform.python_version()}',
           'load_start': round(os.getloadavg()[0], 2)}
    started = time.monotonic()
    last = ''
    try:
        child = subprocess.Popen(command, stdout=subprocess.PIPE, text=True)
    except OSError as exc:
        print(f'record: cannot run {command[0]}: {exc.strerror or exc}', file=sys.stderr)
        return 2
    with child:
        for line in child.stdout:
            sys.stdout.write(line)
            if line.strip():
                last = line.strip()
    run.update(load_end=round(os.getloadavg()[0], 2),
               wall_s=round(time.monotonic() - started, 1), exit_code=child.returncode)
    try:
        figures = json.loads(last)
    except ValueError:
        figures = None
    if not isinstance(figures, dict):
        print(f'record: {command[0]} printed no JSON line last; nothing written',
              file=sys.stderr)
        return 2
    written = target.parent / f'{target.name}.json'
    written.write_text(json.dumps({'run': run, 'figures': figures}) + '\n')
    print(json.dumps({'benchmark': 'record', 'written': str(written), **run}))
    return child.returncode


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
