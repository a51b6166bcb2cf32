"""Errors raised by mdoc for bad input.

Every error a user can trigger is one of these: a one-line message naming the
problem. The CLI prints ``str(error)`` and exits with status 2.
"""

from __future__ import annotations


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
