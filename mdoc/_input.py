"""Reading input files: YAML or JSON, with one-line errors that say where a file is malformed.

Every scenario, map and dynobench instance file goes through :func:`read_yaml`
(and the built-in maps through :func:`parse`), which is stricter than
``yaml.safe_load`` and ``json.loads`` where their leniency gives a wrong
answer or no answer:

- a key given twice in one mapping is refused, naming it (both libraries keep
  the last silently, so a second ``robots:`` would drop the first list);
- nesting deeper than ``verify._json.MAX_DEPTH`` levels, files larger than
  ``verify._json.MAX_BYTES``, a YAML alias that refers to a node containing it,
  and aliases that expand the document by more than :data:`MAX_ALIAS_NODES`
  values are refused (a few hundred bytes of nested aliases expand to billions
  of values, which every later walk over the data would visit);
- YAML numbers in exponent notation without a dot (``1e-3``, which YAML 1.1
  reads as a string) are numbers.

JSON is read by ``verify``'s strict reader, the one plan files are read with.
"""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Any

import yaml

from mdoc.errors import InvalidInputError
from verify._json import MAX_DEPTH, JSONInputError, check_size, loads

__all__ = ["MAX_ALIAS_NODES", "parse", "read_yaml"]

MAX_ALIAS_NODES = 100_000
"""Most values that YAML aliases may add to a document, beyond those written out."""


def read_yaml(path: str | os.PathLike, what: str = "scenario") -> Any:
    """Parse a YAML or JSON file (by suffix: ``.json`` is JSON, anything else YAML).

    Raises:
      InvalidInputError: ``"<what> file <path> does not exist"``, cannot be read, or
        ``"... cannot be parsed: line L, column C: <problem>"``.
    """
    p = Path(path)
    if not p.is_file():
        raise InvalidInputError(f"{what} file {p} does not exist")
    try:
        check_size(p)
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError, JSONInputError) as err:
        raise InvalidInputError(f"{what} file {p} cannot be read: {err}") from None
    return parse(text, json=p.suffix.lower() == ".json", source=f"{what} file {p}")


def parse(text: str, *, json: bool = False, source: str = "input") -> Any:
    """Parse YAML (or JSON) ``text`` with the checks of the module docstring.

    Raises:
      InvalidInputError: ``"<source> cannot be parsed: <problem>"``.
    """
    try:
        return loads(text) if json else yaml.load(text, Loader=_Loader)  # noqa: S506 (safe)
    except JSONInputError as err:
        raise InvalidInputError(f"{source} cannot be parsed: {err}") from None
    except yaml.YAMLError as err:
        raise InvalidInputError(f"{source} cannot be parsed: {_yaml_problem(err)}") from None


class _Loader(yaml.SafeLoader):
    """PyYAML's safe loader with the checks of the module docstring."""

    def __init__(self, stream) -> None:
        super().__init__(stream)
        self._depth = 0

    def compose_node(self, parent, index):
        """Count the nesting while composing: PyYAML's composer recurses once per level."""
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                mark = self.peek_event().start_mark
                raise _error(f"nested more than {MAX_DEPTH} levels deep", mark)
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def construct_document(self, node):
        _check_expansion(node)
        return super().construct_document(node)

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen = set()
            for key_node, _ in node.value:
                if isinstance(key_node, yaml.ScalarNode) and key_node.tag != _MERGE:
                    key = self.construct_object(key_node)
                    if key in seen:
                        raise _error(f"duplicate key {key!r}", key_node.start_mark)
                    seen.add(key)
        return super().construct_mapping(node, deep=deep)


_MERGE = "tag:yaml.org,2002:merge"
_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+.0123456789"),
)


def _error(problem: str, mark) -> yaml.MarkedYAMLError:
    return yaml.constructor.ConstructorError(problem=problem, problem_mark=mark)


def _check_expansion(root: yaml.Node) -> None:
    """Refuse a composed document whose aliases recurse, nest or expand past the limits.

    One pass over the composed node graph (each node once, however many aliases
    name it), without recursion: a node's expanded size and depth follow from
    its children's.
    """
    size: dict[int, int] = {}
    depth: dict[int, int] = {}
    entered: set[int] = set()
    written = 0
    stack = [(root, False)]
    while stack:
        node, done = stack.pop()
        key = id(node)
        children = _children(node)
        if done:
            size[key] = 1 + sum(size[id(c)] for c in children)
            depth[key] = 1 + max((depth[id(c)] for c in children), default=0)
            if depth[key] > MAX_DEPTH + 1:
                raise _error(f"aliases nest more than {MAX_DEPTH} levels deep", node.start_mark)
            continue
        if key in size:
            continue
        if key in entered:
            raise _error("an alias refers to a node that contains it", node.start_mark)
        entered.add(key)
        written += 1
        stack.append((node, True))
        stack.extend((c, False) for c in children if id(c) not in size)
    if size[id(root)] - written > MAX_ALIAS_NODES:
        raise _error(
            f"aliases expand the document by {size[id(root)] - written} values, "
            f"more than {MAX_ALIAS_NODES}",
            root.start_mark,
        )


def _children(node: yaml.Node) -> list[yaml.Node]:
    if isinstance(node, yaml.SequenceNode):
        return node.value
    if isinstance(node, yaml.MappingNode):
        return [n for pair in node.value for n in pair]
    return []


def _yaml_problem(err: yaml.YAMLError) -> str:
    """``line L, column C: problem (context from line L0)``, 1-based, on one line."""
    mark = getattr(err, "problem_mark", None)
    problem = getattr(err, "problem", None) or type(err).__name__
    if mark is None:
        return " ".join(str(err).split()) or problem
    text = f"line {mark.line + 1}, column {mark.column + 1}: {problem}"
    context, context_mark = getattr(err, "context", None), getattr(err, "context_mark", None)
    if context and context_mark is not None:
        text += f" ({context} from line {context_mark.line + 1}, column {context_mark.column + 1})"
    return text
