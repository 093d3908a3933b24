"""The `rip` command: one entry point, one subcommand per tool.

Errors a user can fix (bad input, missing files, rejected values) are printed as one line
`rip <command>: error: ...` with exit code 2; no traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from rip_bringup.errors import RipToolError

# Subcommand modules, each with add_parser(subparsers); imported only to build the parser,
# so a module must not import rclpy at import time.
COMMAND_MODULES = (
    'rip_bringup.simulate',
    'rip_bringup.scenarios',
    'rip_bringup.bag',
    'rip_bringup.launch',
    'rip_bringup.param',
    'rip_bringup.rig',
    'rip_bringup.ident',
)


class OneLineParser(argparse.ArgumentParser):
    """Command-line mistakes as one line `rip <command>: error: ...` (exit code 2), like
    every other user error; `rip <command> --help` still shows the usage."""

    def error(self, message: str):
        self.exit(2, f'{self.prog}: error: {message}\n')


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(
        prog='rip',
        description='Rotary inverted pendulum control stack: simulate, run node sets, tune, '
                    'record and analyse.')
    subparsers = parser.add_subparsers(dest='command', metavar='COMMAND')
    subparsers.required = True
    for name in COMMAND_MODULES:
        importlib.import_module(name).add_parser(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.run(args) or 0)
    except RipToolError as exc:
        print(f'rip {args.command}: error: {exc}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == '__main__':
    sys.exit(main())
