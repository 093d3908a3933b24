# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""The one node runtime (rip_core.runtime.spin_node): build, start, spin, finish, destroy.

Each case runs a small node in a child process (the runtime installs signal handlers and
owns rclpy's default context) that prints each hook as it runs; the test checks their
order, that finish() runs with the context still up on every exit path, and the exit code:
0 after a completed `done` or SIGTERM (also while callbacks keep coming; the signal calls
stopping() first), 2 and one stderr line for a refused configuration,
a failed `done` raised to the caller after the teardown.
"""

import signal
import subprocess
import sys
import time

from node_processes import ros_env

CHILD = '''
import sys
from rclpy.node import Node
from rclpy.task import Future
from std_msgs.msg import Empty
from rip_core.runtime import spin_node

case = sys.argv[1]


class Refused(Exception):
    pass


class Hooked(Node):
    def __init__(self):
        super().__init__('hooked')
        print('build', flush=True)
        self.done = Future()
        if case == 'slow':   # as a first build that compiles its kernels
            import time
            time.sleep(1.5)
            print('built', flush=True)

    def start(self):
        print('start', flush=True)
        if case == 'refuse':
            raise Refused('bad value')
        if case == 'busy':   # a queue that never empties, as in a composed lock-step set
            self.pub = self.create_publisher(Empty, 'busy', 10)
            self.create_subscription(Empty, 'busy', lambda m: self.pub.publish(m), 10)
            for _ in range(3):
                self.pub.publish(Empty())
        elif case != 'signal':
            self.create_timer(0.05, self._end)

    def _end(self):
        if self.done.done():
            return
        if case == 'fail':
            self.done.set_exception(RuntimeError('cycle failed'))
        else:
            self.done.set_result(None)

    def stopping(self):
        print('stopping', flush=True)

    def finish(self):
        print('finish', self.context.ok(), flush=True)

    def destroy_node(self):
        print('destroy', flush=True)
        super().destroy_node()


try:
    code = spin_node('hooked', Hooked, (Refused,))
except RuntimeError as exc:
    print('raised', exc, flush=True)
    code = 1
print('exit', code, flush=True)
sys.exit(code)
'''

TEARDOWN = ['finish True', 'destroy']


def run(case: str, stop_signal: int | None = None) -> tuple[int, list[str], str]:
    proc = subprocess.Popen([sys.executable, '-c', CHILD, case], env=ros_env(),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        if stop_signal is not None:
            assert proc.stdout.readline() == 'build\n'
            assert proc.stdout.readline() == 'start\n'
            time.sleep(0.3)
            proc.send_signal(stop_signal)
        out, err = proc.communicate(timeout=20)
    finally:
        proc.kill()
    lines = out.splitlines()
    if stop_signal is not None:
        lines = ['build', 'start', *lines]
    return proc.returncode, lines, err


def test_a_completed_done_ends_the_process_with_code_0_after_finish_and_destroy():
    code, lines, err = run('done')
    assert (code, lines) == (0, ['build', 'start', *TEARDOWN, 'exit 0']), err


def test_a_stop_signal_ends_the_process_the_same_way():
    code, lines, err = run('signal', signal.SIGTERM)
    assert (code, lines) == (0, ['build', 'start', 'stopping', *TEARDOWN, 'exit 0']), err
    assert 'Traceback' not in err


def test_a_stop_signal_while_building_ends_after_the_build_without_a_start():
    proc = subprocess.Popen([sys.executable, '-c', CHILD, 'slow'], env=ros_env(),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline() == 'build\n'
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=20)
    finally:
        proc.kill()
    assert (proc.returncode, out.splitlines()) == (0, ['built', *TEARDOWN, 'exit 0']), err
    assert 'Traceback' not in err


def test_a_stop_signal_ends_a_node_whose_executor_is_never_idle():
    # the executor's spin returns at the end of a slice only with an empty queue: the stop
    # flag must be seen while callbacks keep coming (a node that misses it never tears down
    # and exits 0: the launcher kills it after 8 s)
    code, lines, err = run('busy', signal.SIGINT)
    assert (code, lines) == (0, ['build', 'start', 'stopping', *TEARDOWN, 'exit 0']), err


def test_a_refused_start_is_one_line_and_code_2_and_the_node_is_still_finished():
    code, lines, err = run('refuse')
    assert (code, lines) == (2, ['build', 'start', *TEARDOWN, 'exit 2'])
    assert err.strip() == 'hooked: configuration refused: bad value'


def test_a_failed_done_is_raised_to_the_caller_after_the_teardown():
    code, lines, err = run('fail')
    assert (code, lines) == (1, ['build', 'start', *TEARDOWN, 'raised cycle failed', 'exit 1'])
