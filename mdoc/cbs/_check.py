"""Success of a multi-robot result as docs/design.md defines it."""

from __future__ import annotations

from functools import partial
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from dynamics import Model
from mdoc.cbs._types import SOLVED, SearchResult
from mdoc.conflicts import find_conflicts
from mdoc.geometry import path_clearance
from mdoc.maps import Map


class SolutionCheck(NamedTuple):
    """Independent re-check of a joint plan (continuous geometry, no margin)."""

    success: bool  # all of: status solved, no contacts, every goal reached
    robot_contacts: int  # robot pairs closer than 2R at some time
    obstacle_clearance: float  # [m] min continuous clearance to obstacles and walls
    goal_error: float  # [m] largest final distance to a goal


@partial(jax.jit, static_argnames=("model",))
def _clearance_and_goal(model, env, states, goals, radius):
    positions = jax.vmap(jax.vmap(model.position))(states)
    clearance = jax.vmap(lambda p: path_clearance(p, env, radius)[0])(positions)
    error = jnp.sqrt(jnp.sum((positions[:, -1] - goals) ** 2, axis=-1))
    return positions, jnp.min(clearance), jnp.max(error)


def check_solution(
    model: Model,
    env: Map,
    result: SearchResult,
    goals,
    *,
    radius: float = 0.05,
    goal_tolerance: float | None = None,
) -> SolutionCheck:
    """Success as docs/design.md ("Metrics") defines it.

    Solved, collision-free under the continuous check, goals reached.

    Args:
      result: the search result.
      goals: ``(N, 2)`` goal positions [m].
      radius: robot radius R [m].
      goal_tolerance: [m], default R.
    """
    tol = radius if goal_tolerance is None else goal_tolerance
    positions, clearance, error = _clearance_and_goal(
        model,
        env,
        jnp.asarray(result.states, jnp.float32),
        jnp.asarray(goals, jnp.float32),
        jnp.float32(radius),
    )
    contacts = int(find_conflicts(np.asarray(positions), radius, 0.0).num_pairs)
    clearance, error = float(clearance), float(error)
    success = result.status == SOLVED and contacts == 0 and clearance >= 0 and error <= tol
    return SolutionCheck(bool(success), contacts, clearance, error)
