# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Run facts a recording keeps (MCAP metadata records), so a bag explains itself later.

'rip_run' (one, written when recording starts), all values strings:
    start_time_ns, start_time (local ISO 8601), hostname, command (shell-quoted argv),
    git_revision (of the source tree rip_bag runs from: commit hash, '+dirty' if it has
    uncommitted changes; 'rip_bag <version> (installed)' outside a git checkout),
    python, ros_domain_id, ros_automatic_discovery_range, rmw_implementation

'rip_params' (one per /rip node, once its parameter services answer):
    node (full name), time_ns (when fetched), parameters: YAML in the `ros2 param dump`
    form {node: {ros__parameters: {name: value}}} - or error: why there is none.
Later changes are in the recorded /parameter_events.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

import yaml

# subprocess, socket, platform, shlex and importlib.metadata are imported by the functions
# that collect the run facts: analysis imports this module for PARAMS_RECORD, and these
# imports were a sixth of `rip bag analyze`'s start-up (benchmarks/bag_analyze.py).

RUN_RECORD = 'rip_run'
PARAMS_RECORD = 'rip_params'
_GIT_TIMEOUT_S = 2.0


def source_revision(directory: Path | None = None) -> str:
    """Return the git commit of `directory` (default: this package's source), '+dirty' too."""
    import subprocess
    from importlib.metadata import PackageNotFoundError, version
    directory = directory or Path(__file__).resolve().parent
    try:
        rev = _git(directory, 'rev-parse', 'HEAD')
        dirty = _git(directory, 'status', '--porcelain', '--untracked-files=no')
    except (OSError, subprocess.SubprocessError):
        try:
            return f"rip_bag {version('rip_bag')} (installed)"
        except PackageNotFoundError:
            return 'unknown'
    return rev + ('+dirty' if dirty else '')


def _git(directory: Path, *args: str) -> str:
    import subprocess
    done = subprocess.run(['git', '-C', str(directory), *args], capture_output=True, text=True,
                          timeout=_GIT_TIMEOUT_S, check=True)
    return done.stdout.strip()


def run_record(start_ns: int) -> dict[str, str]:
    """Return the 'rip_run' record (see the module doc) of a recording started at start_ns."""
    import platform
    import shlex
    import socket
    return {
        'start_time_ns': str(start_ns),
        'start_time': time.strftime('%Y-%m-%dT%H:%M:%S%z', time.localtime(start_ns // 10**9)),
        'hostname': socket.gethostname(),
        'command': shlex.join(sys.orig_argv),
        'git_revision': source_revision(),
        'python': platform.python_version(),
        'ros_domain_id': os.environ.get('ROS_DOMAIN_ID', '0'),
        'ros_automatic_discovery_range': os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE', ''),
        'rmw_implementation': os.environ.get('RMW_IMPLEMENTATION', 'rmw_fastrtps_cpp'),
    }


def params_record(node: str, parameters: dict | None, error: str = '') -> dict[str, str]:
    """
    Return a 'rip_params' record for one node.

    Its parameters, or the error that prevented it.
    """
    record = {'node': node, 'time_ns': str(time.time_ns())}
    if parameters is None:
        record['error'] = error
    else:
        record['parameters'] = yaml.safe_dump({node: {'ros__parameters': parameters}},
                                              sort_keys=True)
    return record
