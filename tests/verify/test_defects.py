"""Planted defects: each one is caught, by the right check, with the right reason.

Every defect names the checks that must fail and those allowed to fail as a
consequence (e.g. a tunnelling pair also collides in the dynamic replay); all
other checks must pass, so a defect is never reported for the wrong reason.
"""

from __future__ import annotations

import numpy as np
import pytest

import verify
from verify.fcl_check import fcl_check
from verify.planfile import Plan

DT = 0.25  # the conftest plans' time step [s]
DYNAMIC = {"mujoco.dynamic_contacts", "mujoco.tracking"}


def _verdict(plan: Plan, must: set[str], may: set[str] = frozenset()) -> verify.Verdict:
    v = verify.verify_plan(plan)
    failed = {c.name for c in v.failures}
    assert not v.passed
    assert must <= failed, f"expected {must} to fail, failed: {failed}"
    assert failed <= must | may, f"unexpected failures: {failed - must - set(may)}"
    return v


def test_valid_base_plan_passes(base_plan):
    v = verify.verify_plan(base_plan)
    assert v.passed, v.table()
    assert v["fcl.workspace"].value == pytest.approx(0.35)  # robot 0 at y = -0.6
    assert v["mujoco.tracking"].value < v["mujoco.tracking"].limit


def test_tunnelling_robots_caught_between_waypoints(waypoint_plan, base_waypoints):
    w = base_waypoints
    # Robot 1 waits at (0, -0.725), then jumps to (0, -0.475) while robot 0 passes
    # (-0.125, -0.6) -> (0.125, -0.6): 0.177 m apart at both states, same point mid-step.
    w[0, :, 0] = -0.875 + 0.25 * np.arange(6)
    w[1] = [(0.0, -0.725)] * 4 + [(0.0, -0.475)] * 2
    v = _verdict(waypoint_plan(w), {"fcl.continuous_robot", "mujoco.kinematic_contacts"}, DYNAMIC)
    assert v["fcl.robot_clearance"].passed and v["fcl.robot_clearance"].value > 0.07
    reason = v["fcl.continuous_robot"].reason
    assert "robots 0 and 1 touch" in reason and "between steps 3 and 4" in reason
    # Closed form: the gap sqrt(2) |0.25 s - 0.125| reaches 2R = 0.1 at s = 0.5 - 0.2 sqrt(2).
    (contact,) = fcl_check(waypoint_plan(w), np.asarray(w, dtype=float))[1].continuous_robot
    assert contact.time_s == pytest.approx((3 + 0.5 - 0.2 * np.sqrt(2)) * DT, abs=1e-6)
    assert contact.clearance == pytest.approx(-0.1, abs=1e-6)  # centres meet mid-step
    assert "robots 0 and 1" in v["mujoco.kinematic_contacts"].reason


def test_corner_cut_caught_between_waypoints(waypoint_plan, base_waypoints):
    w = base_waypoints
    # Diagonal past the box corner (0.2, 0.2): 0.08 m clear at both states,
    # 0.029 m deep at mid-step.
    w[0] = [(0.1, 0.33)] * 3 + [(0.33, 0.1)] * 3
    plan = waypoint_plan(w)
    v = _verdict(plan, {"fcl.continuous_obstacle", "mujoco.kinematic_contacts"}, DYNAMIC)
    assert v["fcl.obstacle_clearance"].passed
    assert v["fcl.obstacle_clearance"].value == pytest.approx(0.08, abs=1e-6)
    reason = v["fcl.continuous_obstacle"].reason
    assert "robot 0 touches box 0" in reason and "between steps 2 and 3" in reason
    assert "robot 0 touches box 0" in v["mujoco.kinematic_contacts"].reason
    # Deepest at mid-step: the centre (0.215, 0.215) is 0.015 sqrt(2) m from the corner.
    depth = float(v["fcl.continuous_obstacle"].reason.split("clearance ")[1].split(" m")[0])
    assert depth == pytest.approx(np.hypot(0.015, 0.015) - 0.05, abs=2e-3)


def test_teleport_caught_by_residual(base_plan):
    x = np.array(base_plan.states)
    x[0, 3:, 0] += 0.15  # robot 0 jumps 0.15 m in x between steps 2 and 3
    plan = base_plan.replace(states=x, goals=x[:, -1])
    v = _verdict(plan, {"model.residual"}, DYNAMIC)
    reason = v["model.residual"].reason
    assert "robot 0, step 2->3" in reason and "'x'" in reason
    assert v["model.residual"].value == pytest.approx(0.15, abs=1e-9)


def test_control_over_bound(waypoint_plan, base_waypoints):
    w = base_waypoints
    w[1, 3:, 1] += 0.375 - 0.16  # step 2 of robot 1 covers 0.375 m: vy = 1.5 m/s
    v = _verdict(waypoint_plan(w), {"model.control_bounds"})
    reason = v["model.control_bounds"].reason
    assert "robot 1 control 'vy' = 1.5 at step 2" in reason and "upper bound 1" in reason
    assert v["model.control_bounds"].value == pytest.approx(0.5)


def test_missed_goal(base_plan):
    goals = np.array(base_plan.goals)
    goals[0] += [0.0, 0.2]
    v = _verdict(base_plan.replace(goals=goals), {"model.goal"})
    assert "robot 0 ends at" in v["model.goal"].reason
    assert v["model.goal"].value == pytest.approx(0.2)


def test_start_inside_obstacle(waypoint_plan, base_waypoints):
    w = base_waypoints
    w[0] = [(0.1, 0.15 + 0.2 * min(h, 2)) for h in range(6)]  # leaves the box upward
    v = _verdict(
        waypoint_plan(w),
        {"fcl.obstacle_clearance", "mujoco.kinematic_contacts"},
        {"fcl.continuous_obstacle"} | DYNAMIC,
    )
    reason = v["fcl.obstacle_clearance"].reason
    assert "robot 0 touches box 0 at t=0.000 s (step 0)" in reason
    # Centre 0.05 m inside the top face: signed distance -(0.05 + R).
    assert v["fcl.obstacle_clearance"].value == pytest.approx(-0.1, abs=1e-4)


def test_start_mismatch(base_plan):
    starts = np.array(base_plan.starts)
    starts[1] += 0.01
    v = _verdict(base_plan.replace(starts=starts), {"model.start"})
    assert "robot 1 starts at" in v["model.start"].reason
