"""Options, progress reports and results of the multi-robot high levels."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from mdoc.defaults import ROBOT_MARGIN
from mdoc.errors import InvalidInputError, UnknownNameError

SOLVED = "solved"
TIME_LIMIT = "time_limit"
EXPANSION_LIMIT = "expansion_limit"
NO_SOLUTION = "no_solution"
STATUSES = (SOLVED, TIME_LIMIT, EXPANSION_LIMIT, NO_SOLUTION)
"""Outcomes of a whole search, as text (``SearchResult.status``, plan files, benchmark rows).
One robot's plan has an int32 code of :mod:`mdoc.result` instead (``FEASIBLE``, ...)."""


@dataclass(frozen=True)
class SearchOptions:
    """Options of MDOC-CBS and of prioritized planning (plain Python, never traced).

    Attributes:
      time_limit: [s] wall-clock budget, compilation included, checked between
        expansions and before every low-level call (a running batched call is
        not interrupted; ``SearchResult.overrun`` reports by how much it ran over).
      max_expansions: stop after this many expansions (CBS, PBS) or replanning
        rounds (prioritized); None for no limit.
      margin: [m] robots i and j conflict closer than ``R_i + R_j + margin``; it
        is also the extra radius of a CBS sphere (radius ``R_i + R_j + margin``).
      window: a sphere for a conflict at waypoint h holds over states
        ``h - window .. h + window``.
      sphere_capacity: initial padded number of sphere slots per robot; the
        buffer doubles only when a robot holds more (one recompile each time).
        Small by default: every slot costs F one barrier row per step.
      select_candidates: beyond the paper: among the M final candidate rollouts
        (and the plan itself) take the feasible one with the fewest conflicts
        with the other robots' current paths, ties by cost. False takes the
        planner's plan as in the paper.
      root_retries: beyond the paper: replan root robots whose plan failed up
        to this many times with fresh keys (0 = give up at once, as the paper).
      max_rounds: prioritized planning and PBS: replanning rounds per robot
        (PBS: per robot replanned in a child).
      restarts: prioritized planning: how often a robot left without a plan
        after ``max_rounds`` is moved to the front of the order and the search
        goes on (0 = give up at once).
      all_conflicts: prioritized planning: a round adds a sphere at every
        conflicting waypoint with an earlier robot (False, the default: only at
        the first; measured faster, see docs/CHANGELOG.md).
      expand_nodes: beyond the paper: CBS expands this many of the best open
        nodes per low-level call (1 = the paper's one node at a time).
      avoid_paths: replan a robot with other robots' current paths as moving
        disks of radius ``2R + margin`` that F keeps it away from (prioritized:
        robots ``0 .. k-1``; CBS: every other robot's path in the parent node).
        They only guide F: a child's or round's plan is valid by its spheres
        alone (``mdoc.cbs._lowlevel``). False relies on spheres alone (the
        paper's low level, for ablations).
      focal_weight: beyond the paper: None (the default) expands the open node
        with the fewest conflicting pairs, ties by sum of costs; a number
        ``w >= 1`` is ECBS-style focal search: the node with the fewest conflicts
        among those whose sum of costs is at most ``w`` times the lowest of the
        open list (``w = 1``: cost first, as in classic CBS).
      busiest_conflict: beyond the paper: CBS resolves the earliest conflict of
        the robot in the most conflicting pairs
        (:func:`mdoc.conflicts.busiest_conflict`); False resolves the earliest
        conflict of all (the paper's).
      merge_children: beyond the paper: when both children of an expansion have
        a plan, also add the node with both robots replanned (the union of the
        two children's constraints; it needs no planner call). False adds the
        two children only (the paper's).
      warm_start: beyond the paper: None (the default) replans a child's robot
        from noise, as the paper; a fraction ``f`` in (0, 1] starts it from the
        robot's controls in the parent, ``round(f K)`` reverse steps before the
        end (:class:`mdoc.diffusion.WarmStart`), so the new plan is a local
        repair of the old one around the new sphere.
      bypass: beyond the paper: None (the default) always splits; a tolerance
        ``t >= 0`` adopts a child's plan into its parent, which is expanded
        again instead of splitting, when the child resolves the parent's
        conflict (that pair no longer conflicts), has no more conflicting pairs
        and the replanned robot's cost grew by at most ``t`` times its cost in
        the parent (classic CBS bypass, which asks for an equal cost; MDOC's
        costs vary from key to key, see docs/design.md).
    """

    time_limit: float = 300.0
    max_expansions: int | None = None
    margin: float = ROBOT_MARGIN
    window: int = 2
    sphere_capacity: int = 4
    select_candidates: bool = True
    root_retries: int = 2
    max_rounds: int = 12
    restarts: int = 4
    all_conflicts: bool = False
    expand_nodes: int = 1
    avoid_paths: bool = True
    focal_weight: float | None = None
    busiest_conflict: bool = False
    merge_children: bool = False
    warm_start: float | None = None
    bypass: float | None = None

    @classmethod
    def create(cls, **options) -> SearchOptions:
        """Validated options; unknown names are an error, never ignored."""
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(options) - names)
        if unknown:
            raise UnknownNameError(
                f"unknown search option {unknown[0]!r}; known options: {', '.join(sorted(names))}"
            )
        out = cls(**options)
        limit = out.time_limit
        if not (_is_number(limit) and math.isfinite(limit) and limit > 0):
            raise InvalidInputError(f"time_limit must be a positive finite number, got {limit!r}")
        if not (_is_number(out.margin) and math.isfinite(out.margin) and out.margin >= 0):
            raise InvalidInputError(f"margin must be a number >= 0, got {out.margin!r}")
        for name, low in (
            ("window", 0),
            ("sphere_capacity", 1),
            ("root_retries", 0),
            ("restarts", 0),
        ):
            _check_int(name, getattr(out, name), low)
        _check_int("max_rounds", out.max_rounds, 1)
        _check_int("expand_nodes", out.expand_nodes, 1)
        if out.max_expansions is not None:
            _check_int("max_expansions", out.max_expansions, 0)
        weight = out.focal_weight
        if weight is not None and not (
            _is_number(weight) and math.isfinite(weight) and weight >= 1
        ):
            raise InvalidInputError(f"focal_weight must be None or a number >= 1, got {weight!r}")
        fraction = out.warm_start
        if fraction is not None and not (_is_number(fraction) and 0 < fraction <= 1):
            raise InvalidInputError(
                f"warm_start must be None or a number in (0, 1], got {fraction!r}"
            )
        tolerance = out.bypass
        if tolerance is not None and not (
            _is_number(tolerance) and math.isfinite(tolerance) and tolerance >= 0
        ):
            raise InvalidInputError(f"bypass must be None or a number >= 0, got {tolerance!r}")
        for name in (
            "select_candidates",
            "all_conflicts",
            "avoid_paths",
            "busiest_conflict",
            "merge_children",
        ):
            if not isinstance(getattr(out, name), bool):
                raise InvalidInputError(f"{name} must be True or False, got {getattr(out, name)!r}")
        return out


