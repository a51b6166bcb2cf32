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
                            ``cbs.pbs.solve``, ``cbs.make_problems``, ``cbs.check_solution``),
                            :class:`SearchOptions`, :class:`SearchResult`
scenario files (task)       :class:`Scenario`, :func:`load_scenario`,
                            :func:`scenario_from_dict`, :func:`solve_scenario`, :func:`to_plan`,
                            :func:`instance_of` (what ``verify`` checks a plan against)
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

from mdoc.errors import InfeasibleInstanceError as InfeasibleInstanceError
from mdoc.errors import InvalidInputError as InvalidInputError
from mdoc.errors import MdocError as MdocError
from mdoc.errors import MissingDependencyError as MissingDependencyError
from mdoc.errors import UnknownNameError as UnknownNameError

if TYPE_CHECKING:  # what the lazy names are, for type checkers (``X as X``: a re-export)
    from mdoc import baselines as baselines
    from mdoc import cbs as cbs
    from mdoc import metrics as metrics
    from mdoc.cbs import SearchOptions as SearchOptions
    from mdoc.cbs import SearchResult as SearchResult
    from mdoc.config import MDOCConfig as MDOCConfig
    from mdoc.constraints import Spheres as Spheres
    from mdoc.maps import Map as Map
    from mdoc.maps import available_maps as available_maps
    from mdoc.maps import load_map as load_map
    from mdoc.planner import plan as plan
    from mdoc.problem import Problem as Problem
    from mdoc.problem import stack_problems as stack_problems
    from mdoc.result import PlanResult as PlanResult
    from mdoc.result import status_name as status_name
    from mdoc.scenario import Scenario as Scenario
    from mdoc.scenario import instance_of as instance_of
    from mdoc.scenario import load_scenario as load_scenario
    from mdoc.scenario import scenario_from_dict as scenario_from_dict
    from mdoc.scenario import solve_scenario as solve_scenario
    from mdoc.scenario import to_plan as to_plan
    from mdoc.setups import available_setups as available_setups
    from mdoc.setups import make_setup as make_setup

_SUBMODULES = ("baselines", "cbs", "metrics")
_NAMES = {
    "mdoc.planner": ("plan",),
    "mdoc.config": ("MDOCConfig",),
    "mdoc.problem": ("Problem", "stack_problems"),
    "mdoc.constraints": ("Spheres",),
    "mdoc.result": ("PlanResult", "status_name"),
    "mdoc.maps": ("Map", "load_map", "available_maps"),
    "mdoc.setups": ("make_setup", "available_setups"),
    "mdoc.cbs": ("SearchOptions", "SearchResult"),
    "mdoc.scenario": (
        "Scenario",
        "load_scenario",
        "scenario_from_dict",
        "solve_scenario",
        "to_plan",
        "instance_of",
    ),
}
_LAZY = {name: (module, name) for module, names in _NAMES.items() for name in names}
_LAZY.update({name: (f"mdoc.{name}", None) for name in _SUBMODULES})
"""name -> (module, attribute), attribute None for a submodule: imported on first use."""

__all__ = sorted(
    [
        "InfeasibleInstanceError",
        "InvalidInputError",
        "MdocError",
        "MissingDependencyError",
        "UnknownNameError",
        *_LAZY,
    ]
)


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
