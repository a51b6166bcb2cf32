"""The trajectory cost J of paper eq. (1), for one robot.

``J = path_weight * sum_h ||p_{h+1} - p_h||``   (distance travelled)
``  + goal_weight * ||p_H - g||``                 (terminal distance to the goal)
``  + effort_weight * mean_h ||y_h||^2``           (control effort, normalised units)
``  + collision_weight * max(0, -clearance)``      (only for candidates F could not
                                                   keep safe; feasible ones pay 0)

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


def goal_error(positions: jax.Array, goal: jax.Array) -> jax.Array:
    """Distance [m] from the final position to the goal position ``goal (2,)``."""
    return jnp.sqrt(jnp.sum((positions[-1] - goal) ** 2) + 1e-12)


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
        + config.effort_weight * effort
        + config.collision_weight * jnp.maximum(-clearance, 0.0)
    )
