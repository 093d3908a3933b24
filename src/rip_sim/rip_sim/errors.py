"""Exceptions of rip_sim: one root, specific subclasses."""


class RipSimError(Exception):
    """Root of every error raised by rip_sim."""


class ParameterError(RipSimError, ValueError):
    """A plant or sensor parameter is out of its valid range."""
