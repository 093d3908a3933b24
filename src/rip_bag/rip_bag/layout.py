# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Where a bag's files are: the rosbag2 directory layout, and resolving what a user names.

A bag is a directory NAME holding:
  NAME_0.mcap     the MCAP file (rip writes one file per bag; split bags are not supported)
  metadata.yaml   rosbag2 metadata, version 9, written when the recording closes

A user may name either the directory or its .mcap file. New bags go under DEFAULT_ROOT
(relative to the working directory) as rip_YYYY_MM_DD-HH_MM_SS unless given a path.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import yaml

from rip_bag.errors import BagError, BagExistsError, BagNotFoundError
from rip_bag.yamlio import load_yaml

DEFAULT_ROOT = Path('bags')
METADATA_FILE = 'metadata.yaml'


@dataclass(frozen=True)
class BagPaths:
    directory: Path
    mcap: Path

    @property
    def metadata(self) -> Path:
        return self.directory / METADATA_FILE


def default_name(now_s: float | None = None) -> str:
    """rip_YYYY_MM_DD-HH_MM_SS in local time (the rosbag2 naming, with a rip prefix)."""
    return time.strftime('rip_%Y_%m_%d-%H_%M_%S', time.localtime(now_s))


def new_bag(output: str | Path | None) -> BagPaths:
    """Paths of a bag to be written; BagExistsError if the directory exists and is not empty."""
    directory = Path(output) if output else DEFAULT_ROOT / default_name()
    if directory.exists() and (not directory.is_dir() or any(directory.iterdir())):
        raise BagExistsError(f'{directory} already exists; choose another output with -o')
    return BagPaths(directory, directory / f'{directory.name}_0.mcap')


def resolve(path: str | Path) -> BagPaths:
    """
    Return the bag a user named.

    A bag directory or an .mcap file (whose directory is the bag).
    """
    path = Path(path)
    if not path.exists():
        raise BagNotFoundError(f'no such bag: {path}')
    if path.is_file():
        return BagPaths(path.parent, path)
    listed = _listed_files(path / METADATA_FILE)
    if listed:
        if len(listed) > 1:
            raise BagError(f'{path} is a split bag ({len(listed)} files); '
                           'rip reads single-file bags')
        mcap = path / listed[0]
        if not mcap.is_file():
            raise BagNotFoundError(f'{path}: {METADATA_FILE} lists {listed[0]}, which is missing')
        return BagPaths(path, mcap)
    found = sorted(path.glob('*.mcap'))
    if not found:
        raise BagNotFoundError(f'{path} holds no .mcap file')
    if len(found) > 1:
        raise BagError(f'{path} holds {len(found)} .mcap files and no {METADATA_FILE}; '
                       'name the file to use')
    return BagPaths(path, found[0])


def _listed_files(metadata: Path) -> list[str]:
    """
    Return the files metadata.yaml lists.

    None if it is missing or unreadable (the .mcap decides).
    """
    try:
        info = load_yaml(metadata.read_text())['rosbag2_bagfile_information']
        return [str(p) for p in info['relative_file_paths']]
    except (OSError, yaml.YAMLError, KeyError, TypeError):
        return []
