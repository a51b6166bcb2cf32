"""Errors raised by verify for bad input.

Every error a user can trigger is one of these, with a one-line message naming
the problem. ``python -m verify`` prints ``str(error)`` and exits with status 2.
"""

from __future__ import annotations


class VerifyError(Exception):
    """Base class of every error verify raises on purpose."""


class PlanFormatError(VerifyError, ValueError):
    """A plan (in memory or on disk) is malformed, inconsistent or non-finite."""
