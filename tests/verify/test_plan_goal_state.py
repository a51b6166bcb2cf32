"""Full goal states: plan-file keys, round trip, defaults and the ``model.goal_state`` check."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import dynamics
import verify
from verify.model_check import goal_state_check, goal_state_tolerances
from verify.planfile import PlanFormatError, plan_from_dict, plan_to_dict, read_plan, write_plan

DATA = Path(__file__).parent / "data" / "valid"
UNICYCLE = DATA / "unicycle-empty.json"


def _uni():
    return dynamics.get("unicycle")


@pytest.fixture(scope="module")
def unicycle():
    return read_plan(UNICYCLE)


def _with_goal_state(plan, heading_offset: float, tolerance=None):
    """Robot 0 must end at its final position with heading ``final + offset``."""
    g = np.full((plan.num_robots, plan.nx), np.nan)
    g[0] = plan.states[0, -1]
    g[0, 2] += heading_offset
    return plan.replace(goal_states=g, goal_state_tolerance=tolerance)


def test_old_files_read_without_goal_states_and_pass(unicycle):
    assert "goal_state" not in UNICYCLE.read_text(encoding="utf-8")
    assert unicycle.goal_states.shape == (2, 3) and np.all(np.isnan(unicycle.goal_states))
    assert np.all(np.isnan(unicycle.goal_state_tolerance)) and not unicycle.has_goal_states
    v = verify.verify_plan(unicycle)
    assert v.passed, v.table()
    assert v["model.goal_state"].info == "no robot has a goal state"


def test_round_trip_with_nulls(tmp_path, unicycle):
    tol = np.full((2, 3), np.nan)
    tol[0] = [0.02, 0.03, 0.2]
    g = np.full((2, 3), np.nan)
    g[0] = [0.1, 0.2, 3.0]
    g[1, 2] = -1.0  # robot 1: heading only, default tolerances
    plan = unicycle.replace(goal_states=g, goal_state_tolerance=tol)
    path = write_plan(plan, tmp_path / "plan.json")
    robots = json.loads(path.read_text(encoding="utf-8"))["robots"]
    assert robots[0]["goal_state"] == [0.1, 0.2, 3.0]
    assert robots[0]["goal_state_tolerance"] == [0.02, 0.03, 0.2]
    assert robots[1]["goal_state"] == [None, None, -1.0]
    assert "goal_state_tolerance" not in robots[1]
    assert '"goal_state": [null, null, -1.0]' in path.read_text(encoding="utf-8")  # one line
    back = read_plan(path)
    np.testing.assert_array_equal(back.goal_states, g)
    np.testing.assert_array_equal(back.goal_state_tolerance, tol)
    assert plan_to_dict(back) == plan_to_dict(plan)


def test_heading_off_by_0_3_rad_fails(unicycle):
    v = verify.verify_plan(_with_goal_state(unicycle, 0.3), fcl=False, mujoco=False)
    check = v["model.goal_state"]
    assert not check.passed and not v.passed
    assert "robot 0 ends with 'theta'" in check.reason and "0.3 rad from its goal" in check.reason
    assert "tolerance 0.1 rad" in check.reason  # the default for a heading
    assert check.value == pytest.approx(3.0) and check.limit == 1.0
    assert v["model.goal"].passed  # the position goal alone is met


def test_heading_compared_modulo_turns_and_tolerance_given(unicycle):
    assert goal_state_check(_with_goal_state(unicycle, 0.05 + 6 * math.pi), _uni()).passed
    tol = np.full((2, 3), np.nan)
    tol[0] = [0.05, 0.05, 0.5]
    assert goal_state_check(_with_goal_state(unicycle, 0.3, tol), _uni()).passed


def test_default_tolerances_by_unit(unicycle):
    di = verify.read_plan(DATA / "double_integrator-empty.json")
    model = dynamics.get("double_integrator")
    np.testing.assert_allclose(goal_state_tolerances(di, model), [[0.05, 0.05, 0.1, 0.1]] * 2)
    looser = di.replace(goal_tolerance=0.2)
    np.testing.assert_allclose(goal_state_tolerances(looser, model)[0], [0.2, 0.2, 0.1, 0.1])
    np.testing.assert_allclose(goal_state_tolerances(unicycle, _uni()), [[0.05, 0.05, 0.1]] * 2)


def test_velocity_goal_state_checked():
    di = verify.read_plan(DATA / "double_integrator-empty.json")
    g = np.full((2, 4), np.nan)
    g[1, 2:] = di.states[1, -1, 2:] + [0.0, 0.15]  # robot 1 must end with vy 0.15 m/s more
    check = goal_state_check(di.replace(goal_states=g), dynamics.get("double_integrator"))
    assert not check.passed and "robot 1 ends with 'vy'" in check.reason
    assert "0.15 m/s from its goal" in check.reason


@pytest.mark.parametrize(
    "edit, message",
    [
        (lambda r: r.update(goal_state=[0, 0]), r"robots\[0\].goal_state: expected 3 entries"),
        (lambda r: r.update(goal_state=[0, "x", None]), r"robots\[0\].goal_state: expected a rect"),
        (lambda r: r.update(goal_state=[0, 0, float("nan")]), "write null for a free component"),
        (lambda r: r.update(goal_state=[0, 0, float("inf")]), "non-finite"),
        (
            lambda r: r.update(goal_state=[0, None, 1], goal_state_tolerance=[0.1, 0.1, 0.1]),
            "a tolerance for a free",
        ),
        (
            lambda r: r.update(goal_state=[0, 0, 1], goal_state_tolerance=[0.1, None, 0.1]),
            r"null where robots\[0\].goal_state is a number",
        ),
        (
            lambda r: r.update(goal_state=[0, 0, 1], goal_state_tolerance=[0.1, 0.1, -1]),
            "tolerances must be positive",
        ),
        (lambda r: r.update(goal_states=[0, 0, 1]), "did you mean 'goal_state'"),
    ],
)
def test_malformed_goal_states_are_one_line_errors(edit, message):
    data = json.loads(UNICYCLE.read_text(encoding="utf-8"))
    edit(data["robots"][0])
    with pytest.raises(PlanFormatError, match=message) as e:
        plan_from_dict(data)
    assert "\n" not in str(e.value)
