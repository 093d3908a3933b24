# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""The stack's DDS transport: loopback UDP only, no shared memory (rip_core.transport).

The rule on plain dicts, the profile's content, and real processes: a node started with
LOCALHOST discovery maps no Fast DDS shared-memory port, binds every UDP socket to
127.0.0.1, keeps LOCALHOST in its environment, and still talks to a plain rclpy process
(rmw_fastrtps's own LOCALHOST set-up, as a user's `ros2` tools have it).
"""

import json
import os
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from rip_core import transport
from node_processes import NodeProcess, ros_env, wait_until

XMLNS = {'d': 'http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles'}
LOCALHOST = {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}


@pytest.mark.parametrize('env', [
    LOCALHOST,
    {**LOCALHOST, 'RMW_IMPLEMENTATION': 'rmw_fastrtps_cpp'},
    {**LOCALHOST, 'FASTRTPS_DEFAULT_PROFILES_FILE': str(transport.PROFILE)},  # inherited
    {**LOCALHOST, 'FASTRTPS_DEFAULT_PROFILES_FILE':   # a loop process's realtime copy
     '/home/u/.cache/rip/fastdds/fastdds_loopback_fifo-0123456789abcdef.xml'},
])
def test_localhost_discovery_gets_the_loopback_profile(env):
    assert transport.loopback_profile_applies(env)
    assert transport.describe(env) == 'LOCALHOST, loopback UDPv4 only (rip_core.transport)'


@pytest.mark.parametrize('env', [
    {},                                                      # rmw's default range (SUBNET)
    {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET'},             # multi-host on purpose
    {**LOCALHOST, 'FASTRTPS_DEFAULT_PROFILES_FILE': '/my.xml'},
    {**LOCALHOST, 'FASTDDS_DEFAULT_PROFILES_FILE': '/my.xml'},
    {**LOCALHOST, 'RMW_IMPLEMENTATION': 'rmw_cyclonedds_cpp'},
    {**LOCALHOST, 'RIP_TRANSPORT': 'shm'},
])
def test_a_choice_of_the_users_is_left_alone(env):
    assert not transport.loopback_profile_applies(env)


def test_an_unknown_transport_is_refused():
    with pytest.raises(SystemExit, match='RIP_TRANSPORT must be one of udp, shm'):
        transport.loopback_profile_applies({**LOCALHOST, 'RIP_TRANSPORT': 'tcp'})


def test_the_profile_names_loopback_udp_only():
    root = ET.parse(transport.PROFILE).getroot()
    kinds = [t.text for t in root.iterfind('.//d:transport_descriptor/d:type', XMLNS)]
    assert kinds == ['UDPv4']
    addresses = {a.text for a in root.iterfind('.//d:address', XMLNS)}
    assert addresses == {'127.0.0.1'}
    participant = root.find('.//d:participant', XMLNS)
    assert participant.get('is_default_profile') == 'true'
    assert participant.find('d:rtps/d:useBuiltinTransports', XMLNS).text == 'false'


def scheduling_of(path) -> dict:
    """{thread element: (scheduling_policy, priority)} of a profile's participant."""
    rtps = ET.parse(path).getroot().find('.//d:participant/d:rtps', XMLNS)
    return {e.tag.split('}')[1]: (e.findtext('d:scheduling_policy', None, XMLNS),
                                  e.findtext('d:priority', None, XMLNS))
            for e in rtps if e.find('d:scheduling_policy', XMLNS) is not None}


def test_the_realtime_copy_differs_in_the_housekeeping_threads_scheduling_only(tmp_path,
                                                                                monkeypatch):
    monkeypatch.setenv('XDG_CACHE_HOME', str(tmp_path))
    path = transport.realtime_profile()
    assert path.parent == tmp_path / 'rip' / 'fastdds' and transport.realtime_profile() == path
    assert scheduling_of(transport.PROFILE) == dict.fromkeys(transport.HOUSEKEEPING_THREADS,
                                                             ('0', None))
    assert scheduling_of(path) == dict.fromkeys(transport.HOUSEKEEPING_THREADS,
                                                (str(os.SCHED_FIFO), '1'))
    strip = {'scheduling_policy', 'priority'}

    def rest(p):   # every element but the scheduling ones, in document order
        return [(e.tag, (e.text or '').strip()) for e in ET.parse(p).getroot().iter()
                if e.tag.split('}')[1] not in strip]
    assert rest(path) == rest(transport.PROFILE)
    monkeypatch.setenv('XDG_CACHE_HOME', '/proc/no-such-dir')   # not writable: the temp dir
    assert transport.realtime_profile().parent == Path(tempfile.gettempdir())


