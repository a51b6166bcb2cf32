"""``model.residual``: limits per robot, step and component; large values blind no other robot.

The plans here are rolled out in float32, as the planner does, so the stored
states carry exactly the rounding a planner's plan carries.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import dynamics
import verify
from verify.model_check import RESIDUAL_TOL, residual_check, residual_limits
from verify.planfile import Plan

H = 24


def _rollout32(model, start: np.ndarray, controls: np.ndarray) -> np.ndarray:
    """(H, nx) float32 rollout of (H-1, nu) controls, returned as float64."""
    step = jax.jit(model.step)
    x = [jnp.asarray(start, jnp.float32)]
    for u in np.asarray(controls, np.float32):
        x.append(step(x[-1], jnp.asarray(u)))
    return np.asarray(jnp.stack(x), np.float64)


def _plan(model_name: str, starts, controls, bounds) -> Plan:
    model = dynamics.get(model_name)
    controls = np.asarray(controls, np.float32).astype(np.float64)
    states = np.stack([_rollout32(model, s, u) for s, u in zip(starts, controls, strict=True)])
    return Plan.create(
        states=states,
        controls=controls,
        starts=states[:, 0],
        goals=states[:, -1, :2],
        dt=model.dt,
        dynamics=model,
        bounds=bounds,
    )


@pytest.fixture(scope="module")
def wound_heading() -> Plan:
    """Unicycles; robot 0's heading has wound 2e4 rad (3183 turns), robot 1's is ordinary."""
    k = np.arange(H - 1)
    controls = np.stack(
        [
            np.stack([0.5 + 0 * k, 1.5 * np.sin(0.3 * k)], axis=1),
            np.stack([0.6 + 0 * k, -1.9 + 0 * k], axis=1),
        ]
    )
    return _plan("unicycle", [[-0.5, -0.5, 2e4], [0.3, 0.4, 0.2]], controls, [-1, 1, -1, 1])


@pytest.fixture(scope="module")
def large_coordinate() -> Plan:
    """Single integrators on a 1 km corridor: robot 0 near x = 400 m, robot 1 near the origin."""
    k = np.arange(H - 1)
    controls = np.stack(
        [
            np.stack([0.8 + 0 * k, 0.5 * np.cos(0.2 * k)], axis=1),
            np.stack([0.7 + 0 * k, -0.4 + 0 * k], axis=1),
        ]
    )
    return _plan("single_integrator", [[400.0, 0.0], [2.0, 0.5]], controls, [0, 1e3, -1, 1])


def _teleported(plan: Plan, robot: int, step: int, dx: float) -> Plan:
    x = np.array(plan.states)
    x[robot, step:, 0] += dx
    return plan.replace(states=x, goals=x[:, -1, :2])


@pytest.mark.parametrize("name", ["wound_heading", "large_coordinate"])
def test_large_harmless_value_passes_everything(request, name):
    plan = request.getfixturevalue(name)
    assert np.max(np.abs(plan.states)) >= 400
    v = verify.verify_plan(plan)
    assert v.passed, v.table()


@pytest.mark.parametrize("name", ["wound_heading", "large_coordinate"])
@pytest.mark.parametrize("jump", [0.2, 1e-3])
def test_teleport_of_another_robot_fails(request, name, jump):
    plan = _teleported(request.getfixturevalue(name), robot=1, step=9, dx=jump)
    v = verify.verify_plan(plan, fcl=False, mujoco=False)
    check = v["model.residual"]
    assert not check.passed
    assert "robot(s) 1;" in check.reason and "worst: robot 1, step 8->9" in check.reason
    assert "state 'x'" in check.reason
    assert check.value == pytest.approx(jump, abs=1e-6) and check.unit == "m"
    assert check.limit < 1e-5  # robot 1's own limit, not one scaled by robot 0's values


def test_teleport_of_the_large_robot_itself_fails(wound_heading):
    v = verify.verify_plan(_teleported(wound_heading, 0, 5, 1e-3), fcl=False, mujoco=False)
    assert "worst: robot 0, step 4->5" in v["model.residual"].reason


def test_wound_heading_compared_modulo_turns(wound_heading):
    """Robot 1's headings stored wrapped to [-pi, pi) differ from the rollout by whole turns."""
    x = np.array(wound_heading.states)
    x[1, :, 2] = np.mod(x[1, :, 2] + np.pi, 2 * np.pi) - np.pi
    assert np.ptp(np.round((wound_heading.states[1, :, 2] - x[1, :, 2]) / (2 * np.pi))) > 0
    plan = wound_heading.replace(states=x, starts=x[:, 0])
    check = residual_check(plan, dynamics.get("unicycle"))
    assert check.passed, check.reason


