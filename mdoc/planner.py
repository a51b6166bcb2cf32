"""The planner's entry point: one compiled, batched call of a single-robot planner.

:func:`plan` vmaps :func:`mdoc.diffusion.solve` over a batch of problems
(robots, starts, goals, constraint sets) that share a map, a dynamics model
and a config, and jits it once per (model, map shape, config statics, batch
shape). A single plan is the batch of one.

:func:`plan_with` is that batching for any pure per-problem ``solve`` with
MDOC's signature -- the CEM and MPPI baselines (:mod:`mdoc.baselines`) use it
too, so every planner checks its input, derives its per-problem keys and
compiles in exactly one way.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from functools import partial
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

from dynamics import Model
from mdoc import _programs
from mdoc.config import MDOCConfig
from mdoc.diffusion import WarmStart, solve
from mdoc.errors import InvalidInputError
from mdoc.maps import Map
from mdoc.problem import Problem, stack_problems
from mdoc.result import PlanResult

Solve = Callable[..., PlanResult]
"""``solve(model, env, problem, config, *, key, **flags) -> PlanResult`` for one problem."""


@partial(jax.jit, static_argnames=("solve", "model", "flags"))
def _plan_batch(solve, model, env, problems, config, keys, flags, warm=None):
    def one(problem, key, *warm_one):
        extra = {"warm": warm_one[0]} if warm_one else {}
        return solve(model, env, problem, config, key=key, **dict(flags), **extra)

    return jax.vmap(one)(problems, keys, *(() if warm is None else (warm,)))


def problem_keys(key: jax.Array, count: int) -> jax.Array:
    """Per-problem keys ``fold_in(key, i)``: problem i's plan depends on (key, i) only."""
    return jax.vmap(lambda i: jax.random.fold_in(key, i))(jnp.arange(count))


def _arguments(
    config_type: type,
    model: Model,
    problems: Problem | Sequence[Problem],
    config: Any,
    key: jax.Array,
) -> tuple[Problem, jax.Array]:
    """The batched problems and ``(B,)`` keys, after the one check of a batched call's input."""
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
    if keys.ndim < 1 or keys.shape[0] != batch:
        got = keys.shape[0] if keys.ndim else "no batch of"
        raise InvalidInputError(f"got {got} keys for {batch} problems")
    return problems, keys


def _static(flags: dict[str, bool]) -> tuple[tuple[str, bool], ...]:
    """Keyword flags as the hashable static argument of the jitted call (order-free)."""
    return tuple(sorted(flags.items()))


def plan_with(
    solve: Solve,
    config_type: type,
    model: Model,
    env: Map,
    problems: Problem | Sequence[Problem],
    config: Any,
    *,
    key: jax.Array,
    warm: WarmStart | None = None,
    **flags: bool,
) -> PlanResult:
    """``solve`` for a batch of problems in one jitted vmap (the contract of :func:`plan`).

    Args:
      solve: a pure per-problem planner, a module-level function or another
        hashable callable (it is a static argument: a new object recompiles).
      config_type: the type ``config`` must have.
      warm: batched initial controls, passed to ``solve`` as ``warm`` (only
        when given: solvers without a warm start never see the argument).
      flags: static keyword options of ``solve`` (``return_candidates``, ...).

    Returns:
      A ``PlanResult`` whose leaves have leading axis B.
    """
    problems, keys = _arguments(config_type, model, problems, config, key)
    static = {"solve": solve, "model": model, "flags": _static(flags)}
    # the warm start is part of the argument tree, so the kept program's key covers it
    extra = {} if warm is None else {"warm": warm}
    dynamic = {"env": env, "problems": problems, "config": config, "keys": keys, **extra}
    return _programs.call(_plan_batch, static, **dynamic)


