"""Control barrier functions on the robot's workspace position.

Every barrier ``b(p)`` is non-negative exactly where a robot centred at ``p``
is safe. One function per obstacle kind, vmapped over the obstacles of that
kind and concatenated, so the feasibility operator sees one flat list of
``J`` barriers ``(b (J,), grad_p b (J, 2), active (J,))``:

* circle (centre c, radius r):  ``b = ||p - c||^2 - (r + rho)^2``   (SPEC 2)
* box: ``b = sd(p) - rho`` with ``sd`` the exact Euclidean signed distance to
  the box (not the per-axis maximum, which under-estimates at corners)
* workspace walls: four half-planes ``b = p_x - (x_min + rho)``, ...
* CBS sphere (centre c, radius r, window [first, last]):
  ``b = ||p - c||^2 - r^2``, active only while the window overlaps the step

``rho`` is the robot radius plus the planner's obstacle margin. All of these
are convex in ``p``, so their linearisation in the projection is a lower
bound: a control that satisfies the linearised constraint satisfies the true
one whenever the position map is affine in the control.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

from mdoc.constraints import Spheres
from mdoc.geometry import box_signed_distance
from mdoc.maps import Map


def circle_barriers(p: jax.Array, circles: jax.Array, rho: jax.Array):
    """Barriers of circles ``(nc, 3)`` at position ``p (2,)`` -> ``(nc,), (nc, 2)``."""
    diff = p - circles[:, :2]
    b = jnp.sum(diff**2, axis=-1) - (circles[:, 2] + rho) ** 2
    return b, 2.0 * diff


def box_barriers(p: jax.Array, boxes: jax.Array, rho: jax.Array):
    """Barriers of boxes ``(nb, 4)`` (centre, full size) -> ``(nb,), (nb, 2)``."""
    sd, grad = jax.vmap(box_signed_distance, in_axes=(None, 0))(p, boxes)
    return sd - rho, grad


def wall_barriers(p: jax.Array, bounds: jax.Array, rho: jax.Array):
    """Workspace walls ``bounds = [xmin, xmax, ymin, ymax]`` -> ``(4,), (4, 2)``."""
    b = jnp.stack(
        [
            p[0] - bounds[0] - rho,
            bounds[1] - p[0] - rho,
            p[1] - bounds[2] - rho,
            bounds[3] - p[1] - rho,
        ]
    )
    one, zero = jnp.ones((), p.dtype), jnp.zeros((), p.dtype)
    grad = jnp.stack(
        [
            jnp.stack([one, zero]),
            jnp.stack([-one, zero]),
            jnp.stack([zero, one]),
            jnp.stack([zero, -one]),
        ]
    )
    return b, grad


def sphere_barriers(p: jax.Array, spheres: Spheres, first_step, last_step):
    """CBS spheres at ``p``; a sphere is active if its window meets ``[first_step, last_step]``.

    Returns ``b (C,), grad (C, 2), active (C,)``.
    """
    diff = p - spheres.centers
    b = jnp.sum(diff**2, axis=-1) - spheres.radii**2
    active = spheres.active & (spheres.first <= last_step) & (spheres.last >= first_step)
    return b, 2.0 * diff, active


def static_barriers(p: jax.Array, env: Map, rho: jax.Array):
    """All static barriers (circles, boxes, walls) -> ``(J_s,), (J_s, 2)``."""
    parts = [circle_barriers(p, env.circles, rho), box_barriers(p, env.boxes, rho)]
    parts.append(wall_barriers(p, env.bounds, rho))
    return jnp.concatenate([b for b, _ in parts]), jnp.concatenate([g for _, g in parts])


def all_barriers(p, env: Map, rho, spheres: Spheres, first_step, last_step):
    """Static barriers followed by CBS spheres -> ``b (J,), grad (J, 2), active (J,)``."""
    bs, gs = static_barriers(p, env, rho)
    bc, gc, ac = sphere_barriers(p, spheres, first_step, last_step)
    active = jnp.concatenate([jnp.ones(bs.shape, bool), ac])
    return jnp.concatenate([bs, bc]), jnp.concatenate([gs, gc]), active
