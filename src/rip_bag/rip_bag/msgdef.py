# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Message types by name: full definitions in the rosbag2 form, and their Python classes.

This is the text a bag stores as a schema (encoding 'ros2msg'), so a reader needs nothing
installed to decode the messages. For a type T it is the text of T's .msg file, then for
every message type T depends on (transitively, each once, in order of first use):

    ================================================================================
    MSG: pkg/Type
    <text of pkg/msg/Type.msg>

(80 '=' characters). Dependencies are named pkg/Type, the top type pkg/msg/Type, as rosbag2
and the MCAP ros2 profile do.

The .msg files are found under <prefix>/share/<pkg>/msg/ for every prefix on
AMENT_PREFIX_PATH and the running Python's prefix (where the PyPI ROS wheels install them).
"""

from __future__ import annotations

import importlib
import os
import sys
from functools import lru_cache
from pathlib import Path

from rip_bag.errors import SchemaNotFoundError, UnknownTypeError

SEPARATOR = '=' * 80
PRIMITIVE_TYPES = frozenset((
    'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16',
    'int32', 'uint32', 'int64', 'uint64', 'string', 'wstring'))


def split_type(type_name: str) -> tuple[str, str]:
    """'pkg/msg/Type' or 'pkg/Type' -> ('pkg', 'Type')."""
    parts = type_name.split('/')
    if len(parts) not in (2, 3) or (len(parts) == 3 and parts[1] != 'msg') or not all(parts):
        raise SchemaNotFoundError(f'{type_name!r} is not a message type name (pkg/msg/Type)')
    return parts[0], parts[-1]


def share_directories() -> list[Path]:
    """<prefix>/share for each AMENT_PREFIX_PATH entry, then for sys.prefix."""
    prefixes = [p for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]
    prefixes.append(sys.prefix)
    return [Path(p) / 'share' for p in dict.fromkeys(prefixes)]


def msg_file(package: str, name: str) -> Path:
    """Return the installed <package>/msg/<name>.msg; SchemaNotFoundError names where it looked."""
    shares = share_directories()
    for share in shares:
        candidate = share / package / 'msg' / f'{name}.msg'
        if candidate.is_file():
            return candidate
    raise SchemaNotFoundError(
        f'no {package}/msg/{name}.msg under {", ".join(str(s) for s in shares)}')


def field_types(text: str, package: str) -> list[tuple[str, str]]:
    """
    (pkg, Type) of every non-primitive field of a .msg text, in order.

    A field line is `TYPE NAME [DEFAULT]` (constants, `TYPE NAME=VALUE`, are always
    primitive); TYPE may carry an array suffix ([], [N], [<=N]) or a string bound (<=N); a
    bare Type refers to the same package.
    """
    found = []
    for line in text.splitlines():
        line = line.split('#', 1)[0].strip()
        if not line:
            continue
        base = line.split()[0].split('[', 1)[0].split('<=', 1)[0]
        if base in PRIMITIVE_TYPES:
            continue
        found.append(split_type(base) if '/' in base else (package, base))
    return found


@lru_cache(maxsize=None)
def _msg_text(package: str, name: str) -> str:
    return msg_file(package, name).read_text().rstrip('\n')


def message_definition(type_name: str) -> str:
    """Return the full definition of `type_name` (pkg/msg/Type) with its dependencies, as above."""
    package, name = split_type(type_name)
    parts = [_msg_text(package, name)]
    seen = {(package, name)}
    pending = field_types(parts[0], package)
    while pending:
        dep = pending.pop(0)
        if dep in seen:
            continue
        seen.add(dep)
        text = _msg_text(*dep)
        parts.append(f'{SEPARATOR}\nMSG: {dep[0]}/{dep[1]}\n{text}')
        pending[:0] = field_types(text, dep[0])
    return '\n'.join(parts) + '\n'


@lru_cache(maxsize=None)
def message_class(type_name: str) -> type:
    """
    Return the Python class of pkg/msg/Type (imports pkg.msg).

    UnknownTypeError if not installed.
    """
    parts = type_name.split('/')
    if len(parts) != 3:
        raise UnknownTypeError(f'{type_name!r} is not a message type name (pkg/msg/Type)')
    try:
        return getattr(importlib.import_module(f'{parts[0]}.{parts[1]}'), parts[2])
    except (ImportError, AttributeError):
        raise UnknownTypeError(f'message type {type_name} is not installed here') from None
