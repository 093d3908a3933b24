# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
YAML of a bag (metadata.yaml, QoS profiles, parameter dumps).

Parsed with libyaml where PyYAML has it: the pure-Python loader took a third of `rip bag
analyze`'s time on a 30 s bag.
"""

from __future__ import annotations

import yaml

_LOADER = getattr(yaml, 'CSafeLoader', yaml.SafeLoader)


def load_yaml(text: str):
    """yaml.safe_load(text), with the C loader when available (same results, same errors)."""
    return yaml.load(text, Loader=_LOADER)
