"""Which robots the geometric engines (FCL, MuJoCo, MJX) are given.

A robot whose position is not finite, or lies farther outside the workspace
than the workspace is wide, at any state is out of reach of every obstacle and
wall: such positions are a failed ``fcl.workspace`` (measured in closed form),
and nothing a collision engine could add is worth its failure modes there (FCL's
broad phase crashes on coordinates of 1e200; MuJoCo warns on ~1e8 velocities).
The engines skip those robots, and every check they feed then fails, naming the
skipped robots, so a skip is never a PASS.
"""

from __future__ import annotations

import numpy as np

from verify.planfile import Plan
from verify.verdict import Check

__all__ = ["far_outside", "mark_skipped", "nothing_checked"]


def far_outside(plan: Plan, positions: np.ndarray) -> np.ndarray:
    """(N,) True for robots with a non-finite position, or one farther out than the map's width.

    Args:
        positions: (N, H, 2) robot positions [m].
    """
    b = plan.bounds
    reach = max(b[1] - b[0], b[3] - b[2])
    with np.errstate(invalid="ignore"):
        inside = (
            (positions[..., 0] >= b[0] - reach)
            & (positions[..., 0] <= b[1] + reach)
            & (positions[..., 1] >= b[2] - reach)
            & (positions[..., 1] <= b[3] + reach)
        )
    return ~inside.all(axis=1)


def mark_skipped(
    checks: tuple[Check, ...], plan: Plan, positions: np.ndarray, far: np.ndarray
) -> tuple[Check, ...]:
    """``checks`` with each failed for the robots ``far`` that its engine did not check."""
    if not far.any():
        return checks
    robots = np.flatnonzero(far)
    with np.errstate(invalid="ignore"):
        worst = np.nanmax(np.abs(positions[robots]))
    worst_text = f"{worst:.3g} m" if np.isfinite(worst) else "non-finite"
    note = (
        f"robot(s) {', '.join(map(str, robots[:8]))}{' ...' if len(robots) > 8 else ''} "
        f"not checked: positions far outside the workspace (|coordinate| up to {worst_text}; "
        "see fcl.workspace)"
    )
    return tuple(c.failed_with(note) for c in checks)


def nothing_checked(
    names: tuple[str, ...], plan: Plan, positions: np.ndarray, far: np.ndarray
) -> tuple[Check, ...]:
    """Failed checks ``names`` for an engine left without robots: every one is ``far``."""
    empty = tuple(Check(n, True, None, None, "", info="no robot to replay") for n in names)
    return mark_skipped(empty, plan, positions, far)
