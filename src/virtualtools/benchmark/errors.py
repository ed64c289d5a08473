"""The benchmark's errors, in a module of their own so that scoring and verification share them
without importing each other."""

from __future__ import annotations

from ..errors import VirtualToolsError


class LogError(VirtualToolsError, ValueError):
    """An attempt log is malformed or does not fit its setup; the message names file and row."""
