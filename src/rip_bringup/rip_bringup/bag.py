# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
`rip bag`: record, play, inspect and recover bags (rosbag2 directories with one MCAP file).

  rip bag record [-o DIR] [--topics T ...] [--duration S] [--late-ms MS]
  rip bag play BAG [--rate R] [--topics T ...] [--loop] [--start S] [--clock [HZ]]
                   [--wait-for-subscribers [S]] [--live [--live-port N] ...]
  rip bag info BAG
  rip bag recover BAG
  rip bag analyze BAG [--json] [--plot DIR] [--csv DIR] [--score-from S]
  rip bag rerun BAG [--set KEY=VALUE ...] [--json]

BAG is a bag directory or its .mcap file. Bags open in `ros2 bag`, Foxglove, PlotJuggler,
the `mcap` tools and the `rosbags` library. A bag whose recorder was killed is repaired in
place by `rip bag recover`. `analyze` computes the run's metrics (rip_studies) and loop
timing from a bag, `rerun` steps the recorded controller over the recorded samples and
compares its commands with the recorded ones (rules: rip_studies.recorded_run,
rip_studies.rerun); it exits with code 1 when they are not reproduced. `info` and `analyze` say
when a recording misses data (rip_bag.completeness).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from contextlib import nullcontext

from rip_bag.options import add_play_arguments, add_record_arguments
from rip_bringup.errors import UsageError
from rip_bringup.exit_codes import ExitCode, not_met
from rip_bringup.inputs import non_negative_time, writable_dir
from rip_bringup.live import add_live_arguments, live_view
from rip_msgs import names

PROGRESS_MIN_MESSAGES = 50_000   # a progress bar on stderr for selections this large (or a TTY)


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        'bag', help='record, play, inspect and recover MCAP bags',
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    actions = parser.add_subparsers(dest='bag_command', metavar='ACTION')
    actions.required = True
    record = actions.add_parser('record', help='record the /rip graph into a new bag')
    add_record_arguments(record)
    record.set_defaults(run=run_record)
    play = actions.add_parser('play', help='republish a bag with its recorded timing')
    add_play_arguments(play)
    add_live_arguments(play)   # the recording in the live view's 3D scene (rip_bringup.live)
    play.set_defaults(run=run_play)
    info = actions.add_parser('info', help='duration, topics, counts, rates and QoS of a bag')
    info.add_argument('bag', metavar='BAG', help='bag directory or its .mcap file')
    info.set_defaults(run=run_info)
    recover = actions.add_parser('recover', help='make a cut-off recording readable, in place')
    recover.add_argument('bag', metavar='BAG', help='bag directory or its .mcap file')
    recover.add_argument('--output', metavar='DIR', help='write the recovered bag as a new bag '
                         'directory DIR (e.g. on a disk with room) instead of in place')
    recover.set_defaults(run=run_recover)
    analyze = actions.add_parser('analyze', help='metrics, loop timing, figures and CSV of a run')
    analyze.add_argument('bag', metavar='BAG', help='bag directory or its .mcap file')
    analyze.add_argument('--json', action='store_true', help='one JSON object (NaN -> null)')
    analyze.add_argument('--plot', metavar='DIR', help='write the figures into DIR')
    analyze.add_argument('--csv', metavar='DIR', help='write one CSV per topic into DIR')
    analyze.add_argument('--score-from', type=non_negative_time, default=0.0, metavar='S',
                         help='scoring window starts at S seconds after the first sample')
    analyze.set_defaults(run=run_analyze, exit_at_once=True)   # rip_bringup.cli
    rerun = actions.add_parser('rerun', help='re-run the recorded controller, compare commands')
    rerun.add_argument('bag', metavar='BAG', help='bag directory or its .mcap file')
    rerun.add_argument('--set', action='append', default=[], metavar='KEY=VALUE',
                       help='override a controller parameter (YAML value), e.g. k3=30')
    rerun.add_argument('--json', action='store_true', help='one JSON object')
    rerun.set_defaults(run=run_rerun)


def run_record(args) -> int:
    from rip_bag.recorder_node import record
    result = record(args.output, args.topics, args.duration, args.late_ms,
                    subscribe_last=args.subscribe_last, require=args.require)
    if result is None:      # refused at start, said on stderr
        return ExitCode.ERROR
    print(result.format())
    return 0


def run_play(args) -> int:
    from rip_bag.player import play
    with live_view(args):
        count = play(args.bag, args.topics, args.rate, args.start, args.loop, args.clock,
                     args.wait_for_subscribers)
    print(f'played {count} messages')
    return 0


def run_info(args) -> int:
    from rip_bag.info import bag_info, format_info
    print(format_info(bag_info(args.bag)))
    return 0


