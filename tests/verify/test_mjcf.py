"""The MJCF scene (geoms, joints, actuators) and the dynamic replay's tracking."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from verify.mjcf import build_scene
from verify.mujoco_replay import dynamic_replay


def test_scene_layout(base_plan):
    scene = build_scene(base_plan, heading=True, bandwidth=100.0)
    m = scene.model
    assert scene.labels == (
        "box 0",
        "circle 0",
        "wall x_min",
        "wall x_max",
        "wall y_min",
        "wall y_max",
        "robot 0",
        "robot 1",
    )
    types = [mujoco.mjtGeom(t) for t in m.geom_type]
    assert types[1] == mujoco.mjtGeom.mjGEOM_SPHERE  # circles are spheres (MJX-safe)
    assert types[-2:] == [mujoco.mjtGeom.mjGEOM_SPHERE] * 2
    np.testing.assert_allclose(m.geom_size[0, :2], [0.2, 0.2])  # half of the 0.4 m sides
    np.testing.assert_allclose(m.geom_size[-1, 0], 0.05)
    joints = [mujoco.mjtJoint(t) for t in m.jnt_type]
    assert joints == [mujoco.mjtJoint.mjJNT_SLIDE] * 2 + [mujoco.mjtJoint.mjJNT_HINGE] + [
        mujoco.mjtJoint.mjJNT_SLIDE
    ] * 2 + [mujoco.mjtJoint.mjJNT_HINGE]
    assert m.nu == 12  # a position and a velocity servo per joint
    assert build_scene(base_plan, heading=False).model.nq == 4
    # Walls touch the workspace from outside: the x_max wall's inner face is at x = 1.
    assert m.geom_pos[3, 0] - m.geom_size[3, 0] == pytest.approx(1.0)


def test_tracking_small_on_smooth_plan_large_on_jump(base_plan):
    positions = np.asarray(base_plan.states)
    smooth = dynamic_replay(base_plan, positions, None)
    assert smooth.max_tracking_error < 1e-3 and not smooth.contacts
    # Robot 1 dashes 1.2 m across and back in two steps: its velocity flips by
    # 9.6 m/s, more than a 200 rad/s servo follows within R/4 = 12.5 mm.
    dash = positions.copy()
    dash[1, 3, 0] = -0.6
    report = dynamic_replay(base_plan, dash, None)
    assert report.worst[0] == 1 and report.max_tracking_error > 0.0125
