"""The one error hierarchy of virtualtools: every error a file, request or user can trigger."""

from __future__ import annotations


class VirtualToolsError(Exception):
    """Base class of every error virtualtools raises on purpose."""


class LevelError(VirtualToolsError, ValueError):
    """A level file or dict is malformed. The message names the file and the field path."""

    def __init__(self, message: str, *, path: str | None = None, field: str | None = None):
        self.path = path
        self.field = field
        self.reason = message  # the message without the file and field in front
        where = f"{path}: " if path else ""
        at = f"{field}: " if field else ""
        super().__init__(f"{where}{at}{message}")


class PlacementError(VirtualToolsError, ValueError):
    """A placement request is malformed (unknown tool, position that is not two numbers)."""


class EngineError(VirtualToolsError, RuntimeError):
    """The JavaScript core failed or could not be started."""


class DependencyNotInstalled(VirtualToolsError, ImportError):
    """An optional dependency is missing; the message names the pip extra that brings it."""