def udp_sockets_of(pid: int) -> list[str]:
    """Local addresses (ip:port) of the UDP sockets process `pid` holds."""
    inodes = set()
    for fd in os.listdir(f'/proc/{pid}/fd'):
        try:
            target = os.readlink(f'/proc/{pid}/fd/{fd}')
        except OSError:
            continue
        if target.startswith('socket:['):
            inodes.add(target[8:-1])
    out = []
    with open(f'/proc/{pid}/net/udp') as f:
        for line in f.readlines()[1:]:
            cols = line.split()
            if cols[9] in inodes:
                ip_hex, port_hex = cols[1].split(':')
                ip = '.'.join(str(int(ip_hex[i:i + 2], 16)) for i in (6, 4, 2, 0))
                out.append(f'{ip}:{int(port_hex, 16)}')
    return out


PLAIN_LISTENER = '''
import sys, rclpy
from trajectory_msgs.msg import JointTrajectoryPoint
rclpy.init()
node = rclpy.create_node('plain_listener')
got = []
node.create_subscription(JointTrajectoryPoint, '/rip/reference', got.append, 10)
while rclpy.ok() and len(got) < 5:
    rclpy.spin_once(node, timeout_sec=0.1)
print(len(got), flush=True)
'''


def test_a_node_maps_no_shared_memory_port_listens_on_loopback_and_talks_to_plain_rclpy(
        tmp_path):
    node = NodeProcess.python_module('rip_controller.reference_node', log_dir=tmp_path,
                                     name='reference')
    try:
        pid = node.proc.pid
        assert wait_until(lambda: len(udp_sockets_of(pid)) >= 2, 30.0), node.stderr
        with open(f'/proc/{pid}/maps') as f:
            shm = {line.split()[-1] for line in f if '/dev/shm/fastrtps' in line}
        sockets = udp_sockets_of(pid)
        with open(f'/proc/{pid}/environ', 'rb') as f:
            environ = dict(v.split(b'=', 1) for v in f.read().split(b'\0') if b'=' in v)
        plain_env = {k: v for k, v in ros_env().items()
                     if k not in transport.PROFILE_VARIABLES}
        plain = subprocess.run([sys.executable, '-c', PLAIN_LISTENER], env=plain_env,
                               capture_output=True, text=True, timeout=60)
    finally:
        node.stop()
    assert not shm, shm
    assert all(s.startswith('127.0.0.1:') for s in sockets), sockets
    assert environ[b'ROS_AUTOMATIC_DISCOVERY_RANGE'] == b'LOCALHOST'
    assert plain.returncode == 0 and plain.stdout.strip() == '5', plain.stderr


THREAD_POLICIES = '''
import json, os
os.sched_setscheduler(0, os.SCHED_BATCH, os.sched_param(0))   # inherited, as SCHED_FIFO is
from rip_core import transport
transport.init()
import rclpy
node = rclpy.create_node('thread_policies')
policies = {}
for tid in os.listdir('/proc/self/task'):
    with open(f'/proc/self/task/{tid}/comm') as f:
        name = f.read().strip()
    if name.startswith('dds.'):
        policies[name] = os.sched_getscheduler(int(tid))
print(json.dumps(policies), flush=True)
'''


def test_dds_housekeeping_threads_leave_the_process_scheduling_the_receivers_keep_it():
    """The profile's thread settings reach Fast DDS: in a process under a policy its threads
    inherit (SCHED_BATCH here, as a loop process's SCHED_FIFO, which the suite's namespace
    does not permit), the timed-events and asynchronous-sender threads run SCHED_OTHER and
    the threads that receive data keep the process's policy."""
    run = subprocess.run([sys.executable, '-c', THREAD_POLICIES], env=ros_env(),
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    policies = json.loads(run.stdout)
    housekeeping = {n: p for n, p in policies.items() if n.startswith(('dds.ev.', 'dds.asyn.'))}
    receivers = {n: p for n, p in policies.items() if n.startswith('dds.udp.')}
    assert housekeeping and receivers, policies
    assert set(housekeeping.values()) == {os.SCHED_OTHER}, policies
    assert set(receivers.values()) == {os.SCHED_BATCH}, policies
