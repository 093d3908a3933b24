# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The generated parts of the reference pages, written from the code.

    python -m rip_bringup.reference_pages [--root DIR]           # rewrite them in place
    python -m rip_bringup.reference_pages --check [--root DIR]   # exit 1 if one is stale

Each block stands between two markers on its page (BLOCKS: the parameter tables from the
nodes' own tables in rip_bringup.registry, the topics and services from rip_msgs.names, the
exit codes from rip_bringup.exit_codes, the package graph from the packages' package.xml);
everything outside the markers is left as it is.
DIR is the source tree's root (the current directory by default). scripts/docs checks the
blocks first, and tests/test_reference_pages.py fails when one is stale.
"""

from __future__ import annotations

import argparse
import html
import re
import sys
import textwrap
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from rip_bringup.errors import InputFileError
from rip_bringup.exit_codes import MEANING, NOT_MET_WHEN
from rip_bringup.registry import NODES
from rip_core.params import markdown_table
from rip_msgs import names

REFERENCE = Path('docs') / 'reference'   # from the source tree's root
GRAPH_INDENT = 17    # where the package descriptions start under their names
GRAPH_WIDTH = 92


def packages(root: Path) -> dict[str, tuple[list[str], str]]:
    """Return {package: (its rip_* dependencies, its description)} from src/*/package.xml."""
    out = {}
    for xml in sorted((root / 'src').glob('*/package.xml')):
        text = xml.read_text(encoding='utf-8')
        name = re.search(r'<name>(.*?)</name>', text).group(1)
        deps = sorted(set(re.findall(r'<(?:exec_|build_)?depend>(rip_\w+)</', text)))
        about = re.search(r'<description>(.*?)</description>', text, re.S).group(1)
        out[name] = deps, html.unescape(' '.join(about.split()))
    return out


def package_graph(root: Path) -> str:
    """Return the drawing of the packages, each after all it depends on, with its description."""
    known, done, lines = packages(root), [], []
    while len(done) < len(known):
        ready = sorted(p for p, (deps, _) in known.items()
                       if p not in done and all(d in done for d in deps))
        if not ready:
            raise InputFileError('the packages depend on each other in a cycle: '
                                 + ', '.join(sorted(set(known) - set(done))))
        for name in ready:
            deps, about = known[name]
            lines.append(f'{name:<{GRAPH_INDENT - 2}}'
                         + (f'-> {", ".join(deps)}' if deps else '(depends on nothing)'))
            lines += textwrap.wrap(about, GRAPH_WIDTH, initial_indent=' ' * GRAPH_INDENT,
                                   subsequent_indent=' ' * GRAPH_INDENT)
        done += ready
    return '```\n' + '\n'.join(lines) + '\n```\n'


def parameter_tables(root: Path) -> str:
    """Return every node's parameter table under a line naming the node and its module."""
    return '\n'.join(f'Node `{entry.name}` (`{entry.module}`):\n\n'
                     + markdown_table(entry.specs())
                     for entry in NODES.values() if entry.parameters)


def _rows(head: str, interfaces) -> str:
    rows = [head, '|---|---|---|']
    for i in interfaces:
        rows.append(f'| `{i.name}` | {i.type} | {i.content.replace("|", chr(92) + "|")} |')
    return '\n'.join(rows) + '\n'


def topics(root: Path) -> str:
    """Return the table of rip_msgs.names.TOPICS."""
    return _rows(f'| topic (relative ones in `{names.NAMESPACE}`) | type | content |',
                 names.TOPICS)


def services(root: Path) -> str:
    """Return the table of rip_msgs.names.SERVICES."""
    return _rows(f'| service (in `{names.NAMESPACE}`) | type | what it does |', names.SERVICES)


def exit_codes(root: Path) -> str:
    """Return the exit codes of `rip`, then the verbs that end with NOT_MET and when."""
    rows = ['| code | name | meaning |', '|---|---|---|']
    rows += [f'| {code.value} | `{code.name}` | {text} |' for code, text in MEANING.items()]
    rows += ['', '| verb | exits with 1 when |', '|---|---|']
    rows += [f'| `rip {verb}` | {when} |' for verb, when in NOT_MET_WHEN.items()]
    return '\n'.join(rows) + '\n'


@dataclass(frozen=True)
class Block:
    """One generated block: its name (in its markers), its page and what writes it."""

    name: str
    page: Path
    write: Callable[[Path], str]   # of the source tree's root

    @property
    def begin(self) -> str:
        return f'<!-- {self.name}: python -m rip_bringup.reference_pages -->'

    @property
    def end(self) -> str:
        return f'<!-- end of {self.name} -->'

    def rewrite(self, text: str, root: Path = Path('.')) -> str:
        """Return `text` with this block's part replaced by what it writes now."""
        head, sep, rest = text.partition(self.begin)
        _, sep2, tail = rest.partition(self.end)
        if not sep or not sep2:
            raise InputFileError(f'{self.page}: no {self.begin} ... {self.end} block')
        return f'{head}{self.begin}\n\n{self.write(root)}\n{self.end}{tail}'


BLOCKS = (
    Block('parameter tables', REFERENCE / 'parameters.md', parameter_tables),
    Block('topics', REFERENCE / 'topics.md', topics),
    Block('services', REFERENCE / 'topics.md', services),
    Block('exit codes', REFERENCE / 'bad-inputs.md', exit_codes),
    Block('package graph', Path('README.md'), package_graph),
    Block('package graph', Path('docs') / 'concepts' / 'architecture.md', package_graph),
)


def stale_pages(root: Path, write: bool) -> list[Path]:
    """Return the pages under `root` whose blocks are not current (rewritten when `write`)."""
    stale = []
    for page in dict.fromkeys(b.page for b in BLOCKS):
        path = root / page
        try:
            text = path.read_text(encoding='utf-8')
        except OSError as exc:
            raise InputFileError(f'{path}: {exc.strerror or exc}') from None
        new = text
        for block in BLOCKS:
            if block.page == page:
                new = block.rewrite(new, root)
        if new != text:
            stale.append(page)
            if write:
                path.write_text(new, encoding='utf-8')
    return stale


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog='python -m rip_bringup.reference_pages',
                                     description=__doc__.split('\n\n')[0].strip())
    parser.add_argument('--root', type=Path, default=Path('.'),
                        help='the source tree (default: the current directory)')
    parser.add_argument('--check', action='store_true',
                        help='only check that the blocks are current (exit 1 if not)')
    args = parser.parse_args(argv)
    try:
        stale = stale_pages(args.root, write=not args.check)
    except InputFileError as exc:
        print(exc, file=sys.stderr)
        return 2
    if args.check and stale:
        print(f'not current: {", ".join(map(str, stale))}; run '
              'python -m rip_bringup.reference_pages', file=sys.stderr)
        return 1
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