def warm_start(controls, steps, given) -> WarmStart:
    """Batched initial controls for :func:`plan`, checked and cast to fixed dtypes.

    Args:
      controls: ``(B, H-1, nu)`` controls [physical units] to start from.
      steps: ``(B,)`` (or one) integer in ``0 .. num_steps``: reverse steps run
        from them (:class:`mdoc.diffusion.WarmStart`).
      given: ``(B,)`` (or one) bool; False plans that problem from noise, as
        without a warm start.

    float32 / int32 / bool whatever the input, so that a search that passes
    warm starts never recompiles for a dtype.
    """
    controls = np.asarray(controls, np.float32)
    if controls.ndim != 3:
        raise InvalidInputError(f"warm-start controls must be (B, H-1, nu), got {controls.shape}")
    batch = controls.shape[0]
    if not np.all(np.isfinite(controls)):
        raise InvalidInputError("warm-start controls have non-finite entries")
    raw_steps = np.asarray(steps)
    if raw_steps.dtype.kind not in "iu" or np.any(raw_steps < 0):
        raise InvalidInputError(f"warm-start steps must be integers >= 0, got {steps!r}")
    if np.asarray(given).dtype != np.bool_:
        raise InvalidInputError(f"warm-start given must be True or False, got {given!r}")
    return WarmStart(
        jnp.asarray(controls),
        jnp.asarray(np.broadcast_to(raw_steps, (batch,)), jnp.int32),
        jnp.asarray(np.broadcast_to(np.asarray(given), (batch,))),
    )


def plan(
    model: Model,
    env: Map,
    problems: Problem | Sequence[Problem],
    config: MDOCConfig | None = None,
    *,
    key: jax.Array,
    return_candidates: bool = False,
    record: bool = False,
    warm: WarmStart | None = None,
) -> PlanResult:
    """Plan a batch of independent single-robot problems with MDOC in one compiled call.

    Args:
      model: the dynamics model (``dynamics.get(...)``).
      env: the map.
      problems: a list of unbatched problems, or one batched ``Problem``
        with leading axis B.
      config: options (default ``MDOCConfig.create()``).
      key: one PRNG key (problem i uses ``fold_in(key, i)``) or ``(B,)`` keys.
      return_candidates: include the last step's M rollouts.
      record: include every step's candidate positions (for figures).
      warm: initial controls per problem (:func:`warm_start`); None, or
        ``given`` False for a problem, plans from noise as the paper. The
        result of a problem without one is bit-identical to a call without.

    Returns:
      A ``PlanResult`` whose leaves have leading axis B.
    """
    config = MDOCConfig.create() if config is None else config
    flags = {"return_candidates": return_candidates, "record": record}
    if warm is not None:
        if not isinstance(warm, WarmStart):
            raise InvalidInputError(
                f"warm must come from mdoc.planner.warm_start, got a {type(warm).__name__}"
            )
        batch = np.shape(problems.start)[0] if isinstance(problems, Problem) else len(problems)
        shape = (batch, config.horizon - 1, model.nu)
        if tuple(np.shape(warm.controls)) != shape or np.shape(warm.steps) != (batch,):
            raise InvalidInputError(
                f"warm-start controls must be {shape} for these problems, got"
                f" {tuple(np.shape(warm.controls))}"
            )
        if np.any(np.asarray(warm.steps) > config.num_steps):
            raise InvalidInputError(
                f"warm-start steps must be at most num_steps = {config.num_steps}"
            )
    return plan_with(solve, MDOCConfig, model, env, problems, config, key=key, warm=warm, **flags)


def lower(
    model: Model,
    env: Map,
    problems: Problem | Sequence[Problem],
    config: MDOCConfig,
    *,
    key: jax.Array,
) -> jax.stages.Lowered:
    """The program :func:`plan` runs for these arguments, lowered but not compiled.

    ``lower(...).compile()`` measures compilation alone (ahead of time).
    """
    problems, keys = _arguments(MDOCConfig, model, problems, config, key)
    flags = _static({"return_candidates": False, "record": False})
    return _plan_batch.lower(solve, model, env, problems, config, keys, flags)


def compiled_programs() -> int:
    """How many programs the batched planner holds compiled, over all solvers and shapes.

    A search loop whose shapes are static leaves this unchanged; tests use it
    to prove that nothing recompiles.
    """
    return _plan_batch._cache_size()
