"""The robot's disk: its default radius and separation margin, and their one validator.

Robots are disks of radius R_i [m]; two robots conflict closer than
``R_i + R_j + margin`` (docs/design.md, "Defaults" and "Multi-robot search").
Every module that takes a radius or a margin defaults to these constants and
checks a value with :func:`robot_radii` / :func:`check_margin`, so the numbers
and the rules stand in one place.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from mdoc.errors import InvalidInputError
from verify.planfile import MAX_COORD, MIN_SIZE

__all__ = ["MAX_SEED", "ROBOT_MARGIN", "ROBOT_RADIUS", "check_margin", "check_seed", "robot_radii"]

ROBOT_RADIUS = 0.05
"""[m] default robot radius R (the paper's robots)."""

MAX_SEED = 2**32 - 1
"""Largest planner seed: JAX keys hold 32 bits, so a larger seed would repeat a smaller one's."""

ROBOT_MARGIN = 0.005
"""[m] default extra robot-robot separation: conflicts are closer than R_i + R_j + margin."""


def robot_radii(
    radius: Any, count: int, where: str = "radius", each: str | None = None
) -> np.ndarray:
    """``(count,)`` float64 radii [m] from one radius or one per robot, each finite and > 0.

    Args:
      radius: a number (every robot) or ``count`` numbers (robot i has ``radius[i]``).
      count: number of robots N >= 1.
      where: field named in messages about one number or the list.
      each: how messages name entry i of a list, a template with ``{i}``
        (default ``where[{i}]``), e.g. ``"robots[{i}].radius"``.

    Raises:
      InvalidInputError: a wrong count, a non-number, a non-finite or non-positive radius,
        or one outside what a plan file holds ([MIN_SIZE, MAX_COORD] of verify.planfile).
    """
    values = np.asarray(radius, dtype=object).reshape(-1) if np.ndim(radius) else [radius]
    if np.ndim(radius) and len(values) != count:
        raise InvalidInputError(f"{where}: expected {count} radii, got {len(values)}")
    out = np.empty(len(values), np.float64)
    for i, value in enumerate(values):
        name = (each or where + "[{i}]").format(i=i) if np.ndim(radius) else where
        if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.number)):
            raise InvalidInputError(f"{name} must be a number, got {value!r}")
        if not math.isfinite(float(value)):
            raise InvalidInputError(f"{name} must be finite, got {float(value)}")
        if float(value) <= 0:
            raise InvalidInputError(f"{name} must be positive, got {float(value):g}")
        if not MIN_SIZE <= float(value) <= MAX_COORD:
            raise InvalidInputError(
                f"{name} must be in [{MIN_SIZE:g}, {MAX_COORD:g}] m (what plan files hold),"
                f" got {float(value):g}"
            )
        out[i] = float(value)
    return np.broadcast_to(out, (count,)).copy()


def check_margin(margin: Any, where: str = "margin") -> float:
    """A finite margin >= 0 [m] as a float."""
    if isinstance(margin, (bool, np.bool_)) or not isinstance(margin, (int, float, np.number)):
        raise InvalidInputError(f"{where} must be a number, got {margin!r}")
    if not (math.isfinite(float(margin)) and float(margin) >= 0):
        raise InvalidInputError(f"{where} must be a finite number >= 0, got {margin}")
    return float(margin)


def check_seed(seed: Any, where: str = "seed") -> int:
    """``seed`` as an int in ``[0, MAX_SEED]``; raises :class:`InvalidInputError` otherwise."""
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)):
        raise InvalidInputError(f"{where} must be an integer, got {seed!r}")
    if not 0 <= seed <= MAX_SEED:
        raise InvalidInputError(f"{where} must be in [0, {MAX_SEED}] (32 bits), got {seed}")
    return int(seed)