def run_recover(args) -> int:
    from rip_bag.recover import recover
    print(recover(args.bag, args.output).format())
    return 0


def run_analyze(args) -> int:
    _one_blas_thread()
    from rip_bag import completeness
    from rip_bag.csv_export import CsvExport
    from rip_bag.reader import BagReader
    from rip_studies import recorded_run
    from rip_studies.loop_topics import read_recording
    from rip_studies.metrics import finite_or_none
    if args.plot:
        writable_dir(args.plot, '--plot')
    if args.csv:
        writable_dir(args.csv, '--csv')
    with BagReader(args.bag) as bag:
        export = (CsvExport(args.csv, {n: t.type for n, t in bag.topics.items()})
                  if args.csv else None)
        with export or nullcontext():
            rec = read_recording(bag, _progress_bar(), export)
        result = recorded_run.analyze(rec, args.score_from)
        problems = completeness.check(bag).problems + recorded_run.recording_problems(rec)
        result['recording'] = {'complete': not problems, 'problems': problems}
        if args.plot and len(rec.stamp_ns):
            from rip_studies.plots import write_figures
            result['figures'] = [str(p) for p in write_figures(
                recorded_run.series(rec), args.plot, bag.paths.directory.name,
                recorded_run.events(rec))]
        if export is not None:
            result['csv'] = [str(p) for p in export.paths]
    if args.json:
        print(json.dumps(finite_or_none(result)))
    else:
        print(_table(result))
    if problems:
        print(f'rip bag analyze: warning: the recording misses data ({len(problems)} '
              'problems, listed under "recording")', file=sys.stderr)
    return 0


def _one_blas_thread() -> None:
    """
    Have numpy's OpenBLAS start one thread, unless OPENBLAS_NUM_THREADS says otherwise.

    OpenBLAS starts a worker per core when numpy is imported, and they spin for work: about
    80 ms of CPU, near a third of `rip bag analyze` on a 30 s bag (benchmarks/bag_analyze.py),
    whose analysis is element-wise, reductions and sorting: no BLAS call. Effective as
    long as numpy is imported after it: the `rip bag` parser imports no numpy
    (tests/test_bag_cli.py).
    """
    os.environ.setdefault('OPENBLAS_NUM_THREADS', '1')


def rerun_overrides(items: list[str] | None) -> dict[str, object]:
    """Return the checked `rip bag rerun --set KEY=VALUE` values: the controller's parameters."""
    from rip_bringup.assignments import parse_assignments
    from rip_bringup.paramcheck import check_parameter
    return {key: check_parameter(names.CONTROLLER_NODE, key, value, f'--set {key}')
            for key, value in parse_assignments(items).items()}


def run_rerun(args) -> int:
    from rip_bag.reader import BagReader
    from rip_controller.errors import GainError
    from rip_studies.loop_topics import read_recording
    from rip_studies.metrics import finite_or_none
    from rip_studies.rerun import rerun
    overrides = rerun_overrides(args.set)
    with BagReader(args.bag) as bag:
        rec = read_recording(bag, _progress_bar())
    try:
        result = rerun(rec, overrides)
    except GainError as exc:
        raise UsageError(f'controller parameters rejected: {exc}') from None
    print(json.dumps(finite_or_none(result.as_dict())) if args.json else result.format())
    return ExitCode.OK if result.reproduced else not_met('bag rerun')


def _progress_bar():
    r"""
    Return a BagReader progress callback on stderr.

    A \r-updated bar on a terminal; elsewhere (logs, CI) one line per tenth, and only for
    selections over PROGRESS_MIN_MESSAGES.
    """
    tty = sys.stderr.isatty()
    printed = [-1]

    def draw(done: int, total: int) -> None:
        if not total or not (tty or total > PROGRESS_MIN_MESSAGES):
            return
        width = 30
        filled = width * done // total
        bar = f'[{"#" * filled}{"." * (width - filled)}] {done}/{total} messages'
        if tty:
            sys.stderr.write('\r' + bar + ('\n' if done >= total else ''))
        elif 10 * done // total > printed[0]:
            printed[0] = 10 * done // total
            sys.stderr.write(bar + '\n')
        sys.stderr.flush()
    return draw


def _table(result: dict, indent: str = '') -> str:
    lines = []
    for key, value in result.items():
        if isinstance(value, dict):
            lines += [f'{indent}{key}', _table(value, indent + '  ')]
        elif isinstance(value, list):
            lines.append(f'{indent}{key:<28} {len(value)}')
            lines += [f'{indent}  ' + (' '.join(map(str, v.values())) if isinstance(v, dict)
                                       else str(v)) for v in value]
        elif isinstance(value, float):
            lines.append(f'{indent}{key:<28} {value:.6g}')
        else:
            lines.append(f'{indent}{key:<28} {value}')
    return '\n'.join(lines)
