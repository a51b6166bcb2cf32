"""Shared helpers: small single-integrator plans built from waypoints.

For the single integrator (Euler, ``x' = x + dt u``) the controls that produce a
waypoint sequence are ``diff(waypoints) / dt``, so these plans are exact rollouts.
"""

from __future__ import annotations

import numpy as np
import pytest

from verify.planfile import Plan

DT = 0.25  # s; large steps make tunnelling possible with |u| <= 1
BOX = [0.0, 0.0, 0.4, 0.4]  # cx, cy, sx, sy: corners at (+-0.2, +-0.2)
CIRCLE = [-0.6, 0.6, 0.1]


def _waypoint_plan(waypoints, goals=None, **kw) -> Plan:
    """A single-integrator plan through ``waypoints`` (N, H, 2) on the test map."""
    x = np.asarray(waypoints, dtype=np.float64)
    args = dict(
        states=x,
        controls=np.diff(x, axis=1) / DT,
        starts=x[:, 0],
        goals=x[:, -1] if goals is None else goals,
        dt=DT,
        dynamics="single_integrator",
        bounds=[-1.0, 1.0, -1.0, 1.0],
        boxes=[BOX],
        circles=[CIRCLE],
        map_name="test",
    )
    args.update(kw)
    return Plan.create(**args)


def _base_waypoints() -> np.ndarray:
    """(2, 6, 2): robot 0 along y = -0.6, robot 1 up x = 0.6; clear of everything."""
    h = np.arange(6)
    r0 = np.stack([-0.6 + 0.2 * h, np.full(6, -0.6)], axis=1)
    r1 = np.stack([np.full(6, 0.6), -0.4 + 0.16 * h], axis=1)
    return np.stack([r0, r1])


@pytest.fixture(scope="session")
def waypoint_plan():
    """``waypoint_plan(waypoints (N, H, 2), goals=None, **Plan.create overrides) -> Plan``."""
    return _waypoint_plan


@pytest.fixture()
def base_waypoints() -> np.ndarray:
    """(2, 6, 2) waypoints of a valid plan (a fresh copy per test)."""
    return _base_waypoints()


@pytest.fixture(scope="session")
def base_plan() -> Plan:
    return _waypoint_plan(_base_waypoints())
