"""`rip bag`: record, play, inspect and recover bags (rosbag2 directories with one MCAP file).

  rip bag record [-o DIR] [--topics T ...] [--duration S] [--late-ms MS]
  rip bag play BAG [--rate R] [--topics T ...] [--loop] [--start S] [--clock [HZ]]
                   [--wait-for-subscribers [S]]
  rip bag info BAG
  rip bag recover BAG

BAG is a bag directory or its .mcap file. Bags open in `ros2 bag`, Foxglove, PlotJuggler,
the `mcap` tools and the `rosbags` library. A bag whose recorder was killed is repaired in
place by `rip bag recover`.
"""

from __future__ import annotations

import argparse
from contextlib import contextmanager

from rip_bag.errors import BagError
from rip_bag.options import add_play_arguments, add_record_arguments
from rip_bringup.errors import InputFileError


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
    play.set_defaults(run=run_play)
    info = actions.add_parser('info', help='duration, topics, counts, rates and QoS of a bag')
    info.add_argument('bag', metavar='BAG', help='bag directory or its .mcap file')
    info.set_defaults(run=run_info)
    recover = actions.add_parser('recover', help='make a cut-off recording readable, in place')
    recover.add_argument('bag', metavar='BAG', help='bag directory or its .mcap file')
    recover.set_defaults(run=run_recover)


def run_record(args) -> int:
    from rip_bag.recorder_node import record
    with _bag_errors():
        result = record(args.output, args.topics, args.duration, args.late_ms)
    print(result.format())
    return 0


def run_play(args) -> int:
    from rip_bag.player import play
    with _bag_errors():
        count = play(args.bag, args.topics, args.rate, args.start, args.loop, args.clock,
                     args.wait_for_subscribers)
    print(f'played {count} messages')
    return 0


def run_info(args) -> int:
    from rip_bag.info import bag_info, format_info
    with _bag_errors():
        print(format_info(bag_info(args.bag)))
    return 0


def run_recover(args) -> int:
    from rip_bag.recover import recover
    with _bag_errors():
        print(recover(args.bag).format())
    return 0


@contextmanager
def _bag_errors():
    """Turns a BagError into the rip command's one-line InputFileError."""
    try:
        yield
    except BagError as exc:
        raise InputFileError(str(exc)) from None
