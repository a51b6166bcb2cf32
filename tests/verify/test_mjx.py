"""MJX batched kinematic replay: a tiny batch on CPU agrees with MuJoCo C, plan by plan."""

from __future__ import annotations

import numpy as np
import pytest

from verify.mjx_replay import mjx_check, mjx_contacts
from verify.mujoco_replay import kinematic_replay

SUBSTEPS = 2


pytestmark = pytest.mark.slow  # MJX compiles a batched MuJoCo step with JAX


@pytest.fixture(scope="module")
def batch(waypoint_plan):
    h = np.arange(6)
    valid = np.stack(
        [
            np.stack([-0.6 + 0.2 * h, np.full(6, -0.6)], axis=1),
            np.stack([np.full(6, 0.6), -0.4 + 0.16 * h], axis=1),
        ]
    )
    tunnel = valid.copy()
    tunnel[0, :, 0] = -0.875 + 0.25 * h
    tunnel[1] = [(0.0, -0.725)] * 4 + [(0.0, -0.475)] * 2
    corner = valid.copy()
    corner[0] = [(0.1, 0.33)] * 3 + [(0.33, 0.1)] * 3
    waypoints = np.stack([valid, tunnel, corner])  # (B=3, N=2, H=6, 2)
    return [waypoint_plan(w) for w in waypoints], waypoints


def test_mjx_batch_matches_mujoco(batch):
    plans, positions = batch
    reports = mjx_contacts(plans[0], positions, None, substeps=SUBSTEPS)
    assert [bool(r.contacts) for r in reports] == [False, True, True]
    for plan, p, report in zip(plans, positions, reports, strict=True):
        reference = kinematic_replay(plan, p, None, substeps=SUBSTEPS).contacts
        assert [(c.robot, c.other) for c in report.contacts] == [
            (c.robot, c.other) for c in reference
        ]
        for got, want in zip(report.contacts, reference, strict=True):
            assert got.time_s == pytest.approx(want.time_s)
            assert got.clearance == pytest.approx(want.clearance, abs=1e-5)
    assert reports[1].contacts[0].other == 1 and reports[2].contacts[0].other == "box 0"


def test_mjx_check_reason(batch):
    plans, positions = batch
    check = mjx_check(plans[1], positions[1], None, substeps=SUBSTEPS)
    assert not check.passed and "robots 0 and 1 touch" in check.reason
