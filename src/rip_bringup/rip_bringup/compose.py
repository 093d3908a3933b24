# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Several nodes of a set in one process and one executor: `rip launch sim --compose`.

    python -m rip_bringup.compose MODULE [MODULE ...] --ros-args --params-file FILE ...

Each MODULE (rip_sim.plant_node, rip_controller.reference_node, ...) names its node class,
its node's name and the exceptions by which the node refuses its configuration (NODE, NAME,
CONFIG_ERRORS) and its place in the loop (STAGE). The process is one of the loop's,
scheduled by the first node's LoopScheduling parameters at its stage (rip_core.runtime). The
nodes keep their names, topics, services and parameters; one executor spins them in one
thread (rip_core.runtime.spin_nodes), so their callbacks never run at the same time, as in
the headless loop. Their messages still go through DDS, which delivers between the
participant's own endpoints in the process (no transport, no context switch between
processes). Per-node parameters come from params files (sections by node name): a `-p` on
the command line would set the parameter of every node of the process.
"""

from __future__ import annotations

import importlib
import sys

from rip_core.runtime import spin_nodes

PROCESS = 'compose'


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    modules = argv[:argv.index('--ros-args')] if '--ros-args' in argv else argv
    if not modules:
        print(f'{PROCESS}: name the node modules to compose', file=sys.stderr)
        return 2
    loaded = [importlib.import_module(module) for module in modules]
    errors = tuple(dict.fromkeys(e for module in loaded for e in module.CONFIG_ERRORS))
    return spin_nodes(PROCESS, [module.NODE for module in loaded], errors,
                      scheduled_by=loaded[0].NAME, stage=loaded[0].STAGE)


if __name__ == '__main__':
    raise SystemExit(main())
