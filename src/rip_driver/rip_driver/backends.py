# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""The DAQ backends by name: the one place that knows them all (interface: rip_driver.daq)."""

from __future__ import annotations

from rip_driver.daq import DaqBackend, DaqConfig
from rip_driver.errors import DriverParameterError

BACKENDS = ('sim', 'nidaqmx')


def make_daq(backend: str, config: DaqConfig, **options) -> DaqBackend:
    """
    Return the backend named `backend` ('sim' or 'nidaqmx'), not yet opened.

    `options` go to the backend's constructor: rip_driver.sim_daq.SimOptions fields for
    'sim', `task_factory`/`system_factory` (test stand-ins) for 'nidaqmx'.
    """
    if backend == 'sim':
        from rip_driver.sim_daq import SimOptions, SimulatedDaq
        return SimulatedDaq(config, SimOptions(**options))
    if backend == 'nidaqmx':
        from rip_driver.nidaqmx_daq import NidaqmxDaq
        return NidaqmxDaq(config, **options)
    raise DriverParameterError(f'unknown backend {backend!r}; known: {", ".join(BACKENDS)}')


def read_output_loopback(backend: str, config: DaqConfig, voltage_log: str = '') -> float:
    """
    Read the motor output's voltage on its loopback, with no DAQ open [V].

    'nidaqmx': one read of `config.loopback_input` (an AI wired to the motor output);
    'sim': the card's output register, the voltage log.
    """
    if backend == 'sim':
        from rip_driver.voltage_log import read_voltage_log
        return read_voltage_log(voltage_log)
    from rip_driver.nidaqmx_daq import read_loopback
    return read_loopback(config)
