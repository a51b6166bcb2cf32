"""Prioritized planning over batched MDOC: an alternative high level to CBS.

Robots are planned one after another in index order; robot k must avoid the
robots planned before it. All robots are first planned together (CBS's root
call); robot k keeps its root plan if that has no conflict with robots
``0 .. k-1``. Otherwise it is replanned in rounds, with the paths of robots
``0 .. k-1`` as moving disks of radius ``R_k + R_o + margin`` (robot o's
path; robots may differ in radius) that F keeps it away
from at every step (``mdoc.constraints.Paths``; one barrier row per robot,
capacity N, so one compile per instance). Each round plans it twice in one
batched call (two keys), keeps the feasible plan with the fewest conflicts with
the robots already planned (ties: cost), and, while conflicts remain (F holds
the paths at the states; the conflict check is continuous), adds for each
conflicting robot o a sphere of radius ``R_k + R_o + margin`` around o's position at
the conflict time h over states ``h - window .. h + window`` -- lazily, the
way CBS adds constraints, so the sphere buffers stay small. With
``SearchOptions.all_conflicts`` a round adds such a sphere for every
conflicting waypoint, not only the first one of each robot. A robot left in
conflict after ``max_rounds`` rounds is moved to the front of the order and
the robots are checked again in the new order (a robot keeps its plan when it
has no conflict with the robots now before it); after ``restarts`` such
restarts the search ends with ``no_solution`` (prioritized planning is
incomplete).

PRNG: round t of robot k after r restarts uses
``fold_in(fold_in(fold_in(key, 1 + k), r), t)`` split into two; the root
plans use the same keys as CBS's root, so with the same key both high levels
start from the same root plans.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence

import jax
import jax.numpy as jnp
import numpy as np

from dynamics import Model
from mdoc.cbs._lowlevel import LowLevel
from mdoc.cbs._search import Callback, _Clock, plan_root
from mdoc.cbs._types import (
    EXPANSION_LIMIT,
    NO_SOLUTION,
    SOLVED,
    TIME_LIMIT,
    Progress,
    SearchOptions,
    SearchResult,
)
from mdoc.config import MDOCConfig
from mdoc.conflicts import find_conflicts, step_conflicts
from mdoc.constraints import Paths, Spheres
from mdoc.errors import InvalidInputError
from mdoc.maps import Map
from mdoc.problem import Problem

__all__ = ["solve"]

logger = logging.getLogger(__name__)

_steps = jax.jit(step_conflicts)


def solve(
    model: Model,
    env: Map,
    problems: Sequence[Problem],
    config: MDOCConfig | None = None,
    *,
    key: jax.Array,
    options: SearchOptions | None = None,
    callback: Callback | None = None,
) -> SearchResult:
    """Prioritized planning; arguments and result as :func:`mdoc.cbs.solve`.

    ``expansions`` counts replanning rounds and the callback is called after
    each, with the number of robots not yet accepted as ``conflicts``.
    """
    config = MDOCConfig.create() if config is None else config
    options = SearchOptions.create() if options is None else options
    problems = list(problems)
    if not problems:
        raise InvalidInputError("no robots to plan")
    clock = _Clock(options.time_limit)
    low = LowLevel(model, env, problems, config, options)
    n = len(problems)
    radii = low.radii  # (N,) R_i [m]
    rounds = plans_made = 0

    def result(status: str, arrays) -> SearchResult:
        states, controls, positions, costs, robot_status = arrays
        found = find_conflicts(positions, radii, options.margin)
        logger.info("prioritized: %s after %d rounds, %.1f s", status, rounds, clock.elapsed())
        return SearchResult(
            status=status,
            states=states,
            controls=controls,
            costs=costs,
            robot_status=robot_status,
            conflicts=int(found.num_pairs),
            expansions=rounds,
            low_level_calls=low.calls,
            nodes=plans_made,
            wall_time=clock.elapsed(),
            overrun=clock.overrun(),
            planner="prioritized",
        )

    root = plan_root(low, key, clock)
    if root is None:
        return result(TIME_LIMIT, _placeholder(model, n, config.horizon))
    states, controls, positions, costs, status = root
    plans_made = n
    order = list(range(n))
    for restart in range(options.restarts + 1):
        failed = None
        for place, k in enumerate(order):
            earlier = np.zeros(n, bool)
            earlier[order[:place]] = True
            limit = radii[k] + radii + options.margin  # (N,) to each other robot
            hits = _conflicting(positions, k, earlier, limit)
            accepted = status[k] == 0 and not np.any(hits >= 0)
            spheres = Spheres.empty(options.sphere_capacity)
            robot_key = jax.random.fold_in(jax.random.fold_in(key, 1 + k), restart)
            t = 0
            while not accepted:
                if t == options.max_rounds:
                    failed = k
                    break
                if clock.out():
                    return result(TIME_LIMIT, (states, controls, positions, costs, status))
                if options.max_expansions is not None and rounds >= options.max_expansions:
                    return result(EXPANSION_LIMIT, (states, controls, positions, costs, status))
                pair = jax.random.split(jax.random.fold_in(robot_key, t))
                others = np.where(earlier[:, None, None], positions, np.nan)
                paths = Paths.create(positions, limit, earlier) if options.avoid_paths else None
                plans = low.replan(
                    [k, k],
                    [spheres, spheres],
                    [pair[0], pair[1]],
                    others,
                    None if paths is None else [paths, paths],
                )
                rounds, t, plans_made = rounds + 1, t + 1, plans_made + 2
                tries = [
                    _conflicting(_with_row(positions, k, plans.positions[b]), k, earlier, limit)
                    for b in range(2)
                ]
                scores = [
                    (
                        not plans.feasible[b],
                        int(np.sum(np.any(tries[b] >= 0, axis=1))),
                        float(plans.costs[b]),
                    )
                    for b in range(2)
                ]
                b = min(range(2), key=lambda c: scores[c])
                if plans.feasible[b]:
                    states[k], controls[k], positions[k] = (
                        plans.states[b],
                        plans.controls[b],
                        plans.positions[b],
                    )
                    costs[k], status[k] = plans.costs[b], plans.status[b]
                    hits = tries[b]
                    accepted = not np.any(hits >= 0)
                    for o in np.flatnonzero(np.any(hits >= 0, axis=1)):
                        steps = np.unique(hits[o][hits[o] >= 0])
                        for h in steps if options.all_conflicts else steps[:1]:
                            spheres = spheres.add(
                                positions[o, h],
                                limit[o],
                                max(0, int(h) - options.window),
                                min(config.horizon - 1, int(h) + options.window),
                            )
                if callback is not None:
                    callback(Progress(rounds, n - place - int(accepted), clock.elapsed()))
            if failed is not None:
                break
        if failed is None:
            return result(SOLVED, (states, controls, positions, costs, status))
        # The robot that found no plan goes first; the others are checked again.
        logger.info("prioritized: robot %d found no plan; restart %d", failed, restart + 1)
        order.remove(failed)
        order.insert(0, failed)
    return result(NO_SOLUTION, (states, controls, positions, costs, status))


def _conflicting(
    positions: np.ndarray, k: int, earlier: np.ndarray, limit: np.ndarray
) -> np.ndarray:
    """``(N, H-1)`` conflict waypoints of robot k with the ``earlier`` robots (-1: none).

    ``limit (N,)`` [m] is robot k's conflict distance to each robot.
    """
    # a fixed (1, N) shape keeps one compile per instance size
    limits = jnp.asarray(limit[None], jnp.float32)
    times = np.asarray(_steps(jnp.asarray(positions[k : k + 1]), jnp.asarray(positions), limits))
    return np.where(earlier[:, None], times[0], -1)


def _with_row(positions: np.ndarray, k: int, row: np.ndarray) -> np.ndarray:
    out = positions.copy()
    out[k] = row
    return out


def _placeholder(model: Model, n: int, horizon: int):
    zeros = np.zeros((n, horizon, 2))
    return (
        np.zeros((n, horizon, model.nx)),
        np.zeros((n, horizon - 1, model.nu)),
        zeros,
        np.zeros(n),
        np.full(n, -1, np.int32),
    )
