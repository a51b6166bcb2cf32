"""db-CBS / dynobench interchange (docs/design.md, "Interchange formats").

Instance files (``environment`` + ``robots``) become mdoc scenarios::

    environment:
      min: [0, 0]
      max: [3, 1.5]
      obstacles:
        - {type: box, center: [1.5, 0.75], size: [0.3, 0.3]}
    robots:
      - {type: unicycle1_v0, start: [0.5, 0.5, 0], goal: [2.5, 1.0, 0]}

Robot types map to mdoc models by prefix (:data:`ROBOT_TYPES`); all robots of
one instance must share a model, since mdoc plans a team of one model. Starts
are full states in the model's state order (dynobench and mdoc agree for these
three models); the scenario's goals are their positions, the first two entries,
and :func:`instance_goal_states` gives the full goal states (a unicycle's
heading, a double integrator's zero velocity) for ``Problem.create(goal_state=...)``,
so that a plan can reach what db-CBS checks. Extra
coordinates of 3-D obstacles (a z centre / height) are dropped. Robot radius,
planner and search options come from the caller (dynobench describes robots by
type, not by a disk radius).

Results go the other way with :func:`write_result`: ``result: [{states,
actions}]`` per robot, ``len(states) == len(actions) + 1``.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from mdoc._output import atomic_output
from mdoc.errors import InvalidInputError
from mdoc.scenario import DEFAULT_RADIUS, Scenario, read_yaml, scenario_from_dict

__all__ = [
    "ROBOT_TYPES",
    "instance_goal_states",
    "instance_to_scenario",
    "is_instance",
    "load_instance",
    "write_result",
]

ROBOT_TYPES: tuple[tuple[str, str], ...] = (
    ("unicycle_first_order", "unicycle"),
    ("unicycle1", "unicycle"),
    ("double_integrator", "double_integrator"),
    ("integrator2_2d", "double_integrator"),
    ("single_integrator", "single_integrator"),
    ("integrator1_2d", "single_integrator"),
)
"""(dynobench type prefix, mdoc model) pairs, first match wins."""


def is_instance(data: Any) -> bool:
    """True for parsed data in the dynobench instance layout (an ``environment`` key)."""
    return isinstance(data, Mapping) and "environment" in data


def _model_for(robot_type: Any, where: str) -> str:
    for prefix, model in ROBOT_TYPES:
        if isinstance(robot_type, str) and robot_type.startswith(prefix):
            return model
    known = ", ".join(sorted({p + "*" for p, _ in ROBOT_TYPES}))
    raise InvalidInputError(
        f"{where}.type {robot_type!r} has no mdoc model; supported types: {known}"
        " (or choose a model with --dynamics)"
    )


def _pair(value: Any, where: str) -> list:
    if not isinstance(value, list) or len(value) < 2:
        raise InvalidInputError(f"{where} must be a list of at least 2 numbers, got {value!r}")
    return value[:2]


def instance_to_scenario(
    data: Any,
    *,
    source: str = "instance",
    name: str = "instance",
    radius: float = DEFAULT_RADIUS,
    dynamics: str | None = None,
    params: Mapping[str, float] | None = None,
    planner: Mapping[str, Any] | None = None,
    search: Mapping[str, Any] | None = None,
    seed: int = 0,
) -> Scenario:
    """A validated scenario from a parsed dynobench instance.

    Args:
      data: the parsed instance.
      source: prefix of error messages.
      name: scenario name.
      radius: robot radius R [m] of every robot.
      dynamics: model name; default: from the robot types.
      params: parameters of the model (e.g. ``{"dt": 0.05}``).
      planner: planner options (``MDOCConfig`` names).
      search: multi-robot search options.
      seed: planner seed.

    Raises:
      InvalidInputError: ``"<source>: <field> <problem>"``.
    """
    if not isinstance(data, Mapping):
        raise InvalidInputError(f"{source}: expected a mapping at the top level")
    unknown = sorted(set(data) - {"name", "environment", "robots"})
    if unknown:
        raise InvalidInputError(f"{source}: unknown key {unknown[0]!r} in the instance")
    env = data["environment"]
    if not isinstance(env, Mapping) or "min" not in env or "max" not in env:
        raise InvalidInputError(f"{source}: environment needs 'min' and 'max'")
    lo = _pair(env["min"], f"{source}: environment.min")
    hi = _pair(env["max"], f"{source}: environment.max")
    boxes = []
    for i, ob in enumerate(env.get("obstacles") or []):
        where = f"{source}: environment.obstacles[{i}]"
        if not isinstance(ob, Mapping) or ob.get("type") != "box":
            raise InvalidInputError(f"{where} must be a box ({{type: box, center, size}})")
        boxes.append(
            {
                "center": _pair(ob.get("center"), f"{where}.center"),
                "size": _pair(ob.get("size"), f"{where}.size"),
            }
        )
    robots = data.get("robots")
    if not isinstance(robots, list) or not robots:
        raise InvalidInputError(f"{source}: robots must be a non-empty list")
    models = set()
    entries = []
    for i, robot in enumerate(robots):
        where = f"robots[{i}]"
        if not isinstance(robot, Mapping) or not {"start", "goal"} <= set(robot):
            raise InvalidInputError(f"{source}: {where} needs 'start' and 'goal'")
        if dynamics is None:
            models.add(_model_for(robot.get("type"), f"{source}: {where}"))
        entries.append({"start": robot["start"], "goal": _pair(robot["goal"], f"{where}.goal")})
    if len(models) > 1:
        raise InvalidInputError(
            f"{source}: robots use different models ({', '.join(sorted(models))});"
            " mdoc plans a team of one model"
        )
    scenario = {
        "name": str(data.get("name", name)),
        "map": {
            "name": str(data.get("name", name)),
            "bounds": [lo[0], hi[0], lo[1], hi[1]],
            "boxes": boxes,
        },
        "robots": entries,
        "radius": radius,
        "dynamics": {
            "name": dynamics if dynamics is not None else models.pop(),
            "params": dict(params or {}),
        },
        "planner": dict(planner or {}),
        "search": dict(search or {}),
        "seed": seed,
    }
    return scenario_from_dict(scenario, source=source, name=name)


def instance_goal_states(data: Any, nx: int, *, source: str = "instance") -> list[list[float]]:
    """Each robot's goal state as the instance gives it, ``nx`` numbers per robot.

    A goal of only 2 entries (a position) gets NaN (free) in the other
    components, the convention of ``Problem.create(goal_state=...)``.

    Raises:
      InvalidInputError: a goal that is not a list of 2 or ``nx`` numbers.
    """
    robots = data.get("robots") if isinstance(data, Mapping) else None
    if not isinstance(robots, list):
        raise InvalidInputError(f"{source}: robots must be a non-empty list")
    states = []
    for i, robot in enumerate(robots):
        goal = robot.get("goal") if isinstance(robot, Mapping) else None
        where = f"{source}: robots[{i}].goal"
        if not isinstance(goal, list) or len(goal) not in (2, nx):
            raise InvalidInputError(f"{where} must be a list of 2 or {nx} numbers, got {goal!r}")
        if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in goal):
            raise InvalidInputError(f"{where} must be a list of numbers, got {goal!r}")
        states.append([float(v) for v in goal] + [float("nan")] * (nx - len(goal)))
    return states


def load_instance(path: str | os.PathLike, **options: Any) -> Scenario:
    """Read a dynobench instance file; ``options`` as for :func:`instance_to_scenario`."""
    p = Path(path)
    return instance_to_scenario(
        read_yaml(p, "instance"), source=f"instance {p.name}", name=p.stem, **options
    )


def write_result(plan: Any, path: str | os.PathLike) -> Path:
    """Write a :class:`verify.planfile.Plan` as a dynobench result YAML, atomically."""
    from verify.planfile import write_dynobench_result

    out = Path(path)
    with atomic_output(out) as tmp:
        write_dynobench_result(plan, tmp)
    return out
