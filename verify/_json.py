"""Strict JSON reading: one reader for every JSON file that ``verify`` and ``mdoc`` read.

Python's :func:`json.loads` keeps the last of two equal keys (so a plan with
two ``robots`` entries would be judged on the second), recurses once per
nesting level (a few thousand ``[`` are a ``RecursionError``) and reads a file
of any size. :func:`loads` refuses a duplicate key, naming it, nesting deeper
than :data:`MAX_DEPTH` and text longer than :data:`MAX_BYTES`, each with a
one-line :class:`JSONInputError`. ``mdoc``'s YAML reader applies the same
limits (it imports them from here: ``verify`` never imports ``mdoc``).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

__all__ = ["MAX_BYTES", "MAX_DEPTH", "JSONInputError", "check_size", "loads"]

MAX_BYTES = 256 * 2**20
"""Largest input file read, in bytes (a plan of 32 robots x 4096 states is about 20 MB)."""

MAX_DEPTH = 64
"""Deepest nesting of lists and mappings read (plans and scenarios need fewer than 10 levels)."""


class JSONInputError(ValueError):
    """Text that is not strict JSON, or past a limit; the message is one line."""


def check_size(path: Path) -> None:
    """Raise :class:`JSONInputError` when the file at ``path`` is larger than :data:`MAX_BYTES`."""
    size = path.stat().st_size
    if size > MAX_BYTES:
        raise JSONInputError(f"is {size} bytes, more than the {MAX_BYTES} read")


def loads(text: str) -> Any:
    """Parse JSON text, refusing duplicate keys, deep nesting and oversized text.

    Raises:
      JSONInputError: ``"line L, column C: <problem>"``, ``"duplicate key 'k'"``,
        ``"nested more than 64 levels deep"`` or a size past :data:`MAX_BYTES`.
    """
    if len(text) > MAX_BYTES:
        raise JSONInputError(f"is {len(text)} characters, more than the {MAX_BYTES} read")
    try:
        data = json.loads(text, object_pairs_hook=_unique)
    except json.JSONDecodeError as e:
        raise JSONInputError(f"line {e.lineno}, column {e.colno}: {e.msg}") from None
    except RecursionError:
        raise JSONInputError(f"nested more than {MAX_DEPTH} levels deep") from None
    if _depth(data) > MAX_DEPTH:
        raise JSONInputError(f"nested more than {MAX_DEPTH} levels deep")
    return data


def _unique(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            raise JSONInputError(f"duplicate key {key!r}")
        out[key] = value
    return out


def _depth(value: Any) -> int:
    """Nesting depth of parsed JSON (a scalar is 0), without recursion."""
    deepest, stack = 0, [(value, 0)]
    while stack:
        item, level = stack.pop()
        if isinstance(item, dict | list):
            level += 1
            deepest = max(deepest, level)
            if level <= MAX_DEPTH:
                values = item.values() if isinstance(item, dict) else item
                stack.extend((v, level) for v in values)
    return deepest
