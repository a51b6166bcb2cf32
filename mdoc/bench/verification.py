"""The benchmark's ``verify`` column: every solved plan re-checked by ``verify``.

The plan of a solved trial is handed to :func:`verify.verify_plan` as ``mdoc
plan`` would write it (map geometry, radius, model, goals). The checks that
need optional packages run only where those are installed (python-fcl for
FCL, MuJoCo for the replays); the column says which ran.
"""

from __future__ import annotations

import functools
import importlib

import numpy as np


@functools.cache
def available_checks() -> tuple[str, ...]:
    """The check families that can run here: always ``model``, then ``fcl``, ``mujoco``
    (those whose package imports)."""
    found = []
    for name in ("fcl", "mujoco"):
        try:
            importlib.import_module(name)
        except ImportError:
            continue
        found.append(name)
    return ("model", *found)


def verify_cell(model, env, result, goals, *, radius: float) -> str:
    """The ``verify`` cell of one trial.

    Returns ``""`` for an unsolved trial, else ``pass`` or ``fail <first failed
    check>``, followed by the check families that ran in brackets, e.g.
    ``pass [model+fcl+mujoco]``.
    """
    if not result.solved:
        return ""
    import verify
    from verify.planfile import Plan

    states = np.asarray(result.states, np.float64)
    plan = Plan.create(
        states=states,
        controls=np.asarray(result.controls, np.float64),
        starts=states[:, 0],
        goals=np.asarray(goals, np.float64),
        dt=model.dt,
        dynamics=model,
        bounds=np.asarray(env.bounds),
        boxes=np.asarray(env.boxes),
        circles=np.asarray(env.circles),
        robot_radius=radius,
        map_name=env.name,
    )
    families = available_checks()
    verdict = verify.verify_plan(plan, fcl="fcl" in families, mujoco="mujoco" in families)
    ran = "+".join(families)
    if verdict.passed:
        return f"pass [{ran}]"
    return f"fail {verdict.failures[0].name} [{ran}]"
