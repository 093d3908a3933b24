# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Command-line numbers and output paths, checked before a command starts anything.

Numbers (argparse `type=` functions, so a bad one is the parser's one-line error, exit 2):
finite, and within the bounds the option needs - durations positive and at most a bound
that keeps the run's memory and time sane (MAX_SIM_DURATION_S of simulated time: the
headless loop stores every 1 kHz sample; MAX_WALL_DURATION_S of wall time).

Output paths: a directory option (--plot, --csv) must be a directory we can create files in
(created when missing); a file option (--out) must name a file in an existing, writable
directory. Checked by creating and removing a probe file, which also catches read-only
file systems and a full disk, for root too (permission bits do not stop root).
"""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path

from rip_bringup.errors import UsageError

MAX_SIM_DURATION_S = 3600.0      # one hour of simulated time (~0.5 GB of 1 kHz series)
MAX_WALL_DURATION_S = 7 * 86400.0


def number(low: float | None = None, high: float | None = None, low_open: bool = False,
           what: str = 'a number'):
    """Return an argparse type: a finite float in [low, high] ((low, high] with low_open)."""
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f'expected {what}, got {text!r}') from None
        if not math.isfinite(value):
            raise argparse.ArgumentTypeError(f'expected a finite number, got {text}')
        if low is not None and (value < low or (low_open and value == low)):
            raise argparse.ArgumentTypeError(
                f'must be {">" if low_open else ">="} {low:g}, got {text}')
        if high is not None and value > high:
            raise argparse.ArgumentTypeError(f'must be <= {high:g}, got {text}')
        return value
    parse.__name__ = what   # argparse names the type in its messages
    return parse


sim_duration = number(0.0, MAX_SIM_DURATION_S, low_open=True, what='a duration in s')
wall_duration = number(0.0, MAX_WALL_DURATION_S, low_open=True, what='a duration in s')
timeout = number(0.0, 3600.0, low_open=True, what='a timeout in s')
non_negative_time = number(0.0, MAX_WALL_DURATION_S, what='a time in s')


def check_duration(value: float | None, bound: float, option: str = '--duration') -> None:
    """Raise UsageError unless value is None or finite in (0, bound]."""
    if value is not None and not (math.isfinite(value) and 0.0 < value <= bound):
        raise UsageError(f'{option} must be > 0 s and at most {bound:g} s, got {value:g}')


def _probe(directory: Path, option: str, path) -> None:
    import tempfile   # a run's import, not the parser's (rip_bringup.cli: start-up)
    try:
        with tempfile.TemporaryFile(dir=directory):
            pass
    except OSError as exc:
        raise UsageError(f'{option} {path}: cannot write there ({exc.strerror})') from None


def writable_dir(path: str, option: str) -> Path:
    """
    Return the directory `path`, created if missing.

    UsageError if files cannot be made in it.
    """
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise UsageError(f'{option} {path}: exists and is not a directory')
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UsageError(f'{option} {path}: cannot create the directory '
                         f'({exc.strerror})') from None
    _probe(p, option, path)
    return p


def writable_file(path: str, option: str) -> Path:
    """`path` as an output file: its directory must exist and take files; not a directory."""
    p = Path(path)
    if p.is_dir():
        raise UsageError(f'{option} {path}: is a directory, expected a file name')
    parent = p.parent if str(p.parent) else Path('.')
    if not parent.is_dir():
        raise UsageError(f'{option} {path}: directory {parent} does not exist')
    _probe(parent, option, path)
    if p.exists() and not os.access(p, os.W_OK):
        raise UsageError(f'{option} {path}: the file is not writable')
    return p


def scenario_run_inputs(args) -> dict[str, object]:
    """
    Everything `rip scenario run` takes, checked before it runs.

    --duration bounded, --plot writable, --set through rip_bringup.paramcheck; returns the
    --set overrides.
    """
    from rip_bringup.paramcheck import scenario_overrides
    check_duration(args.duration, MAX_SIM_DURATION_S)
    if args.plot:
        writable_dir(args.plot, '--plot')
    return scenario_overrides(args.set)
