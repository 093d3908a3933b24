# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""The node registry (rip_bringup.registry) against what cannot import it.

Each entry's module exists and provides what its entry says: main(), SPECS where it has
parameters, STAGE where it is one of the loop's; its executable is the console script its
package installs for module:main; its name is one of rip_msgs.names. The lists that
derive from it (the pre-start checks, the parameter reference, the launch plans) hold
every node and only those.
The params files the stack ships hold only what differs from the code defaults, so a
changed default takes effect.
"""

import configparser
import importlib
from pathlib import Path

import pytest
import yaml

from rip_bringup import launch, paramcheck
from rip_bringup.registry import NODES
from rip_core.ros_args import flatten
from rip_core.scheduling import LoopStage
from rip_msgs import names

ROOT = Path(__file__).resolve().parent.parent


def console_scripts(package: str) -> dict[str, str]:
    """{executable: module:function} of a package's setup.cfg."""
    config = configparser.ConfigParser()
    config.read(ROOT / 'src' / package / 'setup.cfg')
    text = config.get('options.entry_points', 'console_scripts', fallback='')
    pairs = (line.split('=', 1) for line in text.strip().splitlines() if '=' in line)
    return {k.strip(): v.strip() for k, v in pairs}


@pytest.mark.parametrize('name', list(NODES))
def test_each_entry_matches_its_module_and_its_package(name):
    entry = NODES[name]
    module = importlib.import_module(entry.module)
    assert callable(module.main)
    assert hasattr(module, 'SPECS') is entry.parameters
    stage = getattr(module, 'STAGE', None)
    assert (stage is not None) is entry.loop, f'{entry.module}.STAGE is {stage!r}'
    assert stage is None or isinstance(stage, LoopStage)
    assert console_scripts(entry.package).get(entry.executable) == f'{entry.module}:main'
    assert (ROOT / 'src' / entry.package / 'package.xml').is_file()


def test_the_registry_names_every_node_name_and_the_derived_lists_follow():
    # not entries: the nodes that live inside a tool's own process
    in_tools = {names.PLAYER_NODE, names.LIVE_SAMPLER_NODE}   # `rip bag play`, the view's
    node_names = {v for k, v in vars(names).items() if k.endswith('_NODE')}
    assert set(NODES) == node_names - in_tools
    assert all(paramcheck.short_name(f'/rip/{n}') == n for n in NODES)
    in_sets = {e.name for s in launch.NODE_SETS.values() for e in s.nodes}
    in_sets |= {e.name for es in launch.EXPERIMENTS.values() for e in es}
    assert in_sets | {names.LIVE_NODE, names.RECORDER_NODE} == set(NODES)


def test_every_console_script_of_a_node_is_in_the_registry():
    modules = {e.module for e in NODES.values()}
    for package in sorted(p.parent.name for p in ROOT.glob('src/*/setup.cfg')):
        for executable, target in console_scripts(package).items():
            module = target.split(':')[0]
            if module.endswith('_node'):
                assert module in modules, f'{package}/{executable} ({module}) not registered'


def equal(value, default) -> bool:
    """A params file's value against a code default, as the node would compare them."""
    if isinstance(default, (tuple, list)):
        return isinstance(value, list) and len(value) == len(default) and all(
            equal(v, d) for v, d in zip(value, default))
    if isinstance(default, float) and isinstance(value, int) and not isinstance(value, bool):
        return float(value) == default   # widened by the node
    return type(value) is type(default) and value == default


@pytest.mark.parametrize('path', sorted((ROOT / 'src' / 'rip_bringup' / 'params').glob('*.yaml')),
                         ids=lambda p: p.name)
def test_a_shipped_params_file_holds_only_what_differs_from_the_defaults(path):
    document = yaml.safe_load(path.read_text())
    restated = []
    for key, section in document.items():
        node = paramcheck.short_name(key)
        specs = NODES[node].specs()
        for name, value in flatten(section['ros__parameters'] or {}).items():
            assert name in specs, f'{path.name}: {node}.{name} is no parameter of the node'
            if equal(value, specs[name].default):
                restated.append(f'{node}.{name}: {value!r}')
    assert not restated, f'{path.name} restates code defaults: {restated}'
