"""Reading input files: YAML or JSON, with one-line errors that say where a file is malformed."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import yaml

from mdoc.errors import InvalidInputError

__all__ = ["read_yaml"]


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
        text = p.read_text(encoding="utf-8")
        return json.loads(text) if p.suffix.lower() == ".json" else yaml.safe_load(text)
    except (OSError, UnicodeDecodeError) as err:
        raise InvalidInputError(f"{what} file {p} cannot be read: {err}") from None
    except json.JSONDecodeError as err:
        where = f"line {err.lineno}, column {err.colno}"
        raise InvalidInputError(f"{what} file {p} cannot be parsed: {where}: {err.msg}") from None
    except yaml.YAMLError as err:
        raise InvalidInputError(f"{what} file {p} cannot be parsed: {_yaml_problem(err)}") from None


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
