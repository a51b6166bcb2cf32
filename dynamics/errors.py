"""Errors raised by ``dynamics`` for bad input.

Every error a user can trigger is one of these, with a one-line message naming
the problem. All derive from :class:`DynamicsError`, and also from
``ValueError`` or ``KeyError`` as fits, so callers may catch either.
"""

from __future__ import annotations

REGISTER_HINT = (
    "a model of your own is registered first: --plugin FILE on the command line,"
    " dynamics.load_plugin(FILE) in Python"
)
"""How to make a model known; every "unknown dynamics model" message ends with it."""


class DynamicsError(Exception):
    """Base class of every error ``dynamics`` raises on purpose."""


class InvalidModelError(DynamicsError, ValueError):
    """A model declaration is malformed: dimensions, bounds, position map, probe values."""


class DuplicateModelError(InvalidModelError):
    """A model of that name is already registered."""


class UnsupportedOperationError(InvalidModelError):
    """The model uses a CasADi operation that the JAX translator cannot express."""


class InvalidParameterError(DynamicsError, ValueError):
    """A parameter value is non-finite or out of range (e.g. ``dt <= 0``)."""


class UnknownNameError(DynamicsError, KeyError):
    """A model or parameter name is not known; the message lists the known ones."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


class UnknownModelError(UnknownNameError):
    """No model of that name is registered."""


class UnknownParameterError(UnknownNameError):
    """A model has no parameter of that name."""


class PluginError(DynamicsError, ValueError):
    """A plugin file or an ``mdoc.dynamics`` entry point could not be loaded."""
