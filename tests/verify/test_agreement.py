"""FCL, MuJoCo and closed-form geometry agree on random sphere/box/circle cases.

Each case is a static one-robot (or two-robot) plan in a large workspace with one
obstacle, so the only pair near the robot is the one under test. Measured:
MuJoCo's sphere-box and sphere-sphere colliders match the closed form to
round-off; FCL's GJK/EPA (libccd) to a few 1e-6 m, separations included.
"""

from __future__ import annotations

import numpy as np
import pytest

from verify.fcl_check import fcl_check
from verify.mujoco_replay import kinematic_replay
from verify.planfile import Plan

CASES = 60
BOUNDS = [-5.0, 5.0, -5.0, 5.0]  # walls far beyond the 1 m MuJoCo margin


def box_distance(p, r, box) -> float:
    """Signed distance of a disk (centre p, radius r) to a box (cx, cy, sx, sy) [m]."""
    q = np.abs(np.asarray(p) - box[:2]) - 0.5 * np.asarray(box[2:])
    return float(np.linalg.norm(np.maximum(q, 0.0)) + min(max(q[0], q[1]), 0.0) - r)


def _static(points, radii, boxes=(), circles=()) -> Plan:
    x = np.repeat(np.asarray(points, dtype=np.float64)[:, None], 2, axis=1)  # (N, 2, 2)
    return Plan.create(
        states=x,
        controls=np.zeros((len(points), 1, 2)),
        starts=x[:, 0],
        goals=x[:, -1],
        dt=0.1,
        dynamics="single_integrator",
        bounds=BOUNDS,
        boxes=list(boxes) or None,
        circles=list(circles) or None,
        robot_radius=list(radii),
    )


def _measure(plan: Plan) -> tuple[float, float]:
    """(FCL, MuJoCo) smallest signed distance of the plan's one pair [m]."""
    positions = np.asarray(plan.states)
    report = fcl_check(plan, positions, margin=0.25)[1]
    values = np.concatenate([report.robot_clearance.ravel(), report.obstacle_clearance.ravel()])
    mj = kinematic_replay(plan, positions, None, substeps=1, margin=1.0).min_clearance
    return float(np.nanmin(values)), mj


FCL_TOL = 1e-5  # m
MUJOCO_TOL = 1e-12  # m


@pytest.mark.parametrize("seed", range(CASES))
def test_sphere_box(seed):
    rng = np.random.default_rng(seed)
    box = np.array([*rng.uniform(-0.5, 0.5, 2), *rng.uniform(0.05, 0.8, 2)])
    r = rng.uniform(0.02, 0.2)
    # A centre within 0.15 m of the inflated box: overlaps, touches and near misses.
    p = box[:2] + rng.uniform(-1, 1, 2) * (0.5 * box[2:] + r + 0.15)
    exact = box_distance(p, r, box)
    f, m = _measure(_static([p], [r], boxes=[box]))
    assert f == pytest.approx(exact, abs=FCL_TOL)
    assert m == pytest.approx(exact, abs=MUJOCO_TOL)


@pytest.mark.parametrize("seed", range(CASES // 2))
def test_sphere_circle_and_sphere_sphere(seed):
    rng = np.random.default_rng(1000 + seed)
    c, rc, r = rng.uniform(-0.5, 0.5, 2), rng.uniform(0.02, 0.3), rng.uniform(0.02, 0.2)
    p = c + rng.uniform(-1, 1, 2) * (rc + r + 0.15)
    exact = float(np.linalg.norm(p - c) - rc - r)
    f, m = _measure(_static([p], [r], circles=[[*c, rc]]))
    assert f == pytest.approx(exact, abs=FCL_TOL)
    assert m == pytest.approx(exact, abs=MUJOCO_TOL)
    f2, m2 = _measure(_static([p, c], [r, rc]))  # the same geometry as two robots
    assert f2 == pytest.approx(exact, abs=FCL_TOL)
    assert m2 == pytest.approx(exact, abs=MUJOCO_TOL)


def test_coincident_spheres_do_not_hang():
    # FCL's penetration solver loops forever on concentric spheres; the check must not.
    f, m = _measure(_static([[0.3, 0.3], [0.3, 0.3]], [0.05, 0.07]))
    assert f == pytest.approx(-0.12) and m == pytest.approx(-0.12)
