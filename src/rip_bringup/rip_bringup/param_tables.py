# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The parameter reference's tables, written from the nodes' own tables (rip_core.params).

    python -m rip_bringup.param_tables [PAGE]           # rewrite the tables in place
    python -m rip_bringup.param_tables --check [PAGE]   # exit 1 if they are not current

PAGE defaults to docs/reference/parameters.md. The tables stand between BEGIN and END,
one per node of rip_bringup.registry.NODES with parameters, in its order, each under a line
naming the node and its module; everything
outside the markers is left as it is. tests/test_param_tables.py fails when the page's
tables differ from what this writes.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from rip_bringup.errors import InputFileError
from rip_bringup.registry import NODES
from rip_core.params import markdown_table

BEGIN = '<!-- parameter tables: python -m rip_bringup.param_tables -->'
END = '<!-- end of parameter tables -->'
PAGE = Path('docs') / 'reference' / 'parameters.md'   # from the source tree's root


def tables() -> str:
    """Return the text between the markers: every node's table under its name."""
    parts = []
    for entry in NODES.values():
        if entry.parameters:
            parts.append(f'Node `{entry.name}` (`{entry.module}`):\n\n'
                         + markdown_table(entry.specs()))
    return '\n' + '\n'.join(parts) + '\n'


def rewrite(text: str) -> str:
    """Return `text` with the block between BEGIN and END replaced by `tables()`."""
    head, sep, rest = text.partition(BEGIN)
    _, sep2, tail = rest.partition(END)
    if not sep or not sep2:
        raise InputFileError(f'no {BEGIN} ... {END} block to write the tables into')
    return head + BEGIN + tables() + END + tail


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog='python -m rip_bringup.param_tables',
                                     description=__doc__.split('\n\n')[0].strip())
    parser.add_argument('page', nargs='?', default=PAGE, type=Path)
    parser.add_argument('--check', action='store_true',
                        help='only check that the tables are current (exit 1 if not)')
    args = parser.parse_args(argv)
    try:
        text = args.page.read_text(encoding='utf-8')
        new = rewrite(text)
    except (OSError, InputFileError) as exc:
        print(f'{args.page}: {exc}', file=sys.stderr)
        return 2
    if args.check:
        if new != text:
            print(f'{args.page}: the parameter tables are not current; run '
                  'python -m rip_bringup.param_tables', file=sys.stderr)
            return 1
        return 0
    if new != text:
        args.page.write_text(new, encoding='utf-8')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
