# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The recorder node (names.RECORDER_NODE in names.NAMESPACE): the graph's topics into a bag.

    recorder [-o DIR] [--topics T [T ...]] [--duration S] [--late-ms MS] [--ros-args ...]
    rip bag record ...            (the same options, from the rip command)

What is recorded and how: rip_bag.recorder (topics, lock-step start and pacing, flushes,
the bag's records), rip_bag.topic_stats (per-message times, losses, lateness). At the end
the per-topic table of rip_bag.recording_result goes to stdout.

Threads: the node runs in rip_core.runtime like every node. Its start() opens the bag and
starts the capture thread, which runs the recorder's loop (the capture's wait set, graph
scans, flushes); the runtime's executor in the main thread serves the node's own services
and the parameter clients' replies. The capture thread ends at --duration (the node's
`done` future completes and the process ends) or when finish() - after SIGINT or SIGTERM -
stops it; finish() then stores the statistics and finishes the file (summary,
metadata.yaml). A write error (disk full, file size limit, I/O error) stops the recording
at once with one line naming the file and the reason (exit code 2, so a launch stops its
set); the chunks flushed before it stay on disk for `rip bag recover`.
"""

from __future__ import annotations

import argparse
import sys
import threading

from rclpy.node import Node
from rclpy.task import Future
from rclpy.utilities import remove_ros_args

from rip_bag import layout
from rip_bag.errors import BagError, BagWriteError
from rip_bag.layout import BagPaths
from rip_bag.options import DEFAULT_LATE_MS, add_record_arguments
from rip_bag.recorder import FLUSH_PERIOD_S, Recorder
from rip_bag.recording_result import RecordingResult
from rip_bag.writer import BagWriter
from rip_core.runtime import spin_node
from rip_msgs import names


class RecorderNode(Node):
    """The recorder's node: start() opens the bag and starts capturing, finish() closes it."""

    def __init__(self, paths: BagPaths, topics: list[str] | None = None,
                 duration_s: float | None = None, late_ms: float = DEFAULT_LATE_MS,
                 subscribe_last: str | None = None, require: list[str] | None = None) -> None:
        super().__init__(names.RECORDER_NODE, namespace=names.NAMESPACE)
        self.paths = paths
        self._options = (topics, late_ms, subscribe_last, require)
        self._duration_s = duration_s
        self.done = Future()      # the capture thread ended (rip_core.runtime)
        self.result: RecordingResult | None = None   # set by finish() for a finished bag
        self._stop = threading.Event()
        self._bag: BagWriter | None = None
        self._recorder: Recorder | None = None
        self._thread: threading.Thread | None = None
        self._failed = False

    def start(self) -> None:
        """Open the bag (BagError if it cannot be created) and start the capture thread."""
        self._bag = BagWriter(self.paths)
        self.get_logger().info(f'recording to {self.paths.directory}')
        self._recorder = Recorder(self, self._bag, *self._options)
        self._thread = threading.Thread(target=self._capture, name='recorder-capture',
                                        daemon=True)
        self._thread.start()

    def _capture(self) -> None:
        try:
            self._recorder.run(self._stop, self._duration_s)
        except BagWriteError as exc:
            self._failed = True
            self.done.set_exception(BagWriteError(
                f'recording stopped: {exc}; the bag up to the last flush (every '
                f'{FLUSH_PERIOD_S:g} s) is kept: `rip bag recover {self.paths.directory}` '
                'makes it complete'))
        except BaseException as exc:
            self.done.set_exception(exc)
        else:
            self.done.set_result(None)

    def finish(self) -> None:
        """Stop the capture thread; store the statistics and finish the file (module doc)."""
        if self._thread is not None:
            self._stop.set()
            self._recorder.capture.wake()
            self._thread.join()   # woken, it returns within one batch of messages
        if self._recorder is None:     # start() failed
            if self._bag is not None:
                self._bag.close()
            return
        if self._failed:          # nothing more to write: keep what was flushed
            self._recorder.capture.close()
            self._bag.abandon()
            return
        try:
            self._recorder.close()
        finally:
            self._bag.close()
        self.result = RecordingResult(self.paths, {n: r.stats() for n, r in
                                                   self._recorder.records.items()})


def record(output: str | None = None, topics: list[str] | None = None,
           duration_s: float | None = None, late_ms: float = DEFAULT_LATE_MS,
           ros_args: list[str] | None = None, subscribe_last: str | None = None,
           require: list[str] | None = None) -> RecordingResult | None:
    """
    Record until SIGINT/SIGTERM or duration_s (module doc).

    BagError if the output cannot be created or a write fails; None if the node refused its
    configuration (said on stderr by rip_core.runtime).
    """
    paths = layout.new_bag(output)
    made: list[RecorderNode] = []

    def make_node() -> RecorderNode:
        made.append(RecorderNode(paths, topics, duration_s, late_ms, subscribe_last, require))
        return made[-1]

    spin_node(names.RECORDER_NODE, make_node, args=ros_args)
    return made[0].result if made else None


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv if argv is None else argv
    parser = argparse.ArgumentParser(prog='recorder', description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    add_record_arguments(parser)
    args = parser.parse_args(remove_ros_args(argv)[1:])
    try:
        result = record(args.output, args.topics, args.duration, args.late_ms, ros_args=argv,
                        subscribe_last=args.subscribe_last, require=args.require)
    except BagError as exc:
        print(f'{names.RECORDER_NODE}: error: {exc}', file=sys.stderr)
        return 2
    if result is None:
        return 2
    print(result.format())
    return 0


if __name__ == '__main__':
    sys.exit(main())
