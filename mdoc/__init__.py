"""mdoc: Model-Based Diffusion Optimal Control (MDOC) and MDOC-CBS.

The public API, importable as ``mdoc.<name>``::

    import jax
    import dynamics
    import mdoc

    model = dynamics.get("unicycle")
    env = mdoc.load_map("empty")
    config = mdoc.MDOCConfig.create(num_samples=64, num_steps=100, horizon=64)

    # one robot (a batch of one): MDOC
    problem = mdoc.Problem.create(model, env, (-0.8, 0.0), (0.8, 0.0))
    result = mdoc.plan(model, env, [problem], config, key=jax.random.key(0))
    print(mdoc.status_name(result.status[0]), result.states.shape)  # (1, 64, 3)

    # several robots: MDOC-CBS
    starts, goals = mdoc.make_setup(env, "circle", 4)
    problems = mdoc.cbs.make_problems(model, env, starts, goals)
    search = mdoc.cbs.solve(model, env, problems, config, key=jax.random.key(0),
                            options=mdoc.SearchOptions.create(time_limit=60))
    print(search.status)  # "solved", "time_limit", ...

==========================  ===========================================================
single-robot planning       :func:`plan` (``mdoc.planner.plan``), :class:`MDOCConfig`,
                            :class:`Problem`, :func:`stack_problems`, :class:`Spheres`,
                            :class:`PlanResult`, :func:`status_name`
maps and setups             :class:`Map`, :func:`load_map`, :func:`available_maps`,
                            :func:`make_setup`, :func:`available_setups`
multi-robot search          :mod:`cbs` (``cbs.solve``, ``cbs.prioritized.solve``,
                            ``cbs.make_problems``, ``cbs.check_solution``),
                            :class:`SearchOptions`, :class:`SearchResult`
scenario files (task)       :class:`Scenario`, :func:`load_scenario`,
                            :func:`scenario_from_dict`, :func:`solve_scenario`, :func:`to_plan`
baselines, metrics          :mod:`baselines` (CEM, MPPI, RRT*), :mod:`metrics`
errors                      :class:`MdocError` and its subclasses (one-line messages)
==========================  ===========================================================

Dynamics models come from the sibling package ``dynamics`` (``dynamics.get``),
plan files and their independent check from ``verify``.

Every name but the errors is imported on first use, so ``import mdoc`` is
cheap: it imports neither JAX nor CasADi, MuJoCo or FCL.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from mdoc.errors import (
    InfeasibleInstanceError,
    InvalidInputError,
    MdocError,
    MissingDependencyError,
    UnknownNameError,
)

if TYPE_CHECKING:
    from mdoc import baselines, cbs, metrics
    from mdoc.cbs import SearchOptions, SearchResult
    from mdoc.config import MDOCConfig
    from mdoc.constraints import Spheres
    from mdoc.maps import Map, available_maps, load_map
    from mdoc.planner import plan
    from mdoc.problem import Problem, stack_problems
    from mdoc.result import PlanResult, status_name
    from mdoc.scenario import Scenario, load_scenario, scenario_from_dict, solve_scenario, to_plan
    from mdoc.setups import available_setups, make_setup

_LAZY = {
    # name: (module, attribute); attribute None for a submodule
    "plan": ("mdoc.planner", "plan"),
    "MDOCConfig": ("mdoc.config", "MDOCConfig"),
    "Problem": ("mdoc.problem", "Problem"),
    "stack_problems": ("mdoc.problem", "stack_problems"),
    "Spheres": ("mdoc.constraints", "Spheres"),
    "PlanResult": ("mdoc.result", "PlanResult"),
    "status_name": ("mdoc.result", "status_name"),
    "Map": ("mdoc.maps", "Map"),
    "load_map": ("mdoc.maps", "load_map"),
    "available_maps": ("mdoc.maps", "available_maps"),
    "make_setup": ("mdoc.setups", "make_setup"),
    "available_setups": ("mdoc.setups", "available_setups"),
    "cbs": ("mdoc.cbs", None),
    "SearchOptions": ("mdoc.cbs", "SearchOptions"),
    "SearchResult": ("mdoc.cbs", "SearchResult"),
    "Scenario": ("mdoc.scenario", "Scenario"),
    "load_scenario": ("mdoc.scenario", "load_scenario"),
    "scenario_from_dict": ("mdoc.scenario", "scenario_from_dict"),
    "solve_scenario": ("mdoc.scenario", "solve_scenario"),
    "to_plan": ("mdoc.scenario", "to_plan"),
    "baselines": ("mdoc.baselines", None),
    "metrics": ("mdoc.metrics", None),
}

__all__ = [
    "InfeasibleInstanceError",
    "InvalidInputError",
    "MDOCConfig",
    "Map",
    "MdocError",
    "MissingDependencyError",
    "PlanResult",
    "Problem",
    "Scenario",
    "SearchOptions",
    "SearchResult",
    "Spheres",
    "UnknownNameError",
    "available_maps",
    "available_setups",
    "baselines",
    "cbs",
    "load_map",
    "load_scenario",
    "make_setup",
    "metrics",
    "plan",
    "scenario_from_dict",
    "solve_scenario",
    "stack_problems",
    "status_name",
    "to_plan",
]


def __getattr__(name: str) -> Any:
    """Import a public name on first use (PEP 562), then keep it in the module."""
    try:
        module, attribute = _LAZY[name]
    except KeyError:
        raise AttributeError(f"module 'mdoc' has no attribute {name!r}") from None
    value = importlib.import_module(module)
    if attribute is not None:
        value = getattr(value, attribute)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
