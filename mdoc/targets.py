"""What ``mdoc plan TARGET`` names: a built-in map or scenario, a map file, a scenario file or
a dynobench instance file, each read by its own reader (:mod:`mdoc.scenario`,
:mod:`mdoc.dynobench`) into one validated scenario.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from mdoc import dynobench
from mdoc._input import read_yaml
from mdoc.maps import available_maps
from mdoc.scenario import (
    MAP_SETUP,
    Overrides,
    Scenario,
    available_scenarios,
    builtin_scenario,
    scenario_from_dict,
)

__all__ = ["load_target"]


def load_target(target: str, overrides: Overrides | None = None) -> Scenario:
    """The scenario of what ``mdoc plan TARGET`` is given, with ``overrides`` applied.

    ``target`` is a built-in map or scenario name, a map file, a scenario file
    or a dynobench instance file. A map gets the robots of :data:`MAP_SETUP`.
    """
    overrides = Overrides() if overrides is None else overrides
    path = Path(target)
    is_map = target in available_maps()
    if not is_map and target in available_scenarios():
        path = builtin_scenario(target)
    data = None
    if not is_map and path.suffix.lower() in (".yaml", ".yml", ".json"):
        data = read_yaml(path, "input")
    if dynobench.is_instance(data):
        return dynobench.instance_to_scenario(
            data, source=f"instance {path.name}", name=path.stem, overrides=overrides
        )
    if isinstance(data, Mapping) and {"map", "robots", "setup"} & set(data):
        return scenario_from_dict(
            data,
            source=f"scenario {path.name}",
            name=path.stem,
            base=path.parent,
            overrides=overrides,
        )
    bare = {"map": target, "setup": dict(MAP_SETUP)}
    return scenario_from_dict(bare, source="input", name=path.stem, overrides=overrides)
