# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The stack's nodes, each once: what it is called, where it lives, how it is started.

Everything that lists nodes takes them from NODES: the pre-start parameter checks
(rip_bringup.paramcheck), the parameter reference (rip_bringup.reference_pages), the launch
plans (rip_bringup.launch: NODE_SETS, EXPERIMENTS, the recorder and the live view). What
cannot import it is checked against it by the tests: the console scripts of the packages'
setup.cfg (`ros2 run PACKAGE EXECUTABLE`), the nodes of the launch XML, and each node
module's STAGE (tests/test_registry.py, tests/test_launch_files.py).

Not entries: the nodes that live inside a tool's own process (the player of `rip bag play`,
the live view's sampler).

A node module provides `main()` and, where it has parameters, SPECS (rip_core.params); a node
of the loop also STAGE (rip_core.scheduling.LoopStage: how far below the loop's priority it
runs), and a composable one NODE, NAME and CONFIG_ERRORS (rip_bringup.compose).
To add a node: write its module, add its name to rip_msgs.names, its console script to its
package's setup.cfg, and an entry here (docs/how-to/add-a-node.md).
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass

from rip_msgs import names


@dataclass(frozen=True)
class NodeEntry:
    """One node of the stack."""

    name: str                  # in /rip (rip_msgs.names); also its log prefix
    module: str                # `python -m MODULE`
    executable: str            # its console script: `ros2 run PACKAGE EXECUTABLE`
    parameters: bool = True    # the module has a parameter table (SPECS)
    loop: bool = False         # a process of the loop: LoopScheduling parameters, STAGE
    clock_source: bool = False   # owns time (publishes /clock in lock-step)
    publishes: tuple[str, ...] = ()   # its topics a lock-step recording must not miss

    @property
    def package(self) -> str:
        """Return the ROS (and Python) package that installs the node."""
        return self.module.split('.')[0]

    def specs(self) -> dict:
        """Return {parameter: rip_core.params.ParamSpec} of the node (imports its module)."""
        if not self.parameters:
            return {}
        return dict(importlib.import_module(self.module).SPECS)


PLANT = NodeEntry(names.PLANT_NODE, 'rip_sim.plant_node', 'plant', loop=True,
                  clock_source=True)
REFERENCE = NodeEntry(names.REFERENCE_NODE, 'rip_controller.reference_node', 'reference',
                      loop=True, publishes=(names.REFERENCE,))
CONTROLLER = NodeEntry(names.CONTROLLER_NODE, 'rip_controller.controller_node', 'controller',
                       loop=True,
                       publishes=(names.TORQUE_CMD, names.MODE,
                                  *(names.diagnostic_topic(d) for d in names.DIAGNOSTICS)))
DRIVER = NodeEntry(names.DRIVER_NODE, 'rip_driver.driver_node', 'daq_driver')
IDENT_EXPERIMENT = NodeEntry(names.IDENT_EXPERIMENT_NODE, 'rip_ident.experiment_node',
                             'ident_experiment', loop=True,
                             publishes=(names.TORQUE_CMD, names.IDENT_PHASE))
LIVE = NodeEntry(names.LIVE_NODE, 'rip_live.live_node', 'live')
RECORDER = NodeEntry(names.RECORDER_NODE, 'rip_bag.recorder_node', 'recorder',
                     parameters=False)

# In the order of the parameter reference.
NODES = {entry.name: entry for entry in (CONTROLLER, REFERENCE, PLANT, DRIVER, LIVE,
                                         IDENT_EXPERIMENT, RECORDER)}
