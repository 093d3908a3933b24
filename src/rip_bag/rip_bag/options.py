# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Command-line options of recording and playing.

Shared by the `recorder` executable and `rip bag record` / `rip bag play`. No rclpy here: the
rip command builds its parser from it.
"""

from __future__ import annotations

import argparse
import math

from rip_bag.layout import DEFAULT_ROOT

DEFAULT_LATE_MS = 20.0
DEFAULT_CLOCK_HZ = 100.0
DEFAULT_WAIT_S = 10.0


def _number(text: str, zero_ok: bool) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'expected a number, got {text!r}') from None
    if not math.isfinite(value) or value < 0 or (value == 0 and not zero_ok):
        raise argparse.ArgumentTypeError(f'expected a finite number {">=" if zero_ok else ">"} 0, '
                                         f'got {text}')
    return value


def positive_float(text: str) -> float:
    return _number(text, zero_ok=False)


def non_negative_float(text: str) -> float:
    return _number(text, zero_ok=True)


def add_record_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument('-o', '--output', metavar='DIR',
                        help=f'bag directory to create (default: {DEFAULT_ROOT}/'
                             'rip_YYYY_MM_DD-HH_MM_SS)')
    parser.add_argument('--topics', nargs='+', metavar='TOPIC',
                        help='record only these topics (relative names are in /rip); default: '
                             'every /rip topic plus /rosout and /parameter_events')
    parser.add_argument('--duration', type=positive_float, metavar='S',
                        help='stop after S seconds (default: at Ctrl-C / SIGTERM)')
    parser.add_argument('--late-ms', type=positive_float, default=DEFAULT_LATE_MS, metavar='MS',
                        help='count a message as late when received more than MS after it '
                             f'was published (default {DEFAULT_LATE_MS:g})')
    parser.add_argument('--subscribe-last', metavar='TOPIC',
                        help='subscribe to TOPIC only once every --require topic is recorded '
                             'and matched to a publisher (lock-step: the plant starts when its '
                             'samples have this many matched readers, so nothing is missed)')
    parser.add_argument('--require', nargs='+', default=[], metavar='TOPIC',
                        help='topics that --subscribe-last waits for (relative names in /rip)')


def add_play_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument('bag', metavar='BAG', help='bag directory or its .mcap file')
    parser.add_argument('--rate', type=positive_float, default=1.0, metavar='R',
                        help='speed factor: 2 plays twice as fast (default 1)')
    parser.add_argument('--topics', nargs='+', metavar='TOPIC',
                        help='play only these topics (relative names are in /rip)')
    parser.add_argument('--loop', action='store_true', help='play again and again until Ctrl-C')
    parser.add_argument('--start', type=non_negative_float, default=0.0, metavar='S',
                        help='start S seconds into the bag (default 0)')
    parser.add_argument('--clock', type=positive_float, nargs='?', const=DEFAULT_CLOCK_HZ,
                        metavar='HZ', help='publish the bag time on /clock at HZ '
                                           f'(default {DEFAULT_CLOCK_HZ:g} when given)')
    parser.add_argument('--wait-for-subscribers', type=positive_float, nargs='?',
                        const=DEFAULT_WAIT_S, metavar='S',
                        help='before playing, wait up to S s (default '
                             f'{DEFAULT_WAIT_S:g}) until every topic has a subscriber')
