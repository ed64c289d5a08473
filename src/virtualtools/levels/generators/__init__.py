"""Seeded, parameterised level templates (S3.2), one per module; ``registry()`` maps names to them.

Each template's ``generate(seed) -> Level`` is deterministic per seed and only returns levels
that pass the paper's filter (see :mod:`.base`).
"""

from __future__ import annotations

import difflib

from ...errors import VirtualToolsError
from . import basic, bridge, catapult, delivery, dominoes, shafts, table, topple, towers, unbox
from .base import GenerationFailed, Template

_MODULES = (basic, catapult, shafts, table, towers, unbox, bridge, dominoes, topple, delivery)


class UnknownTemplate(VirtualToolsError, KeyError):
    pass


def registry() -> dict[str, Template]:
    """Template name -> template: the paper's five (Basic, Catapult, Shafts, Table, Towers), then ours."""
    return {m.TEMPLATE.name: m.TEMPLATE for m in _MODULES}


def get(name: str) -> Template:
    reg = registry()
    if name in reg:
        return reg[name]
    close = difflib.get_close_matches(name, list(reg), n=1)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    raise UnknownTemplate(f"no level template {name!r}{hint} Known: {', '.join(reg)}")


__all__ = ["GenerationFailed", "Template", "UnknownTemplate", "get", "registry"]
