"""Declare a discrete-time model with ``ModelSpec.discrete``, plan with it and check the plan.

Run: ``python examples/discrete_drag.py`` (under a minute on 2 CPU cores, most of it
compiling). The file is also a plugin: ``mdoc dynamics --plugin examples/discrete_drag.py``
lists the model with its ``drag`` parameter, and
``mdoc plan empty --plugin examples/discrete_drag.py --dynamics drag_point`` plans with it.

A continuous-time model gives ``xdot`` and lets an integrator make the step; a
discrete-time model gives the step ``x_next = f(x, u; p)`` itself. Here it is the exact
solution over one step of a planar point mass with linear drag, ``dv/dt = a - c v``,
under a constant acceleration ``a`` (zero-order hold) -- which no fixed-step
integrator reproduces. With ``e = exp(-c dt)`` and ``g = (1 - e) / c``::

    v' = e v + g a
    p' = p + g v + (dt - g) / c * a

A discrete model has no integrator to create the time step, so its ``params`` must
declare ``dt`` (symbol and default [s]) next to its own parameters.
"""

from __future__ import annotations

import argparse

import casadi as ca
import jax
import numpy as np

import dynamics
import mdoc

START = (-0.6, -0.5)  # [m], at rest
GOAL = (0.6, 0.5)  # [m]
GOAL_TOLERANCE = 0.05  # [m]


def drag_point() -> dynamics.ModelSpec:
    """Point mass with linear drag ``c`` [1/s] (> 0), acceleration control, exact steps."""
    x, y, vx, vy = (ca.SX.sym(n) for n in ("x", "y", "vx", "vy"))
    ax, ay = ca.SX.sym("ax"), ca.SX.sym("ay")
    dt, drag = ca.SX.sym("dt"), ca.SX.sym("drag")
    e = ca.exp(-drag * dt)
    g = (1 - e) / drag
    h = (dt - g) / drag
    return dynamics.ModelSpec.discrete(
        "drag_point",
        state=ca.vertcat(x, y, vx, vy),
        control=ca.vertcat(ax, ay),
        next_state=ca.vertcat(
            x + g * vx + h * ax, y + g * vy + h * ay, e * vx + g * ax, e * vy + g * ay
        ),
        position=ca.vertcat(x, y),
        params={"dt": (dt, dynamics.DEFAULT_DT), "drag": (drag, 1.0)},
        control_lower=(-1.0, -1.0),
        control_upper=(1.0, 1.0),
        state_lower=(-ca.inf, -ca.inf, -1.0, -1.0),
        state_upper=(ca.inf, ca.inf, 1.0, 1.0),
        state_units=("m", "m", "m/s", "m/s"),
        control_units=("m/s^2", "m/s^2"),
        description="planar point mass with linear drag, exact discrete steps",
    )


def exact_step(x: np.ndarray, u: np.ndarray, dt: float, drag: float) -> np.ndarray:
    """The same step in NumPy, written from the formula (not from the generated code)."""
    e = np.exp(-drag * dt)
    g = (1 - e) / drag
    h = (dt - g) / drag
    return np.concatenate([x[:2] + g * x[2:] + h * u, e * x[2:] + g * u])


def register_drag_point() -> dynamics.Model:
    """Register ``drag_point`` once (calling again is fine); return it with default parameters."""
    if "drag_point" not in dynamics.available():
        dynamics.register(drag_point)
    return dynamics.get("drag_point")


def plan_drag_point(
    *, num_samples: int = 64, num_steps: int = 100, horizon: int = 64, seed: int = 0
) -> dict[str, float | str]:
    """Plan START -> GOAL on the ``empty`` map with ``mdoc.plan``; check the plan in NumPy.

    The controls are re-integrated with :func:`exact_step` to get the goal error and
    the largest state mismatch. Returns those numbers and the planner's status.
    """
    model = register_drag_point()
    env = mdoc.load_map("empty")
    problem = mdoc.Problem.create(model, env, START, GOAL, goal_tolerance=GOAL_TOLERANCE)
    config = mdoc.MDOCConfig.create(num_samples=num_samples, num_steps=num_steps, horizon=horizon)
    result = mdoc.plan(model, env, [problem], config, key=jax.random.key(seed))
    states = np.asarray(result.states[0], np.float64)
    controls = np.asarray(result.controls[0], np.float64)
    params = dict(model.params)
    rolled = [states[0]]
    for u in controls:
        rolled.append(exact_step(rolled[-1], u, params["dt"], params["drag"]))
    rolled = np.stack(rolled)
    return {
        "status": mdoc.status_name(int(result.status[0])),
        "goal_error": float(np.linalg.norm(rolled[-1, :2] - GOAL)),
        "state_mismatch": float(np.max(np.abs(rolled - states))),
        "clearance": float(result.clearance[0]),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=64, help="M, candidates per step")
    parser.add_argument("--steps", type=int, default=100, help="K, reverse diffusion steps")
    parser.add_argument("--horizon", type=int, default=64, help="H, states per trajectory")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    model = register_drag_point()
    print(f"{model.name}: nx={model.nx}, nu={model.nu}, params={model.params}")
    report = plan_drag_point(
        num_samples=args.samples, num_steps=args.steps, horizon=args.horizon, seed=args.seed
    )
    for key, value in report.items():
        print(f"{key:>16}: {value}")
    ok = (
        report["goal_error"] <= GOAL_TOLERANCE
        and report["state_mismatch"] <= 1e-4
        and report["clearance"] >= 0
    )
    print("goal reached, plan consistent with the exact step" if ok else "CHECK FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
else:
    # Loaded as a plugin file (mdoc dynamics --plugin ...): register on import.
    register_drag_point()
