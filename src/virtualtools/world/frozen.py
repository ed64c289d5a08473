"""Read-only JSON values, so that a :class:`~virtualtools.world.Level` can be a value.

``freeze`` turns parsed JSON into :class:`FrozenDict` (a ``dict`` that refuses edits, so JSON
encoders and ``isinstance(x, dict)`` still accept it) and :class:`FrozenList` (a ``tuple`` that
compares equal to the list it came from); ``thaw`` gives plain, fresh ``dict``/``list`` back.
``check_tree`` walks a JSON value without recursion and refuses what a level file may not
contain: nesting deeper than ``limits.MAX_DEPTH``, non-finite numbers, non-string keys.
"""

from __future__ import annotations

import math
from typing import Any

from ..errors import LevelError
from .limits import MAX_DEPTH


def _immutable(self, *args, **kwargs):
    raise TypeError(
        "levels are immutable: build a new one with Level.replace, with_object, with_meta, ... "
        "or edit a copy from Level.to_dict()"
    )


class FrozenDict(dict):
    """A ``dict`` whose contents cannot be changed (order kept, hashable when its values are)."""

    __slots__ = ()
    __setitem__ = __delitem__ = clear = pop = popitem = setdefault = update = __ior__ = _immutable

    def __hash__(self) -> int:  # type: ignore[override]
        return hash(frozenset(self.items()))

    def __reduce__(self):
        return (FrozenDict, (dict(self),))

    def __repr__(self) -> str:
        return f"FrozenDict({dict.__repr__(self)})"


class FrozenList(tuple):
    """A JSON list kept read-only; equal to a ``list`` with the same items."""

    __slots__ = ()

    def __eq__(self, other: object) -> bool:
        if isinstance(other, list):
            return len(self) == len(other) and all(a == b for a, b in zip(self, other, strict=True))
        return tuple.__eq__(self, other)

    def __ne__(self, other: object) -> bool:
        return not self == other

    __hash__ = tuple.__hash__

    def __repr__(self) -> str:  # shown in error messages as the file has it
        return repr(list(self))


def freeze(v: Any) -> Any:
    """A deep read-only copy of a JSON value (already frozen containers are kept as they are)."""
    if isinstance(v, FrozenDict | FrozenList):
        return v
    if isinstance(v, dict):
        return FrozenDict({k: freeze(x) for k, x in v.items()})
    if isinstance(v, list | tuple):
        return FrozenList(freeze(x) for x in v)
    return v


def thaw(v: Any) -> Any:
    """A deep, fresh, mutable copy: ``dict`` and ``list`` only (tuples become lists)."""
    if isinstance(v, dict):
        return {k: thaw(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [thaw(x) for x in v]
    return v


def check_tree(root: Any, file: str | None, field: str = "") -> None:
    """Refuse nesting deeper than MAX_DEPTH, non-finite numbers and non-string keys anywhere."""
    stack: list[tuple[Any, str, int]] = [(root, field, 0)]
    while stack:
        v, path, depth = stack.pop()
        if isinstance(v, float) and not math.isfinite(v):
            raise LevelError(f"expected a finite number, got {v!r}", path=file, field=path or None)
        if isinstance(v, dict | list | tuple):
            if depth >= MAX_DEPTH:
                raise LevelError(
                    f"nested more than {MAX_DEPTH} levels deep (limits.MAX_DEPTH)", path=file, field=path or None
                )
            items = v.items() if isinstance(v, dict) else enumerate(v)
            for k, x in items:
                if isinstance(v, dict) and not isinstance(k, str):
                    raise LevelError(f"expected string keys, got {k!r}", path=file, field=path or None)
                stack.append((x, f"{path}.{k}" if path else str(k), depth + 1))
