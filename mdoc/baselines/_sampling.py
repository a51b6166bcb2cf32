"""What the sampling baselines (CEM, MPPI) share with MDOC and with each other.

The baselines score candidates exactly like MDOC does -- the same cost
(:func:`mdoc.cost.trajectory_cost` with the weights of an :class:`MDOCConfig`),
the same discrete clearance at the states (:func:`mdoc.checks.discrete_clearance`),
the same horizon H and the same budget of M samples per iteration for K
iterations -- but they roll out the *plain* dynamics
``s_{h+1} = f(s_h, clip(u_h))``. There is no CBF projection: that is MDOC's
feasibility operator F, the contribution the comparison is about. Obstacles
and CBS spheres reach the baselines only through the cost's collision term.

Controls are sampled in the planner's normalised units ``y in [-1, 1]``
(``u = centre + half_range * y``), as in :mod:`mdoc.diffusion`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from functools import partial
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from dynamics import Model
from mdoc import checks
from mdoc.config import MDOCConfig
from mdoc.cost import trajectory_cost
from mdoc.errors import InvalidInputError
from mdoc.feasibility import control_box
from mdoc.maps import Map
from mdoc.planner import problem_keys
from mdoc.problem import Problem, stack_problems
from mdoc.result import (
    Candidates,
    PlanResult,
)


class Rollouts(NamedTuple):
    """M plain-dynamics rollouts and their scores."""

    states: jax.Array  # (M, H, nx)
    controls: jax.Array  # (M, H-1, nu), physical units
    y: jax.Array  # (M, H-1, nu), normalised units, clipped to [-1, 1]
    cost: jax.Array  # (M,)
    clearance: jax.Array  # (M,) [m], discrete clearance at the states


def plain_rollout(model: Model, start: jax.Array, controls: jax.Array) -> jax.Array:
    """``states (H, nx)`` from ``start (nx,)`` under ``controls (H-1, nu)``, no projection."""

    def body(s, u):
        s_next = model.step(s, u)
        return s_next, s_next

    _, rest = jax.lax.scan(body, start, controls)
    return jnp.concatenate([start[None], rest])


def evaluate(model: Model, env: Map, problem: Problem, base: MDOCConfig, y: jax.Array) -> Rollouts:
    """Roll out and score candidates ``y (M, H-1, nu)`` (normalised; clipped to the box here)."""
    _, _, centre, half = control_box(model)
    y = jnp.clip(y, -1.0, 1.0)

    def one(y_m):
        controls = centre + half * y_m
        states = plain_rollout(model, problem.start, controls)
        positions = jax.vmap(model.position)(states)
        clearance = checks.discrete_clearance(positions, env, problem.radius, problem.spheres)
        cost = trajectory_cost(positions, y_m, problem.goal, clearance, base)
        return states, controls, cost, clearance

    states, controls, cost, clearance = jax.vmap(one)(y)
    return Rollouts(states, controls, y, cost, clearance)


def as_candidates(ev: Rollouts) -> Candidates:
    """The rollouts in the planner's ``Candidates`` layout."""
    return Candidates(ev.states, ev.controls, ev.cost, ev.clearance)


def assess(model: Model, env: Map, problem: Problem, base: MDOCConfig, y: jax.Array) -> PlanResult:
    """The plan for the final iterate ``y (H-1, nu)``, checked exactly like MDOC's plans."""
    ev = evaluate(model, env, problem, base, y[None])
    return checks.checked_plan(model, env, problem, ev.states[0], ev.controls[0], ev.cost[0])


def traced_option(name: str, value, *, low: float, high: float = math.inf, open_low: bool = False):
    """``value`` as a float32 scalar array, or a one-line error naming ``name``."""
    try:
        x = float(np.asarray(value))
    except (TypeError, ValueError):
        raise InvalidInputError(f"{name} must be a number, got {value!r}") from None
    below = x <= low if open_low else x < low
    if not math.isfinite(x) or below or x > high:
        bracket = "(" if open_low else "["
        raise InvalidInputError(f"{name} must be in {bracket}{low}, {high}], got {x}")
    return jnp.asarray(x, jnp.float32)


def base_config(base: MDOCConfig | None) -> MDOCConfig:
    """The MDOC config whose budget and cost a baseline shares (default ``MDOCConfig.create()``)."""
    if base is None:
        return MDOCConfig.create()
    if not isinstance(base, MDOCConfig):
        raise InvalidInputError(f"base must be an MDOCConfig, got {type(base).__name__}")
    return base


@partial(jax.jit, static_argnames=("solve", "model", "return_candidates"))
def _run(solve, model, env, problems, config, keys, return_candidates):
    def one(problem, key):
        return solve(model, env, problem, config, key=key, return_candidates=return_candidates)

    return jax.vmap(one)(problems, keys)


def plan_batch(
    solve: Callable[..., PlanResult],
    config_type: type,
    model: Model,
    env: Map,
    problems: Problem | Sequence[Problem],
    config,
    key: jax.Array,
    return_candidates: bool,
) -> PlanResult:
    """One jitted vmap of ``solve`` over a batch of problems (``mdoc.planner.plan``'s contract).

    Problem i uses the key ``fold_in(key, i)`` unless ``key`` is already ``(B,)`` keys.
    """
    if not isinstance(config, config_type):
        raise InvalidInputError(
            f"config must be a {config_type.__name__}, got {type(config).__name__}"
        )
    if not isinstance(problems, Problem):
        problems = stack_problems(list(problems))
    if np.ndim(problems.start) != 2:
        raise InvalidInputError("needs a batch of problems; pass a list for a single one")
    batch, nx = np.shape(problems.start)
    if nx != model.nx:
        raise InvalidInputError(f"start states have {nx} entries but {model.name} has {model.nx}")
    keys = jnp.asarray(key)
    single_raw = keys.dtype == jnp.uint32 and keys.shape == (2,)
    single_typed = jnp.issubdtype(keys.dtype, jax.dtypes.prng_key) and keys.ndim == 0
    if single_raw or single_typed:
        keys = problem_keys(keys, batch)
    if keys.shape[0] != batch:
        raise InvalidInputError(f"got {keys.shape[0]} keys for {batch} problems")
    return _run(solve, model, env, problems, config, keys, return_candidates)


def iterate(init, step, finalize, model, env, problem, config, key, return_candidates):
    """Run a baseline's ``init``, K ``step`` s (one ``lax.scan``) and ``finalize``.

    The last step runs outside the scan so that only its M rollouts are kept
    as the candidates, as in :func:`mdoc.diffusion.solve`.
    """
    state = init(model, config, key=key)

    def body(state, _):
        state, _ = step(model, env, problem, config, state)
        return state, None

    state, _ = jax.lax.scan(body, state, None, length=config.base.num_steps - 1)
    state, last = step(model, env, problem, config, state)
    result = finalize(model, env, problem, config, state)
    return result._replace(candidates=as_candidates(last)) if return_candidates else result
