"""The planner's entry point: one compiled, batched call of MDOC.

``plan`` vmaps :func:`mdoc.diffusion.solve` over a batch of problems (robots,
starts, goals, constraint sets) that share a map, a dynamics model and a
config, and jits it once per (model, map shape, config statics, batch shape).
A single plan is the batch of one.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import partial

import jax
import jax.numpy as jnp
import numpy as np

from dynamics import Model
from mdoc.config import MDOCConfig
from mdoc.diffusion import solve
from mdoc.errors import InvalidInputError
from mdoc.maps import Map
from mdoc.problem import Problem, stack_problems
from mdoc.result import PlanResult


@partial(jax.jit, static_argnames=("model", "return_candidates", "record"))
def _plan_batch(model, env, problems, config, keys, return_candidates, record):
    def one(problem, key):
        return solve(
            model,
            env,
            problem,
            config,
            key=key,
            return_candidates=return_candidates,
            record=record,
        )

    return jax.vmap(one)(problems, keys)


def problem_keys(key: jax.Array, count: int) -> jax.Array:
    """Per-problem keys ``fold_in(key, i)``: problem i's plan depends on (key, i) only."""
    return jax.vmap(lambda i: jax.random.fold_in(key, i))(jnp.arange(count))


def plan(
    model: Model,
    env: Map,
    problems: Problem | Sequence[Problem],
    config: MDOCConfig | None = None,
    *,
    key: jax.Array,
    return_candidates: bool = False,
    record: bool = False,
) -> PlanResult:
    """Plan a batch of independent single-robot problems in one compiled call.

    Args:
      model: the dynamics model (``dynamics.get(...)``).
      env: the map.
      problems: a list of unbatched problems, or one batched ``Problem``
        with leading axis B.
      config: options (default ``MDOCConfig.create()``).
      key: one PRNG key (problem i uses ``fold_in(key, i)``) or ``(B,)`` keys.
      return_candidates: include the last step's M rollouts.
      record: include every step's candidate positions (for figures).

    Returns:
      A ``PlanResult`` whose leaves have leading axis B.
    """
    config = MDOCConfig.create() if config is None else config
    if not isinstance(problems, Problem):
        problems = stack_problems(list(problems))
    batch = int(np.shape(problems.start)[0]) if np.ndim(problems.start) == 2 else 0
    if batch == 0:
        raise InvalidInputError("plan() needs a batch of problems; pass a list for a single one")
    if np.shape(problems.start)[-1] != model.nx:
        got = np.shape(problems.start)[-1]
        raise InvalidInputError(f"start states have {got} entries but {model.name} has {model.nx}")
    keys = jnp.asarray(key)
    if keys.ndim == 1 and keys.shape[0] == 2 and keys.dtype == jnp.uint32:
        keys = problem_keys(keys, batch)
    elif jnp.issubdtype(keys.dtype, jax.dtypes.prng_key) and keys.ndim == 0:
        keys = problem_keys(keys, batch)
    if keys.shape[0] != batch:
        raise InvalidInputError(f"got {keys.shape[0]} keys for {batch} problems")
    return _plan_batch(model, env, problems, config, keys, return_candidates, record)
