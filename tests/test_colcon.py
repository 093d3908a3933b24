# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""colcon builds the workspace as a ROS user builds it, and the install is usable.

colcon comes from the package registry (colcon-common-extensions, pinned in
requirements-ros-tools.txt) in the venv scripts/bootstrap makes for it (.venv/ros-tools).
The packages are ament_python: colcon-ros builds them with setuptools and writes the ament
index and package.xml itself, so no ament_package is needed. The build goes to a temporary
directory, with colcon's defaults and logs kept there too. About 11 s on 2 idle cores.
"""

import os
import subprocess
import sys
from pathlib import Path

from rip_bringup.launch import NODE_SETS

from test_launch_files import executables, launched_nodes

ROOT = Path(__file__).resolve().parent.parent
COLCON = ROOT / '.venv' / 'ros-tools' / 'bin' / 'colcon'
PACKAGES = sorted(p.parent.name for p in (ROOT / 'src').glob('*/package.xml'))


def test_colcon_build_installs_executables_launch_and_parameter_files(tmp_path):
    assert COLCON.is_file(), 'no colcon: run scripts/bootstrap (requirements-ros-tools.txt)'
    install = tmp_path / 'install'
    env = {k: v for k, v in os.environ.items() if k not in ('PYTHONPATH', 'AMENT_PREFIX_PATH')}
    env['COLCON_HOME'] = str(tmp_path / 'colcon-home')   # no user defaults
    build = subprocess.run(
        [str(COLCON), '--log-base', str(tmp_path / 'log'), 'build', '--base-paths',
         str(ROOT / 'src'), '--build-base', str(tmp_path / 'build'), '--install-base',
         str(install)], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)
    assert build.returncode == 0, build.stdout[-3000:] + build.stderr[-3000:]
    assert f'Summary: {len(PACKAGES)} packages finished' in build.stdout

    def share(package: str) -> Path:
        return install / package / 'share' / package

    for package in PACKAGES:
        assert (share(package) / 'package.xml').is_file()
        assert (install / package / 'share' / 'ament_index' / 'resource_index' / 'packages'
                / package).is_file()
    for package, exe in executables().values():   # where `ros2 run PACKAGE EXE` looks
        path = install / package / 'lib' / package / exe
        assert path.is_file() and os.access(path, os.X_OK), path
    for name in (*(f'launch/{s}.launch.xml' for s in NODE_SETS), 'params/sim.yaml',
                 'params/rig.yaml', 'params/paper_rig.yaml'):
        installed = share('rip_bringup') / name
        assert installed.read_bytes() == (ROOT / 'src' / 'rip_bringup' / name).read_bytes()
    assert (share('rip_live') / 'layouts' / 'rip.json').is_file()
    # the DDS transport's profile goes with its module (rip_core.transport.PROFILE)
    assert list(install.glob('rip_core/lib/python*/site-packages/rip_core/fastdds_loopback.xml'))
    # each installed launch file finds its executables and parameter files in the install
    for set_name in NODE_SETS:
        for package, exe, _, _, params in launched_nodes(
                share('rip_bringup') / 'launch' / f'{set_name}.launch.xml', share):
            assert (install / package / 'lib' / package / exe).is_file()
            files = [p for p in params if isinstance(p, Path)]   # not the (name, value) ones
            assert files and all(p.is_file() and install in p.parents for p in files)

    # a ROS user's shell: source the install, then the stack's Python imports from it and
    # `rip launch` takes its parameter files from share/rip_bringup/params
    probe = ('import rip_sim, rip_bringup.launch as l; print(rip_sim.__file__); '
             'print(l.params_dir())')
    used = subprocess.run(['bash', '-c', f'. "{install}/setup.sh" && "{sys.executable}" -c '
                           f'"{probe}"'], env=env, capture_output=True, text=True, timeout=60)
    assert used.returncode == 0, used.stderr
    module_file, params = used.stdout.split()
    assert Path(module_file).is_relative_to(install / 'rip_sim')
    assert Path(params) == share('rip_bringup') / 'params'
