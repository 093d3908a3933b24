# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The `rip` command: one entry point, one subcommand per tool.

Errors a user can fix (bad input, missing files, rejected values) are printed as one line
`rip <command>: error: ...` with exit code 2; no traceback.

Start-up: `rip COMMAND ...` imports only COMMAND's module (COMMAND_MODULES below). That
module, and the helpers its parser uses (rip_bringup.inputs, rip_bag.options), import at
their top what building the parser needs; what an action runs with is imported inside the
function that runs it (rip_bringup.bag.run_analyze, rip_bringup.inputs._probe, ...), so
that a short run does not pay for the other actions: `rip bag analyze` of a 30 s bag is
mostly the process's start-up (benchmarks/bag_analyze.py).
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys

from rip_bringup.exit_codes import ExitCode
from rip_msgs.errors import RipError

# Each command's module, with add_parser(subparsers) adding that command; imported only to
# build the parser, so a module must not import rclpy at import time. `rip COMMAND ...`
# imports only its own module: `rip launch` starts (and refuses a taken domain) in a fifth
# of the time it takes to import them all, numba included; `rip`, `rip --help` or an
# unknown command build the whole parser.
COMMAND_MODULES = {
    'simulate': 'rip_bringup.simulate',
    'scenario': 'rip_bringup.scenario',
    'bag': 'rip_bringup.bag',
    'launch': 'rip_bringup.launch',
    'param': 'rip_bringup.param',
    'rig': 'rip_bringup.rig',
    'ident': 'rip_bringup.ident',
}


class OneLineParser(argparse.ArgumentParser):
    """
    Command-line mistakes as one line `rip <command>: error: ...` (exit code 2).

    Like every other user error; `rip <command> --help` still shows the usage.
    """

    def error(self, message: str):
        self.exit(2, f'{self.prog}: error: {message}\n')


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """Return the `rip` parser: with only `command`'s subparser when it names one, else all."""
    parser = OneLineParser(
        prog='rip',
        description='Rotary inverted pendulum control stack: simulate, run node sets, tune, '
                    'record and analyse.')
    subparsers = parser.add_subparsers(dest='command', metavar='COMMAND')
    subparsers.required = True
    modules = ([COMMAND_MODULES[command]] if command in COMMAND_MODULES
               else COMMAND_MODULES.values())
    for name in modules:
        importlib.import_module(name).add_parser(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run `rip ARGV` (the process's own arguments if None) and return its exit code."""
    own_process = argv is None
    argv = sys.argv[1:] if argv is None else argv
    parser = build_parser(argv[0] if argv else None)
    args = parser.parse_args(argv)
    try:
        code = int(args.run(args) or 0)
    except RipError as exc:   # the one root: every error of the stack is one line
        print(f'rip {args.command}: error: {exc}', file=sys.stderr)
        code = ExitCode.ERROR
    except KeyboardInterrupt:
        return ExitCode.INTERRUPTED
    if own_process and getattr(args, 'exit_at_once', False):
        exit_at_once(code)
    return code


def exit_at_once(code: int) -> None:
    """
    End the process with `code` and its output flushed, without Python's teardown.

    For an action that opts in with set_defaults(exit_at_once=True) because it leaves nothing
    to finalize - its files closed, no thread, no atexit work: freeing every module and
    object at exit is then pure cost (benchmarks/bag_analyze.py). Only when main() runs the
    process's own command line, never for a caller in the same process.
    """
    try:
        sys.stdout.flush()
        sys.stderr.flush()
    except OSError:   # e.g. a closed pipe: Python's own exit says 120 then
        os._exit(120)
    os._exit(code)


if __name__ == '__main__':
    sys.exit(main())
