# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The suite's lanes: every test module is in exactly one, named here (LANES).

- unit: the pure core, in this process (and short CLI processes): the edit loop's lane,
  `scripts/test -m unit` (the fast lane of CONTRIBUTING.md);
- lockstep: node graphs in simulated time only (separate processes, deterministic: a loaded
  machine makes them slower, never different);
- realtime: processes on the wall clock that must keep up: node graphs whose control loop
  does (swing-up, balance, the driver's cycle, lifecycle and watchdog), a recorder that
  must miss nothing of a 1 kHz graph (and the bags it leaves when killed or frozen), the
  scheduling, identification on the rig path;
- wallclock: processes on the wall clock judged on their messages, files and exit codes,
  with nothing that must keep up: launch faults and isolation, teardown, the transport and
  the wire bytes, the live view, the Dask cluster, the benchmarks' smoke runs;
- slow: long headless comparisons and the whole-tree checks (lint, colcon, the docs build,
  bootstrap, the BLAS kernels' identity): long, but no wall-clock floor.

`scripts/test` runs all five (CI): unit, lockstep and slow on every core first
(pytest-xdist), then wallclock on every core, then realtime one test at a time. A new
module must be placed here: collection fails otherwise, so no test falls outside every
lane.
"""

import os
import sys
from pathlib import Path

import pytest

# tests/node_processes.py is imported as a plain helper module by the graph tests.
sys.path.insert(0, str(Path(__file__).parent))

# Under pytest-xdist (scripts/test runs every lane but realtime on every core), each worker's DDS
# traffic gets a domain of its own, so that two tests' nodes never see each other.
_WORKER = os.environ.get('PYTEST_XDIST_WORKER', '')
if _WORKER.startswith('gw') and 'ROS_DOMAIN_ID' in os.environ:
    os.environ['ROS_DOMAIN_ID'] = str(
        (int(os.environ['ROS_DOMAIN_ID']) + int(_WORKER[2:])) % 100 + 1)

LANES = {
    'unit': (
        'test_assignments', 'test_bad_inputs', 'test_bag_analysis', 'test_bag_columns',
        'test_bag_format', 'test_bag_write_errors', 'test_cdr_codec',
        'test_compiled_loop', 'test_control_laws', 'test_driver_core', 'test_driver_nidaqmx',
        'test_driver_rig_check', 'test_ident_core', 'test_ident_motor', 'test_launch_plan',
        'test_linalg', 'test_live_core', 'test_loop_timing', 'test_online_model',
        'test_output_guard', 'test_package_graph', 'test_reference_pages', 'test_plant_effects',
        'test_plant_model', 'test_reference',
        'test_registry',
        'test_rig_control', 'test_scenarios', 'test_sensors', 'test_simulate_cli',
        'test_rig_losses', 'test_supervisor', 'test_sweep',
    ),
    'lockstep': (
        'test_bag_cli', 'test_graph_lockstep', 'test_ident_graph', 'test_launch_files',
    ),
    'realtime': (
        'test_bag_faults', 'test_bag_graph', 'test_driver_lifecycle', 'test_driver_node',
        'test_graph_rig', 'test_graph_sim', 'test_graph_watchdog', 'test_ident_rig',
        'test_launch_scheduling', 'test_runtime_scheduling',
    ),
    'wallclock': (
        'test_benchmarks', 'test_cdr_wire', 'test_launch_faults', 'test_launch_isolation',
        'test_live_graph', 'test_ros_args', 'test_runtime_lifecycle', 'test_sweep_cluster',
        'test_transport',
    ),
    'slow': (
        'test_bootstrap', 'test_colcon', 'test_docs', 'test_ident_compare',
        'test_kernel_identity', 'test_lint',
    ),
}
LANE_OF = {module: lane for lane, modules in LANES.items() for module in modules}


def pytest_configure(config):
    for lane in LANES:
        config.addinivalue_line('markers', f'{lane}: the {lane} lane (tests/conftest.py)')


def pytest_collection_modifyitems(config, items):
    unplaced = sorted({item.module.__name__ for item in items
                       if item.module.__name__ not in LANE_OF})
    if unplaced:
        raise pytest.UsageError(f'test modules in no lane: {", ".join(unplaced)}; add each to '
                                'LANES in tests/conftest.py')
    for item in items:
        item.add_marker(getattr(pytest.mark, LANE_OF[item.module.__name__]))
