"""The trajectory cost J of paper eq. (1), for one robot.

``J = path_weight * sum_h ||p_{h+1} - p_h||``   (distance travelled)
``  + goal_weight * ||p_H - g||``                 (terminal distance to the goal)
``  + progress_weight * mean_h ||p_h - g||``       (running distance to the goal)
``  + effort_weight * mean_h ||y_h||^2``           (control effort, normalised units)
``  + smooth_weight * mean_h ||y_{h+1} - y_h||^2``  (control rate; 0 by default, see README)
``  + collision_weight * max(0, -clearance)``      (only for candidates F could not
                                                   keep safe; feasible ones pay 0)

The running goal distance is the per-step part of paper eq. (1) that makes
candidates which reach the goal early (and stay) cheaper than ones that drift
near it: with it, a diagonal across ``drop_region`` was solved by 8/8 seeds
instead of 2/8 (M = 64, K = 100).

Costs are z-scored across the M candidates before the Boltzmann weights, so
only the ratios of the weights matter.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

from mdoc.config import MDOCConfig


def path_length(positions: jax.Array) -> jax.Array:
    """Sum of step lengths [m] of ``positions (H, 2)``."""
    return jnp.sum(jnp.sqrt(jnp.sum(jnp.diff(positions, axis=0) ** 2, axis=-1) + 1e-12))


def _distances(positions: jax.Array, goal: jax.Array) -> jax.Array:
    return jnp.sqrt(jnp.sum((positions - goal) ** 2, axis=-1) + 1e-12)


def goal_error(positions: jax.Array, goal: jax.Array) -> jax.Array:
    """Distance [m] from the final position to the goal position ``goal (2,)``."""
    return _distances(positions[-1], goal)


def trajectory_cost(
    positions: jax.Array,
    normalized_controls: jax.Array,
    goal: jax.Array,
    clearance: jax.Array,
    config: MDOCConfig,
) -> jax.Array:
    """J for one rollout: ``positions (H, 2)``, controls ``(H-1, nu)`` in [-1, 1] units."""
    effort = jnp.mean(jnp.sum(normalized_controls**2, axis=-1))
    return (
        config.path_weight * path_length(positions)
        + config.goal_weight * goal_error(positions, goal)
        + config.progress_weight * jnp.mean(_distances(positions, goal))
        + config.effort_weight * effort
        + config.smooth_weight * jnp.mean(jnp.sum(jnp.diff(normalized_controls, axis=0) ** 2, -1))
        + config.collision_weight * jnp.maximum(-clearance, 0.0)
    )
