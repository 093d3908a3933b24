# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""A plain Foxglove WebSocket client for the live-view tests, standard library only.

RFC 6455 by hand (handshake with the `foxglove.sdk.v1` subprotocol, unmasked server frames,
masked client frames, ping -> pong), the Foxglove WebSocket protocol's JSON operations and
its binary message-data frames (opcode 1: u32 subscription id, u64 log time, payload), and
a small protobuf reader that takes its field numbers from the schema the server advertises
(a FileDescriptorSet), so the test trusts neither the SDK's encoder nor hand-written
numbers.
"""

from __future__ import annotations

import base64
import json
import os
import socket
import struct
import time

SUBPROTOCOL = 'foxglove.sdk.v1'


class FoxgloveClient:
    def __init__(self, port: int, host: str = '127.0.0.1', timeout: float = 10.0) -> None:
        self.sock = socket.create_connection((host, port), timeout=timeout)
        key = base64.b64encode(os.urandom(16)).decode()
        self.sock.sendall((f'GET / HTTP/1.1\r\nHost: {host}:{port}\r\nUpgrade: websocket\r\n'
                           f'Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\n'
                           f'Sec-WebSocket-Version: 13\r\nSec-WebSocket-Protocol: {SUBPROTOCOL}'
                           '\r\n\r\n').encode())
        head = b''
        while b'\r\n\r\n' not in head:
            chunk = self.sock.recv(1)
            if not chunk:
                raise ConnectionError('closed during the handshake')
            head += chunk
        self.handshake = head.decode(errors='replace')
        if ' 101 ' not in self.handshake.split('\r\n')[0]:
            raise ConnectionError(self.handshake)
        self._next_id = 1

    def _read(self, n: int) -> bytes:
        out = b''
        while len(out) < n:
            chunk = self.sock.recv(n - len(out))
            if not chunk:
                raise ConnectionError('connection closed')
            out += chunk
        return out

    def _send_frame(self, opcode: int, payload: bytes) -> None:
        mask = os.urandom(4)
        n = len(payload)
        head = bytes([0x80 | opcode])
        if n < 126:
            head += bytes([0x80 | n])
        elif n < 65536:
            head += bytes([0x80 | 126]) + struct.pack('>H', n)
        else:
            head += bytes([0x80 | 127]) + struct.pack('>Q', n)
        self.sock.sendall(head + mask + bytes(b ^ mask[i % 4] for i, b in enumerate(payload)))

    def receive(self):
        """The next data message: a dict (text, JSON) or bytes (binary)."""
        parts, first_opcode = [], None
        while True:
            b0, b1 = self._read(2)
            opcode, n = b0 & 0x0F, b1 & 0x7F
            if n == 126:
                n = struct.unpack('>H', self._read(2))[0]
            elif n == 127:
                n = struct.unpack('>Q', self._read(8))[0]
            payload = self._read(n)
            if opcode == 0x9:
                self._send_frame(0xA, payload)
                continue
            if opcode == 0x8:
                raise ConnectionError('server closed the connection')
            if opcode in (0x1, 0x2):
                first_opcode = opcode
            if opcode == 0xA:
                continue
            parts.append(payload)
            if b0 & 0x80:
                data = b''.join(parts)
                return json.loads(data) if first_opcode == 0x1 else data

    def send(self, message: dict) -> None:
        self._send_frame(0x1, json.dumps(message).encode())

    def subscribe(self, channel_ids) -> dict[int, int]:
        """{subscription id: channel id}."""
        subs = {}
        for cid in channel_ids:
            subs[self._next_id] = cid
            self._next_id += 1
        self.send({'op': 'subscribe',
                   'subscriptions': [{'id': s, 'channelId': c} for s, c in subs.items()]})
        return subs

    def collect(self, seconds: float, until=None) -> list:
        """Every message received for `seconds` (or until `until(message)` is true, or the
        server closes the connection)."""
        out, deadline = [], time.monotonic() + seconds
        while time.monotonic() < deadline:
            self.sock.settimeout(max(0.01, deadline - time.monotonic()))
            try:
                m = self.receive()
            except (socket.timeout, TimeoutError, ConnectionError):
                break
            out.append(m)
            if until is not None and until(m):
                break
        return out

    def close(self) -> None:
        try:
            self._send_frame(0x8, b'')
        except OSError:
            pass
        self.sock.close()


def message_data(frame: bytes) -> tuple[int, int, bytes] | None:
    """(subscription id, log time ns, payload) of a binary message-data frame, else None."""
    if not frame or frame[0] != 0x01:
        return None
    sub, log_time = struct.unpack_from('<IQ', frame, 1)
    return sub, log_time, frame[13:]


# --- protobuf ------------------------------------------------------------------------

def _varint(data: bytes, i: int) -> tuple[int, int]:
    shift = value = 0
    while True:
        b = data[i]
        i += 1
        value |= (b & 0x7F) << shift
        shift += 7
        if not b & 0x80:
            return value, i


def wire_fields(data: bytes) -> list[tuple[int, int, object]]:
    """(field number, wire type, raw value) in order."""
    out, i = [], 0
    while i < len(data):
        key, i = _varint(data, i)
        number, wire = key >> 3, key & 7
        if wire == 0:
            value, i = _varint(data, i)
        elif wire == 1:
            value, i = data[i:i + 8], i + 8
        elif wire == 5:
            value, i = data[i:i + 4], i + 4
        elif wire == 2:
            n, i = _varint(data, i)
            value, i = data[i:i + n], i + n
        else:
            raise ValueError(f'wire type {wire} not supported')
        out.append((number, wire, value))
    return out


def descriptors(file_descriptor_set: bytes) -> dict[str, dict[int, tuple[str, int, str]]]:
    """{'.package.Message': {field number: (name, type, type_name)}} of a FileDescriptorSet
    (descriptor.proto: set.file = 1; file.package = 2, message_type = 4; message.name = 1,
    field = 2, nested_type = 3; field.name = 1, number = 3, type = 5, type_name = 6)."""
    out: dict = {}

    def message(data: bytes, scope: str) -> None:
        fields = wire_fields(data)
        name = next(v.decode() for n, _, v in fields if n == 1)
        table = out.setdefault(f'{scope}.{name}', {})
        for n, _, v in fields:
            if n == 2:
                f = {k: val for k, _, val in wire_fields(v)}
                table[f[3]] = (f[1].decode(), f[5], f.get(6, b'').decode())
            elif n == 3:
                message(v, f'{scope}.{name}')

    for n, _, file in wire_fields(file_descriptor_set):
        if n != 1:
            continue
        fields = wire_fields(file)
        package = next((v.decode() for k, _, v in fields if k == 2), '')
        for k, _, v in fields:
            if k == 4:
                message(v, f'.{package}' if package else '')
    return out


_DOUBLE, _FLOAT, _MESSAGE, _STRING = 1, 2, 11, 9


def decode(data: bytes, type_name: str, schema: dict) -> dict[str, list]:
    """{field name: [values]} (every field as a list, repeated or not)."""
    table = schema[type_name]
    out: dict[str, list] = {}
    for number, wire, raw in wire_fields(data):
        if number not in table:
            continue
        name, ftype, sub = table[number]
        if ftype == _MESSAGE:
            value = decode(raw, sub, schema)
        elif ftype == _DOUBLE:
            value = struct.unpack('<d', raw)[0]
        elif ftype == _FLOAT:
            value = struct.unpack('<f', raw)[0]
        elif ftype == _STRING:
            value = raw.decode()
        else:
            value = raw
        out.setdefault(name, []).append(value)
    return out
