"""Errors raised by mdoc for bad input.

Every error a user can trigger is one of these: a one-line message naming the
problem. The CLI prints ``str(error)`` and exits with status 2.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable


class MdocError(Exception):
    """Base class of every error mdoc raises on purpose."""


class InvalidInputError(MdocError, ValueError):
    """A value is malformed, out of range, non-finite or inconsistent."""


class UnknownNameError(MdocError, KeyError):
    """A map, setup, planner or option name is not known."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


class InfeasibleInstanceError(InvalidInputError):
    """Starts or goals are inside obstacles, outside the map, or overlapping."""


class MissingDependencyError(MdocError, ImportError):
    """An optional extra that a feature needs is not installed."""


def check_names(given: Iterable[str], known: Iterable[str], what: str) -> None:
    """Refuse the first name of ``given`` that is not ``known``, as ``unknown <what> 'x'; ...``.

    Raises:
      UnknownNameError: with :func:`did_you_mean`'s tail.
    """
    known = sorted(known)
    unknown = sorted(set(given) - set(known))
    if unknown:
        raise UnknownNameError(f"unknown {what} {unknown[0]!r}{did_you_mean(unknown[0], known)}")


def did_you_mean(word: str, choices: Iterable[str]) -> str:
    """The tail of an unknown-name message: ``"; did you mean 'x'?"`` or the known names."""
    names = sorted(choices)
    close = difflib.get_close_matches(word, names, n=1, cutoff=0.6)
    return f"; did you mean {close[0]!r}?" if close else f"; known: {', '.join(names)}"
