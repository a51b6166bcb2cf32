"""Model-level checks: the plan against its own dynamics model.

* ``model.residual`` -- re-integrate every stored control from the stored state
  before it, ``step(states[h], controls[h])``, and compare with ``states[h+1]``.
  Each step is checked from the stored state, so an error never accumulates and
  a single teleport shows up at its own step. Limit: ``residual_tol * scale``
  with ``scale = max(1, max |states|)``.
* ``model.control_bounds`` / ``model.state_bounds`` -- the model's boxes, with a
  tolerance ``bound_tol * max(1, |bound|)`` for float32 round-off at a bound.
* ``model.start`` -- ``states[:, 0]`` equals the instance's start states.
* ``model.goal`` -- the final position is within the goal tolerance of the goal
  position (the goal state's position, for state goals).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from verify import _model
from verify.planfile import Plan
from verify.verdict import Check, fmt_time

__all__ = ["model_checks"]


def _names(model: Any, attr: str, n: int, letter: str) -> tuple[str, ...]:
    names = tuple(getattr(model, attr, ()) or ())
    return names if len(names) == n else tuple(f"{letter}[{k}]" for k in range(n))


def _vec(v: np.ndarray) -> str:
    return "[" + ", ".join(f"{x:.4g}" for x in v) + "]"


def residual_check(plan: Plan, model: Any, tol: float = 1e-5) -> Check:
    pred = _model.step(model, plan.states[:, :-1], plan.controls)  # (N, H-1, nx)
    err = np.abs(pred - plan.states[:, 1:])
    scale = max(1.0, float(np.max(np.abs(plan.states))))
    value, limit = float(err.max()), tol * scale
    passed = value <= limit
    i, h, k = np.unravel_index(int(np.argmax(err)), err.shape)
    reason = ""
    if not passed:
        names = _names(model, "state_names", plan.nx, "x")
        where = (
            f"robot {i}, step {h}->{h + 1} ({fmt_time(h * plan.dt)}): state {names[k]!r} is "
            f"{plan.states[i, h + 1, k]:.6g} but the control gives {pred[i, h, k]:.6g}"
        )
        bad = np.argwhere(err.max(axis=2) > limit)
        robots = sorted({int(r) for r in bad[:, 0]})
        reason = (
            f"states the controls cannot produce at {len(bad)} step(s) of robot(s) "
            f"{', '.join(map(str, robots[:8]))}{' ...' if len(robots) > 8 else ''}; "
            f"worst: {where} (residual {value:.3g})"
        )
    return Check("model.residual", passed, value, limit, "state units", "<=", reason)


def _bound_check(
    name: str,
    what: str,
    values: np.ndarray,  # (N, T, n)
    lower: np.ndarray,
    upper: np.ndarray,
    labels: tuple[str, ...],
    dt: float,
    tol: float,
    unit: str,
) -> Check:
    finite = np.concatenate([lower[np.isfinite(lower)], upper[np.isfinite(upper)]])
    # An infinite bound gives an infinite allowance, harmless: its excess is 0 - inf.
    allow_lo = tol * np.maximum(1.0, np.abs(lower))
    allow_hi = tol * np.maximum(1.0, np.abs(upper))
    over = np.maximum(values - upper, 0.0)
    under = np.maximum(lower - values, 0.0)
    excess = np.maximum(over - allow_hi, under - allow_lo)  # > 0 means violated
    violation = np.maximum(over, under)
    value = float(violation.max()) if violation.size else 0.0
    limit = tol * max(1.0, float(np.abs(finite).max()) if finite.size else 1.0)
    passed = not bool(np.any(excess > 0))
    reason = ""
    if not passed:
        i, h, k = np.unravel_index(int(np.argmax(excess)), excess.shape)
        side, bound = (
            ("above its upper", upper[k]) if over[i, h, k] > 0 else ("below its lower", lower[k])
        )
        n_bad = int(np.sum(np.any(excess > 0, axis=2)))
        reason = (
            f"robot {i} {what} {labels[k]!r} = {values[i, h, k]:.6g} at step {h} "
            f"({fmt_time(h * dt)}) is {side} bound {bound:.6g} "
            f"(by {violation[i, h, k]:.3g}; {n_bad} step(s) out of bounds)"
        )
    return Check(name, passed, value, limit, unit, "<=", reason)


def start_check(plan: Plan, tol: float = 1e-6) -> Check:
    err = np.abs(plan.states[:, 0] - plan.starts).max(axis=1)  # (N,)
    scale = max(1.0, float(np.max(np.abs(plan.starts))))
    value, limit = float(err.max()), tol * scale
    passed = value <= limit
    reason = ""
    if not passed:
        i = int(np.argmax(err))
        bad = np.flatnonzero(err > limit)
        reason = (
            f"robot {i} starts at {_vec(plan.states[i, 0])} but its start is "
            f"{_vec(plan.starts[i])} (error {err[i]:.3g}; {len(bad)} robot(s) off their start)"
        )
    return Check("model.start", passed, value, limit, "state units", "<=", reason)


def goal_check(plan: Plan, model: Any, positions: np.ndarray) -> Check:
    final = positions[:, -1]
    goal = plan.goals if plan.goal_is_position else _model.position(model, plan.goals)
    dist = np.linalg.norm(final - goal, axis=1)
    tol = plan.goal_tolerances
    uniform = bool(np.all(tol == tol[0]))
    if uniform:
        value, limit, unit = float(dist.max()), float(tol[0]), "m"
    else:
        value, limit, unit = float(np.max(dist / tol)), 1.0, "x tolerance"
    bad = np.flatnonzero(dist > tol)
    reason = ""
    if bad.size:
        i = int(bad[np.argmax(dist[bad] - tol[bad])])
        reason = (
            f"robot {i} ends at {_vec(final[i])}, {dist[i]:.4g} m from its goal "
            f"{_vec(goal[i])} (tolerance {tol[i]:.4g} m; {bad.size} robot(s) miss their goal)"
        )
    return Check("model.goal", not bad.size, value, limit, unit, "<=", reason)


def model_checks(
    plan: Plan,
    model: Any,
    positions: np.ndarray | None = None,
    *,
    residual_tol: float = 1e-5,
    bound_tol: float = 1e-6,
    start_tol: float = 1e-6,
) -> tuple[Check, ...]:
    """All model-level checks. ``positions`` (N, H, 2) may be passed if already computed."""
    _model.check_dims(plan, model)
    if positions is None:
        positions = _model.trajectory_positions(plan, model)
    controls = _bound_check(
        "model.control_bounds",
        "control",
        plan.controls,
        np.asarray(model.control_lower, dtype=float),
        np.asarray(model.control_upper, dtype=float),
        _names(model, "control_names", plan.nu, "u"),
        plan.dt,
        bound_tol,
        "control units",
    )
    states = _bound_check(
        "model.state_bounds",
        "state",
        plan.states,
        np.asarray(model.state_lower, dtype=float),
        np.asarray(model.state_upper, dtype=float),
        _names(model, "state_names", plan.nx, "x"),
        plan.dt,
        bound_tol,
        "state units",
    )
    return (
        residual_check(plan, model, residual_tol),
        controls,
        states,
        start_check(plan, start_tol),
        goal_check(plan, model, positions),
    )
