# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""Write a dated results page from the JSON lines the benchmarks printed.

    python benchmarks/results_page.py DIR

DIR is docs/results/<date>/ holding one `<name>.json` per benchmark run, either as
benchmarks/record.py writes it ({"run": how, when and where it ran, "figures": the last line
the benchmark printed}) or that last line alone, with `<name>.cmd` beside it, the command as
it was typed (one line).
The page DIR.md (docs/results/<date>.md) gets a section per file, in name order: the
command, the top-level figures as a table, a table for each list of objects (one row an
object: the soak's runs) and for each object of objects (one row an outer key: the kernel
identity's digests per output and setting), and a subsection, the same way, for each object
that holds objects or tables (the identification benchmark's sweeps). Nothing on the page is typed by hand, so a
figure on it is one a benchmark printed. Last line of output: JSON with the page written.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

LONG_TEXT = ('launch_tail',)   # a run's log tail: in its JSON, too long for a table cell
FOLD_ROWS = 30   # a longer table (one row per run of a study) is folded, its size on the fold


def cell(value) -> str:
    if isinstance(value, float):
        return f'{value:.6g}'
    if isinstance(value, (dict, list)):
        return json.dumps(value, sort_keys=True)
    return '' if value is None else str(value).replace('|', '\\|').replace('\n', ' ')


def table(header: list[str], rows: list[list]) -> list[str]:
    lines = ['| ' + ' | '.join(header) + ' |', '|' + '---|' * len(header)]
    lines += ['| ' + ' | '.join(cell(v) for v in row) + ' |' for row in rows]
    return lines + ['']


def is_table_of_objects(value) -> bool:
    return isinstance(value, list) and bool(value) and all(isinstance(v, dict) for v in value)


def is_object_of_objects(value) -> bool:
    return (isinstance(value, dict) and bool(value)
            and all(isinstance(v, dict) and not any(isinstance(x, (dict, list))
                                                     for x in v.values())
                    for v in value.values()))


def section(name: str, figures: dict, command: str | None) -> list[str]:
    run = figures.get('run') if set(figures) == {'run', 'figures'} else None
    if run is not None:
        figures, command = figures['figures'], run['command']
    benchmark = figures.get('benchmark', name)
    lines = [f'## {name}' + ('' if benchmark == name else f' ({benchmark})'), '']
    if command:
        lines += ['```', command, '```', '']
    if run is not None:
        lines += [f'Run {run["date"]} at commit `{run["commit"]}` on {run["machine"]}; load '
                  f'average {run["load_start"]} -> {run["load_end"]}; {run["wall_s"]} s wall, '
                  f'exit code {run["exit_code"]}.', '']
    return lines + body(figures, '###')


def is_nested(value) -> bool:
    """An object with an object or a table inside: a subsection of its own."""
    return isinstance(value, dict) and any(isinstance(v, dict) or is_table_of_objects(v)
                                           for v in value.values())


def body(figures: dict, heading: str) -> list[str]:
    """The figures of one object: its scalars as a table, then a block per table or object."""
    lines = []
    scalars = [[k, v] for k, v in figures.items()
               if not (is_table_of_objects(v) or is_object_of_objects(v) or is_nested(v))
               and k != 'benchmark']
    if scalars:
        lines += table(['figure', 'value'], scalars)
    for key, value in figures.items():
        if is_table_of_objects(value):
            columns = list(dict.fromkeys(k for row in value for k in row
                                         if k not in LONG_TEXT))
            lines += [f'{heading} {key}', '']
            rows = table(columns, [[row.get(c) for c in columns] for row in value])
            if len(value) > FOLD_ROWS:
                rows = [f'<details><summary>{len(value)} rows</summary>', ''] + rows + [
                    '</details>', '']
            lines += rows
        elif is_object_of_objects(value):
            columns = list(dict.fromkeys(k for inner in value.values() for k in inner))
            lines += [f'{heading} {key}', '']
            lines += table([key] + columns,
                           [[outer] + [inner.get(c) for c in columns]
                            for outer, inner in value.items()])
        elif is_nested(value):
            lines += [f'{heading} {key}', ''] + body(value, heading + '#')
    return lines


def main() -> int:
    if len(sys.argv) != 2:
        print('usage: python benchmarks/results_page.py docs/results/<date>', file=sys.stderr)
        return 2
    folder = Path(sys.argv[1])
    files = sorted(folder.glob('*.json'))
    if not files:
        print(f'{folder}: no benchmark JSON in it', file=sys.stderr)
        return 2
    lines = [f'# Results of {folder.name}', '',
             'Generated by `python benchmarks/results_page.py '
             f'{folder.as_posix()}` from the JSON lines the benchmarks printed '
             f'(in `{folder.name}/`); each section names the command that made it.', '']
    for path in files:
        try:
            figures = json.loads(path.read_text().strip().splitlines()[-1])
        except (ValueError, IndexError) as exc:
            print(f'{path}: not a benchmark JSON line ({exc})', file=sys.stderr)
            return 2
        command = path.with_suffix('.cmd')
        lines += section(path.stem, figures,
                         command.read_text().strip() if command.exists() else None)
    page = folder.parent / f'{folder.name}.md'
    page.write_text('\n'.join(lines).rstrip() + '\n')
    print(json.dumps({'benchmark': 'results_page', 'page': str(page),
                      'sections': [p.stem for p in files]}))
    return 0


if __name__ == '__main__':
    sys.exit(main())