def test_heading_error_is_not_hidden_by_wrapping(wound_heading):
    x = np.array(wound_heading.states)
    x[1, 7:, 2] += 0.05  # rad: a 0.05 rad jump, not a whole turn
    check = residual_check(wound_heading.replace(states=x), dynamics.get("unicycle"))
    assert not check.passed and "robot 1, step 6->7" in check.reason
    assert "'theta'" in check.reason and check.unit == "rad"
    assert check.value == pytest.approx(0.05, abs=1e-6)


def test_limits_follow_each_component():
    """A component's limit grows with its own magnitudes and its Jacobian terms only."""
    x0 = np.array([[1.0, 2e4]])
    x1 = np.array([[1.5, 2e4]])
    u = np.array([[0.5]])
    a = np.array([[[1.0, 0.0], [0.0, 1.0]]])
    b = np.array([[[1.0], [0.0]]])
    limit = residual_limits(x0, u, x1, a, b, RESIDUAL_TOL)
    np.testing.assert_allclose(limit[0, 0], RESIDUAL_TOL * (1 + 1.5 + 1.0 + 0.5))
    np.testing.assert_allclose(limit[0, 1], RESIDUAL_TOL * (1 + 4e4))
    a[0, 0, 1] = 1e-3  # component 0 now depends on component 1
    np.testing.assert_allclose(
        residual_limits(x0, u, x1, a, b, RESIDUAL_TOL)[0, 0], RESIDUAL_TOL * (1 + 1.5 + 21 + 0.5)
    )


def test_residual_tol_is_tunable(large_coordinate):
    plan = _teleported(large_coordinate, 1, 9, 1e-3)
    assert not verify.verify_plan(plan, fcl=False, mujoco=False).passed
    loose = verify.verify_plan(plan, fcl=False, mujoco=False, residual_tol=1e-3, resolution=1.0)
    assert loose["model.residual"].passed
    coarse = verify.verify_plan(plan, fcl=False, mujoco=False, residual_tol=1e-3)
    assert "values too large to check in float32" in coarse["model.residual"].reason


@pytest.mark.parametrize(
    ("model_name", "start", "bounds", "what"),
    [
        ("single_integrator", [3e4, 0.0], [0, 4e4, -1, 1], "3e4 m coordinate"),
        ("unicycle", [0.0, 0.0, 1e6], [-1, 1, -1, 1], "heading wound 1e6 rad"),
    ],
)
def test_values_too_large_to_resolve_fail(model_name, start, bounds, what):
    """Float32 rounding alone moves these robots by more than 1 mm a step: not checkable."""
    controls = np.tile([0.5, 0.3], (1, H - 1, 1))
    plan = _plan(model_name, [start], controls, bounds)
    check = verify.verify_plan(plan, fcl=False, mujoco=False)["model.residual"]
    assert not check.passed, what
    assert "values too large to check in float32" in check.reason
    assert "states the controls cannot produce" not in check.reason  # its rollout is exact
    assert f"at {H - 1} step(s) of robot(s) 0;" in check.reason
    assert check.value > check.limit == 1e-3 and check.unit == "m"
