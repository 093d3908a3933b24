"""Parsing of NAME=VALUE assignments given on the command line (`--set`)."""

from __future__ import annotations

from rip_bringup.errors import UsageError


def parse_value(text: str):
    """Command-line text to bool, int, float or str, the way `ros2 param set` reads YAML scalars."""
    low = text.strip().lower()
    if low in ('true', 'false'):
        return low == 'true'
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def parse_assignments(items: list[str] | None) -> dict[str, object]:
    """['k3=20', 'type=sine'] -> {'k3': 20, 'type': 'sine'}; raises UsageError on a bad item."""
    result: dict[str, object] = {}
    for item in items or []:
        name, sep, value = item.partition('=')
        if not sep or not name.strip():
            raise UsageError(f'expected NAME=VALUE, got {item!r}')
        result[name.strip()] = parse_value(value.strip())
    return result
