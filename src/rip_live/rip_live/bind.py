"""Where the view may listen: loopback unless remote access is asked for explicitly."""

from __future__ import annotations

import ipaddress

from rip_live.errors import BindRefused

DEFAULT_ADDRESS = '127.0.0.1'
DEFAULT_PORT = 8765   # Foxglove's usual WebSocket port


def is_loopback(address: str) -> bool:
    if address == 'localhost':
        return True
    try:
        return ipaddress.ip_address(address).is_loopback
    except ValueError:
        return False


def check_bind(address: str, allow_remote: bool) -> str | None:
    """
    Check a listening address: None for a loopback one.

    The warning to log for another one when allowed; BindRefused (one line) otherwise.
    """
    if is_loopback(address):
        return None
    if not allow_remote:
        raise BindRefused(f'the live view binds to loopback only; {address!r} is not loopback. '
                          'To serve other machines say so explicitly: rip launch ... --live '
                          f'--live-bind {address} (parameter allow_remote:=true)')
    return (f'live view listening on {address}, reachable from other machines: anyone who '
            'can connect sees the run (no authentication)')
