"""The feasibility operator F: a dynamics rollout with CBF-projected controls.

For ``h = 0 .. H-2`` inside one ``lax.scan`` (paper section IV-A, SPEC 2):

1. ``u_bar`` = the candidate control, clipped to the control box;
2. ``s_hat = f(s_h, u_bar)``, ``B = df/du (s_h, u_bar)`` from the dynamics model;
3. every barrier active at the next step gives a half-space ``a_j^T u >= d_j``
   with ``a_j = grad psi_j(s_hat)^T B`` and
   ``d_j = (1 - gamma dt) psi_j(s_h) - psi_j(s_hat) + a_j^T u_bar``;
4. ``u_bar`` is projected onto the half-spaces (the paper's closed form per
   half-space, cyclically, most violated first), clipped to the box each pass;
5. ``s_{h+1} = f(s_h, u)``.

Relative degree. ``psi`` is the barrier ``b`` of the robot's position when
the next position depends on the control (``model.relative_degree == 1``:
single integrator, unicycle). For models whose next position does not depend
on the control (``relative_degree == 2``: the double integrator, whose
position moves with the velocity only) ``grad b^T B`` is 0 and the
projection could not act, so we use the discrete high-order CBF
``psi(s) = b(p(f(s, .))) - (1 - gamma dt) b(p(s))``: ``psi >= 0`` at every step
makes ``b(p_{h+1}) >= (1 - gamma dt) b(p_h)``, and ``psi(s_{h+1})`` depends on
the control through the velocity. State bounds (e.g. the double integrator's
velocity box) are first-order barriers on the state itself.

The trajectory returned is exactly the rollout F produced: the last state is
wherever the dynamics took the robot; nothing is overwritten with the goal.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

from dynamics import Model
from mdoc.barriers import all_barriers
from mdoc.constraints import Spheres
from mdoc.maps import Map

_EPS = 1e-12


def _mv(m: jax.Array, v: jax.Array) -> jax.Array:
    """``m @ v`` for a tiny last dimension, as a sum of column products.

    The rollout body is overhead-bound on CPU: every reduction starts a new
    XLA fusion (~1 us each). Summing static slices keeps the small linear
    algebra elementwise, so a whole step fuses into a few kernels.
    """
    out = m[..., 0] * v[0]
    for i in range(1, v.shape[0]):
        out = out + m[..., i] * v[i]
    return out


def _mm(a: jax.Array, b: jax.Array) -> jax.Array:
    """``a @ b`` for tiny matrices ``(J, n) @ (n, m)``, elementwise (see ``_mv``)."""
    out = a[:, 0:1] * b[0][None, :]
    for i in range(1, b.shape[0]):
        out = out + a[:, i : i + 1] * b[i][None, :]
    return out


def control_box(model: Model, dtype=jnp.float32):
    """``(lower, upper, centre, half_range)`` of the control box, each ``(nu,)``."""
    lo = jnp.asarray(model.control_lower, dtype)
    hi = jnp.asarray(model.control_upper, dtype)
    return lo, hi, 0.5 * (lo + hi), 0.5 * (hi - lo)


def cbf_halfspaces(
    model: Model, env: Map, rho, spheres: Spheres, decay, s: jax.Array, u_bar: jax.Array, h
):
    """Linearised discrete CBF constraints ``a u >= d`` at step ``h``.

    Args:
      s: ``(nx,)`` state at step h. ``u_bar``: ``(nu,)`` nominal control.
      h: step index (int32 scalar); the constraint is for state ``h + 1``.

    Returns:
      ``a (J, nu)``, ``d (J,)``, ``active (J,)`` with J = obstacle, wall and
      sphere barriers followed by ``2 nx`` state-bound barriers.
    """
    keep = 1.0 - decay
    s_hat, _, B = model.step_with_jacobians(s, u_bar)
    p0 = model.position(s)
    p1, P1 = model.position_with_jacobian(s_hat)
    last = h + model.relative_degree
    b0, _, active = all_barriers(p0, env, rho, spheres, h + 1, last)
    b1, g1, _ = all_barriers(p1, env, rho, spheres, h + 1, last)
    if model.relative_degree == 1:
        psi_now, psi_next, grad_next = b0, b1, _mm(g1, P1)
    else:
        s_two, A2, _ = model.step_with_jacobians(s_hat, u_bar)
        p2, P2 = model.position_with_jacobian(s_two)
        b2, g2, _ = all_barriers(p2, env, rho, spheres, h + 1, last)
        psi_now = b1 - keep * b0  # p(f(s_h, .)) = p1 whatever the control
        psi_next = b2 - keep * b1
        grad_next = _mm(_mm(g2, P2), A2) - keep * _mm(g1, P1)
    a_pos = _mm(grad_next, B)
    d_pos = keep * psi_now - psi_next + _mv(a_pos, u_bar)

    # State box as first-order barriers s_i - lo_i >= 0 and hi_i - s_i >= 0.
    lo = jnp.asarray(model.state_lower, s.dtype)
    hi = jnp.asarray(model.state_upper, s.dtype)
    b_state_now = jnp.concatenate([s - lo, hi - s])
    b_state_next = jnp.concatenate([s_hat - lo, hi - s_hat])
    a_state = jnp.concatenate([B, -B])
    finite = jnp.concatenate([jnp.isfinite(lo), jnp.isfinite(hi)])
    b_state_now = jnp.where(finite, b_state_now, 1.0)
    b_state_next = jnp.where(finite, b_state_next, 1.0)
    d_state = keep * b_state_now - b_state_next + _mv(a_state, u_bar)

    a = jnp.concatenate([a_pos, a_state])
    d = jnp.concatenate([d_pos, d_state])
    return a, d, jnp.concatenate([active, finite])


def max_violation(a, d, usable, u):
    """Largest amount ``max_j (d_j - a_j u)`` by which ``u`` violates ``a u >= d`` (0 if none)."""
    gap = jnp.where(usable, d - _mv(a, u), 0.0)
    worst = jnp.zeros((), u.dtype)
    for j in range(gap.shape[0]):  # elementwise maximum chain; see _mv
        worst = jnp.maximum(worst, gap[j])
    return worst


def project_control(a, d, active, u_bar, lo, hi, passes: int):
    """Project ``u_bar`` onto ``{u : a u >= d}`` intersected with the control box.

    Each pass applies the paper's closed-form half-space projection (eq. 11)
    to every half-space in turn -- a no-op for those already satisfied --
    then clips to the box (cyclic projection). A result that violates the
    constraints more than ``u_bar`` (possible when the half-spaces and the box
    have no common point) is rejected in favour of ``u_bar``, so the operator
    never makes the violation worse.
    """
    norm2 = jnp.sum(a**2, axis=-1)
    usable = active & (norm2 > _EPS)
    inv_norm2 = jnp.where(usable, 1.0 / jnp.where(usable, norm2, 1.0), 0.0)
    u_bar = jnp.clip(u_bar, lo, hi)
    u = u_bar
    for _ in range(passes):
        for j in range(a.shape[0]):
            gap = d[j] - _mv(a[j], u)
            u = u + (jnp.maximum(gap, 0.0) * inv_norm2[j]) * a[j]
        u = jnp.clip(u, lo, hi)
    worse = max_violation(a, d, usable, u) > max_violation(a, d, usable, u_bar)
    return jnp.where(worse, u_bar, u)


def rollout(
    model: Model,
    env: Map,
    rho,
    spheres: Spheres,
    decay,
    start: jax.Array,
    controls: jax.Array,
    *,
    passes: int,
    unroll: int = 1,
):
    """Apply F to one nominal control sequence.

    Args:
      start: ``(nx,)`` initial state.
      controls: ``(H-1, nu)`` nominal controls in physical units.

    Returns:
      ``states (H, nx)`` and the projected ``controls (H-1, nu)``; every
      ``states[h+1] == model.step(states[h], controls[h])``.
    """
    lo, hi, _, _ = control_box(model, start.dtype)

    def body(s, inputs):
        u_bar, h = inputs
        u_bar = jnp.clip(u_bar, lo, hi)
        a, d, active = cbf_halfspaces(model, env, rho, spheres, decay, s, u_bar, h)
        u = project_control(a, d, active, u_bar, lo, hi, passes)
        s_next = model.step(s, u)
        return s_next, (s_next, u)

    steps = jnp.arange(controls.shape[0], dtype=jnp.int32)
    _, (states, used) = jax.lax.scan(body, start, (controls, steps), unroll=unroll)
    return jnp.concatenate([start[None], states]), used
