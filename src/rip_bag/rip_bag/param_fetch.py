# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
ParameterFetcher: every parameter of other nodes, once each, through their standard services.

For a node N: wait until N/list_parameters and N/get_parameters are available, list all
names (recursive), get their values. Non-blocking: request() starts it, poll() - called
from the recorder's loop - advances the requests whose replies arrived and returns the
finished ones; the replies themselves are taken by an executor spinning the node in
another thread. A node that does not answer within `timeout_s` is asked again, up to
`attempts` times (a node busy starting - compiling its kernels on a loaded machine - answers
late); then it finishes with an error instead of values.
"""

from __future__ import annotations

import time

from rcl_interfaces.srv import GetParameters, ListParameters
from rclpy.parameter import parameter_value_to_python


class _Request:
    def __init__(self, node, target: str, deadline: float, attempts: int = 1) -> None:
        self.target = target
        self.deadline = deadline
        self.attempts = attempts
        self.list_client = node.create_client(ListParameters, f'{target}/list_parameters')
        self.get_client = node.create_client(GetParameters, f'{target}/get_parameters')
        self.future = None
        self.names: list[str] = []


class ParameterFetcher:
    """Fetches parameters of named nodes; results as (node, {name: value} | None, error)."""

    def __init__(self, node, timeout_s: float = 10.0, attempts: int = 6) -> None:
        self._node = node
        self._timeout_s = timeout_s
        self._attempts = attempts
        self._pending: list[_Request] = []

    @property
    def busy(self) -> bool:
        """Whether a request is still unfinished."""
        return bool(self._pending)

    def request(self, target: str) -> None:
        """Start fetching the parameters of the node with full name `target`."""
        self._pending.append(_Request(self._node, target, time.monotonic() + self._timeout_s))

    def poll(self) -> list[tuple[str, dict | None, str]]:
        """Advance every request; return those finished since the last call."""
        finished, still = [], []
        for req in self._pending:
            result = self._advance(req)
            if result is None and time.monotonic() > req.deadline:
                if req.attempts < self._attempts:   # a node busy starting answers late
                    self._node.destroy_client(req.list_client)
                    self._node.destroy_client(req.get_client)
                    req = _Request(self._node, req.target, time.monotonic() + self._timeout_s,
                                   req.attempts + 1)
                    still.append(req)
                    continue
                result = (req.target, None, f'no answer within {self._timeout_s:g} s, '
                          f'{req.attempts} times')
            if result is None:
                still.append(req)
            else:
                self._node.destroy_client(req.list_client)
                self._node.destroy_client(req.get_client)
                finished.append(result)
        self._pending = still
        return finished

    def close(self) -> list[tuple[str, dict | None, str]]:
        """Give up on the unfinished requests; return them as errors."""
        for req in self._pending:
            req.deadline = 0.0
            req.attempts = self._attempts
        return self.poll()

    def _advance(self, req: _Request):
        if req.future is None:
            if req.list_client.service_is_ready() and req.get_client.service_is_ready():
                req.future = req.list_client.call_async(ListParameters.Request())
            return None
        if not req.future.done():
            return None
        if req.future.exception() is not None:
            return req.target, None, f'service call failed: {req.future.exception()}'
        response = req.future.result()
        if isinstance(response, ListParameters.Response):
            req.names = list(response.result.names)
            req.future = req.get_client.call_async(GetParameters.Request(names=req.names))
            return None
        values = [parameter_value_to_python(v) for v in response.values]
        return req.target, dict(zip(req.names, values)), ''
