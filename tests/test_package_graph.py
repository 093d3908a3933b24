# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""The packages' dependencies: what each imports is what its package.xml declares, the graph
has no cycle (colcon refuses one), and the README's drawing shows exactly these arrows."""

import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SRC = ROOT / 'src'
PACKAGES = sorted(p.name for p in SRC.iterdir() if (p / 'package.xml').is_file())


def imported(package: str) -> set[str]:
    """The workspace packages that `package`'s modules import (absolute imports)."""
    out = set()
    for path in (SRC / package / package).rglob('*.py'):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                names = [node.module]
            elif isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            else:
                continue
            out.update(n.split('.')[0] for n in names if n.split('.')[0] in PACKAGES)
    return out - {package}


def declared(package: str) -> set[str]:
    xml = (SRC / package / 'package.xml').read_text()
    return set(re.findall(r'<(?:exec_|build_)?depend>(rip_\w+)</', xml))


def readme_arrows() -> set[tuple[str, str]]:
    """Return the `A -> B, C` lines of the README's package drawing (between its markers)."""
    text = (ROOT / 'README.md').read_text()
    block = text.split('<!-- package graph: ', 1)[1].split('<!-- end of package graph -->')[0]
    arrows = set()
    for line in block.splitlines():
        m = re.match(r'\s*(rip_\w+)\s+->\s+(.*)$', line)
        if m:
            arrows.update((m.group(1), t.strip()) for t in m.group(2).split(',') if t.strip())
    return arrows


def test_every_import_is_declared_and_every_declaration_used():
    for package in PACKAGES:
        assert imported(package) == declared(package), package


def test_the_graph_has_no_cycle():
    done, active = set(), set()

    def visit(p, path):
        assert p not in active, ' -> '.join(path + [p])
        if p in done:
            return
        active.add(p)
        for q in declared(p):
            visit(q, path + [p])
        active.discard(p)
        done.add(p)
    for package in PACKAGES:
        visit(package, [])


def test_the_readme_draws_the_declared_graph():
    assert readme_arrows() == {(p, q) for p in PACKAGES for q in declared(p)}
