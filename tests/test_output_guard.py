# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""The output guard (rip_driver.output_guard) in its own process, on the sim backend's card.

The sim backend's voltage log is the card's output register that outlives the driver: a
process opens the DAQ beside a guard, writes a voltage, and dies or stops; the register is
read from here. The node's own SIGKILL test is in test_driver_node.
"""

import signal
import subprocess
import sys
import time

import pytest

from rip_driver import output_guard
from rip_driver.daq import DaqConfig
from rip_driver.errors import OutputGuardError

DRIVER = '''
import os, signal, sys
from rip_driver.backends import make_daq
from rip_driver.daq import DaqConfig
from rip_driver.output_guard import OutputGuard
log, end = sys.argv[1], sys.argv[2]
config = DaqConfig(timing='software')
guard = OutputGuard('sim', config, log)
guard.start()
daq = make_daq('sim', config, voltage_log=log)
daq.open()
daq.write_voltage(2.5)
print('holding 2.5 V', flush=True)
if end == 'kill':
    os.kill(os.getpid(), signal.SIGKILL)
if end == 'stop':
    daq.close()
    guard.stop(safe=True)
if end == 'unsafe':          # the driver's own 0 V failed: the guard writes it
    guard.stop(safe=False)
'''


def run_driver(tmp_path, end):
    log = tmp_path / 'volts'
    proc = subprocess.run([sys.executable, '-c', DRIVER, str(log), end], capture_output=True,
                          text=True, timeout=60)
    assert 'holding 2.5 V' in proc.stdout, proc.stderr
    return proc, log


def volts(log):
    return float(log.read_text())


def test_sigkill_of_the_driver_leaves_the_card_at_zero_volts(tmp_path):
    proc, log = run_driver(tmp_path, 'kill')
    assert proc.returncode == -signal.SIGKILL
    # subprocess.run read the stderr to its end, which the guard shares: it has acted
    assert volts(log) == 0.0
    assert f'exited without its safe stop: wrote 0 V to the sim voltage log {log}' in proc.stderr


def test_an_orderly_stop_leaves_the_guard_quiet(tmp_path):
    proc, log = run_driver(tmp_path, 'stop')
    assert proc.returncode == 0 and volts(log) == 0.0
    assert 'output guard' not in proc.stderr


def test_a_stop_that_is_not_safe_makes_the_guard_write_zero_volts(tmp_path):
    proc, log = run_driver(tmp_path, 'unsafe')
    assert proc.returncode == 0 and volts(log) == 0.0
    assert 'output guard: the driver (pid ' in proc.stderr
    assert f'wrote 0 V to the sim voltage log {log}' in proc.stderr


def guard_process(*args):
    return subprocess.Popen([sys.executable, '-m', 'rip_driver.output_guard', *args],
                            stdin=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def test_a_guard_that_cannot_write_zero_volts_says_to_switch_the_amplifier_off(tmp_path):
    for args, reason in (
            (['--backend', 'sim', '--voltage-log', str(tmp_path / 'no' / 'volts')],
             'cannot open the sim voltage log'),
            (['--backend', 'nidaqmx'], 'NI-DAQmx driver not found')):
        guard = guard_process(*args, '--motor-output', 'Dev1/ao0', '--output-range', '10',
                              '--driver-pid', '4711')
        _, err = guard.communicate('', timeout=60)          # the pipe closes: no "safe"
        assert guard.returncode == 2
        assert err.startswith('output guard: the driver (pid 4711) exited without its safe '
                              'stop, and 0 V could not be written: ')
        assert reason in err and err.strip().endswith('switch the amplifier off')


def test_the_guard_ignores_sigint_while_it_waits(tmp_path):
    log = tmp_path / 'volts'
    log.write_text('1.0\n')
    guard = guard_process('--backend', 'sim', '--voltage-log', str(log), '--motor-output',
                          'Dev1/ao0', '--output-range', '10')
    time.sleep(1.0)                           # past its start-up: the handler is installed
    guard.send_signal(signal.SIGINT)
    time.sleep(0.2)
    assert guard.poll() is None
    guard.communicate('', timeout=60)
    assert guard.returncode == 0 and volts(log) == 0.0


def test_a_guard_that_does_not_come_up_stops_the_start(monkeypatch):
    monkeypatch.setattr(output_guard.sys, 'executable', '/bin/false')
    with pytest.raises(OutputGuardError, match=r'the output guard did not start \(it exited '
                                               r'with code 1\): the DAQ is not opened'):
        output_guard.OutputGuard('sim', DaqConfig()).start()