def _is_number(value) -> bool:
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)


def _check_int(name: str, value, low: int) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
        raise InvalidInputError(f"{name} must be an integer >= {low}, got {value!r}")


class Progress(NamedTuple):
    """What a progress callback receives after every expansion (or round)."""

    expansions: int
    conflicts: int  # conflicting pairs of the node just expanded (CBS) / robots left (PP)
    elapsed: float  # [s] since the search started


@dataclass(frozen=True)
class SearchResult:
    """Outcome of a multi-robot search (NumPy arrays; N robots, H states).

    Attributes:
      status: one of ``solved``, ``time_limit``, ``expansion_limit``, ``no_solution``.
      states: ``(N, H, nx)`` the joint plan of the last node examined (the
        solution when solved).
      controls: ``(N, H-1, nu)`` its controls.
      costs: ``(N,)`` per-robot J.
      robot_status: ``(N,)`` int32 low-level status codes (``mdoc.result``).
      conflicts: conflicting robot pairs left in ``states``.
      expansions: CBS nodes expanded (prioritized: replanning rounds).
      low_level_calls: batched planner calls.
      nodes: nodes generated (CBS) / robot plans made (prioritized).
      wall_time: [s] of the whole search, compilation included.
      planner: ``"cbs"``, ``"prioritized"`` or ``"pbs"``.
      bypasses: CBS expansions that adopted a child's plan instead of
        splitting (``SearchOptions.bypass``); 0 for prioritized planning and PBS.
      overrun: [s] wall time beyond ``SearchOptions.time_limit`` (0 within it):
        the limit is checked between planner calls, and a running call -- the
        root's first one includes compilation -- is never interrupted.
    """

    status: str
    states: np.ndarray
    controls: np.ndarray
    costs: np.ndarray
    robot_status: np.ndarray
    conflicts: int
    expansions: int
    low_level_calls: int
    nodes: int
    wall_time: float
    planner: str
    overrun: float = 0.0
    bypasses: int = 0

    @property
    def solved(self) -> bool:
        return self.status == SOLVED
