# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""A full disk or a write error while recording, and recovery where there is no room.

Fault injection: RLIMIT_FSIZE (the limit `ulimit -f` sets) on the recorder's or recover's
process. A write beyond it fails with EFBIG ("File too large") - Python ignores SIGXFSZ -
exactly where a full disk fails with ENOSPC: in the write calls of the same code path. A
small tmpfs or loop file system would need privileges this test does not have.
"""

import resource
import subprocess
import sys

from bag_checks import rip, start_fake_graph, wait_event
from node_processes import ros_env
from rip_bag.reader import BagReader

LIMIT = 300_000        # bytes: the recorder's file passes it within about a second


def _limited(limit: int):
    def apply() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return apply


def test_a_write_error_stops_the_recording_in_one_line_and_keeps_what_was_flushed(tmp_path):
    bag = tmp_path / 'full'
    out, err = open(tmp_path / 'rec.out', 'w'), open(tmp_path / 'rec.err', 'w')
    recorder = subprocess.Popen([sys.executable, '-m', 'rip_bag.recorder_node', '-o', str(bag)],
                                stdout=out, stderr=err, env=ros_env(),
                                preexec_fn=_limited(LIMIT), start_new_session=True)
    graph = start_fake_graph(tmp_path, '--all', '--count', '20000')
    try:
        wait_event(graph, 'start', 60)
        code = recorder.wait(60)
    finally:
        graph.stop()
        if recorder.poll() is None:
            recorder.kill()
        out.close()
        err.close()
    stderr = (tmp_path / 'rec.err').read_text()
    assert code == 2, stderr[-2000:]
    assert 'Traceback' not in stderr
    errors = [line for line in stderr.splitlines()
              if line.startswith('recorder: error') or 'errno' in line.lower()]
    assert len(errors) == 1, errors                         # one line, not a chain of them
    assert 'recording stopped: cannot write' in errors[0] and 'File too large' in errors[0]
    assert f'rip bag recover {bag}' in errors[0]
    info = rip('bag', 'info', str(bag))           # unfinished, and says what is recoverable
    assert info.returncode == 2 and 'rip bag recover' in info.stderr
    recovered = rip('bag', 'recover', str(bag))
    assert recovered.returncode == 0, recovered.stderr
    with BagReader(bag) as reader:
        assert reader.message_count > 100


def test_recover_without_room_leaves_the_bag_as_it_was_and_writes_elsewhere(tmp_path):
    src = tmp_path / 'cut'
    src.mkdir()
    from bag_checks import FIXTURE
    data = (FIXTURE / 'small_run_0.mcap').read_bytes()
    (src / 'cut_0.mcap').write_bytes(data[:len(data) * 3 // 4])   # as a SIGKILL leaves it
    before = (src / 'cut_0.mcap').read_bytes()
    result = subprocess.run([sys.executable, '-m', 'rip_bringup.cli', 'bag', 'recover', str(src)],
                            capture_output=True, text=True, timeout=120, env=ros_env(),
                            preexec_fn=_limited(1000))
    assert result.returncode == 2, result.stderr
    line, = result.stderr.strip().splitlines()
    assert 'cannot write the recovered copy next to the bag' in line and '--output DIR' in line
    assert sorted(p.name for p in src.iterdir()) == ['cut_0.mcap']     # no .partial left
    assert (src / 'cut_0.mcap').read_bytes() == before
    elsewhere = rip('bag', 'recover', str(src), '--output', str(tmp_path / 'roomy'))
    assert elsewhere.returncode == 0, elsewhere.stderr
    with BagReader(tmp_path / 'roomy') as reader:
        assert reader.message_count > 0
    assert (src / 'cut_0.mcap').read_bytes() == before
