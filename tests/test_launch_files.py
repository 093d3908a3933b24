# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""The ROS launch files (src/rip_bringup/launch/*.launch.xml) start what `rip launch` starts.

One node set, two frontends: each file must start the nodes of its set in
rip_bringup.launch.NODE_SETS (package, executable, node name, namespace) with the parameter
file that `rip launch SET` passes, no parameter of its own but the loop's scheduling (its
arguments default to rip_core.scheduling.LoopScheduling's, what a real-time `rip launch`
leaves the loop nodes to apply), and end the launch when any of them ends
(on_exit="shutdown"), as `rip launch` stops its set. ROS's `launch` is not
installable here, so the XML is read with xml.etree, resolving the two substitutions the
files use ($(var NAME) from the <arg> defaults, $(find-pkg-share PKG)) as launch_xml would.
"""

import argparse
import configparser
import re
import xml.etree.ElementTree as ET
from importlib.metadata import entry_points
from pathlib import Path

import pytest

from rip_bringup.launch import NODE_SETS, plan
from rip_core.scheduling import LoopScheduling
from rip_msgs import names

ROOT = Path(__file__).resolve().parent.parent
LAUNCH_DIR = ROOT / 'src' / 'rip_bringup' / 'launch'
SUBSTITUTION = re.compile(r'\$\((\S+) ([^)]+)\)')


def launch_args(set_name: str) -> argparse.Namespace:
    """The parsed arguments of a plain `rip launch SET`."""
    return argparse.Namespace(set=set_name, params=None, duration=None, lockstep=False,
                              assignments=None, record=None, backend=None)


def executables() -> dict[str, tuple[str, str]]:
    """{node module: (package, executable)} from the console scripts the packages install
    (setup.cfg entry_points; colcon puts them at lib/<package>/<executable>)."""
    out = {}
    for ep in entry_points(group='console_scripts'):
        module, _, function = ep.value.partition(':')
        package = module.split('.')[0]
        if function == 'main' and (ROOT / 'src' / package / 'package.xml').is_file():
            out[module] = (package, ep.name)
    return out


def source_share(package: str) -> Path:
    """A package's source directory, which holds launch/ and params/ as share/<package> does."""
    return ROOT / 'src' / package


def resolve(text: str, variables: dict[str, str], share) -> str:
    """The value of an attribute: $(var NAME) and $(find-pkg-share PKG) replaced."""
    def one(match):
        kind, value = match.group(1), match.group(2)
        if kind == 'var':
            return variables[value]
        if kind == 'find-pkg-share':
            return str(share(value))
        raise AssertionError(f'substitution $({kind} ...) not understood by this test')
    return SUBSTITUTION.sub(one, text)


def launched_nodes(path: Path, share=source_share) -> list[tuple[str, str, str, str, tuple]]:
    """(package, executable, name, namespace, parameters) for every <node> of a launch file;
    parameters are the resolved paths of <param from=FILE> and (name, value) of the others;
    share(package) is where $(find-pkg-share package) points."""
    root = ET.parse(path).getroot()
    assert root.tag == 'launch'
    variables: dict[str, str] = {}
    nodes = []
    for element in root:
        if element.tag == 'arg':
            variables[element.get('name')] = resolve(element.get('default'), variables, share)
        elif element.tag == 'node':
            assert all(p.tag == 'param' for p in element), f'{path.name}: only <param> compared'
            params = tuple(Path(resolve(p.get('from'), variables, share)) if p.get('from')
                           else (p.get('name'), resolve(p.get('value'), variables, share))
                           for p in element)
            assert element.get('on_exit') == 'shutdown', (
                f'{path.name}: {element.get("name")} must end the launch when it ends, as in '
                '`rip launch`')
            nodes.append((element.get('pkg'), element.get('exec'), element.get('name'),
                          element.get('namespace'), params))
        else:
            raise AssertionError(f'{path.name}: <{element.tag}> is not compared with the plan')
    return nodes


@pytest.mark.parametrize('set_name', sorted(NODE_SETS))
def test_each_launch_file_starts_the_nodes_of_rip_launch(set_name):
    nodes, params_file, parameters, node_args = plan(launch_args(set_name))
    managed = NODE_SETS[set_name].managed   # walked by rip launch, by itself under ros2 launch
    assert parameters.pop(managed, {}) == ({'autostart': False} if managed else {})
    assert not any(parameters.values()) and not node_args   # nothing beyond the file
    scripts = executables()
    scheduling = tuple((k, str(v)) for k, v in LoopScheduling().as_parameters().items())
    expected = [(*scripts[spec.module], spec.name, names.NAMESPACE,
                 (params_file, *(scheduling if spec.loop else ()))) for spec in nodes]
    assert launched_nodes(LAUNCH_DIR / f'{set_name}.launch.xml') == expected


def test_every_launch_file_is_a_node_set_and_is_installed():
    assert sorted(p.name for p in LAUNCH_DIR.glob('*.launch.xml')) == \
        sorted(f'{name}.launch.xml' for name in NODE_SETS)
    setup = configparser.ConfigParser()
    setup.read(LAUNCH_DIR.parent / 'setup.cfg')
    assert setup['options.data_files']['share/rip_bringup/launch'] == 'launch/*.launch.xml'
