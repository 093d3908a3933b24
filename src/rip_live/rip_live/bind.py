# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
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


def check_bind(address: str, allow_remote: bool, tuning: bool = False,
               tuning_remote: bool = False, port: int = DEFAULT_PORT) -> str | None:
    """
    Check a listening address: None for a loopback one.

    The warning to log for another one when allowed; BindRefused (one line) otherwise.
    Tuning (`tuning`) on an address other machines reach needs its own second consent
    (`tuning_remote`): the protocol has no authentication, and a gain inside its range can
    still make the arm swing hard. `port` is the one the refusal's SSH line forwards (0, any
    free port: the default's place).
    """
    port = port or DEFAULT_PORT
    if is_loopback(address):
        return None
    if not allow_remote:
        raise BindRefused(f'the live view binds to loopback only; {address!r} is not loopback. '
                          'To serve other machines say so explicitly: rip launch ... --live '
                          f'--live-bind {address} (parameter allow_remote:=true)')
    if tuning and not tuning_remote:
        raise BindRefused(f'live tuning on {address} would let anyone who can reach the port '
                          'change the gains (no authentication). Keep the view on loopback and '
                          f'forward the port: ssh -L {port}:127.0.0.1:{port} '
                          f'user@rig-pc, then connect to ws://localhost:{port}; or '
                          'accept the risk with --live-params-remote (parameter '
                          'params_remote:=true)')
    return (f'live view listening on {address}, reachable from other machines: anyone who '
            'can connect sees the run (no authentication)'
            + ('; anyone can also change the controller\'s and the reference\'s parameters, '
               'each change is logged with the client\'s id' if tuning else ''))
