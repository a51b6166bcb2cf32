"""Generated JAX code of the dynamics model 'double_integrator'.

Do not edit: written by the dynamics translator (version 3) from the model's CasADi
declaration; regenerate built-ins with ``python -m dynamics.generate``.
The parameter vector p is ordered as PARAM_NAMES.
"""

import math

import jax.numpy as jnp

NAME = 'double_integrator'
DESCRIPTION = 'planar point mass, acceleration control (exact ZOH)'
TIME = 'discrete'
INTEGRATOR = None
STATE_NAMES = ('x', 'y', 'vx', 'vy')
STATE_UNITS = ('m', 'm', 'm/s', 'm/s')
CONTROL_NAMES = ('ax', 'ay')
CONTROL_UNITS = ('m/s^2', 'm/s^2')
CONTROL_LOWER = (-1.0, -1.0)
CONTROL_UPPER = (1.0, 1.0)
STATE_LOWER = (-math.inf, -math.inf, -1.0, -1.0)
STATE_UPPER = (math.inf, math.inf, 1.0, 1.0)
PARAM_NAMES = ('dt',)
PARAM_DEFAULTS = (0.078125,)
HEADING_INDEX = None
RELATIVE_DEGREE = 2
HASH = 'c0b3c01003bca1676cdc80d2734512c4ca9e1a3c352dc39af4f770025724d44d'


def step(x, u, p):
    """Next state x' = f(x, u; p).  (nx, *b), (nu, *b), (np,) -> (nx, *b)"""
    dtype = jnp.result_type(x, u, 0.0)
    batch = jnp.broadcast_shapes(jnp.shape(x)[1:], jnp.shape(u)[1:])
    x = jnp.asarray(x, dtype)
    u = jnp.asarray(u, dtype)
    p = jnp.asarray(p, dtype)
    x_0 = x[0]
    x_1 = x[1]
    x_2 = x[2]
    x_3 = x[3]
    u_0 = u[0]
    u_1 = u[1]
    p_0 = p[0]
    t3 = x_2 * p_0
    t4 = x_0 + t3
    t6 = p_0 * p_0
    t7 = u_0 * t6
    t9 = t7 / 2.0
    t10 = t4 + t9
    t14 = x_3 * p_0
    t15 = x_1 + t14
    t17 = u_1 * t6
    t18 = t17 / 2.0
    t19 = t15 + t18
    t21 = u_0 * p_0
    t22 = x_2 + t21
    t24 = u_1 * p_0
    t25 = x_3 + t24
    return _join([t10, t19, t22, t25], (4,), batch, dtype)


def step_with_jacobians(x, u, p):
    """(x', A = df/dx, B = df/du).  (nx, *b), (nu, *b), (np,) -> (nx, *b), (nx, nx, *b), (nx, nu, *b)"""
    dtype = jnp.result_type(x, u, 0.0)
    batch = jnp.broadcast_shapes(jnp.shape(x)[1:], jnp.shape(u)[1:])
    x = jnp.asarray(x, dtype)
    u = jnp.asarray(u, dtype)
    p = jnp.asarray(p, dtype)
    x_0 = x[0]
    x_1 = x[1]
    x_2 = x[2]
    x_3 = x[3]
    u_0 = u[0]
    u_1 = u[1]
    p_0 = p[0]
    t3 = x_2 * p_0
    t4 = x_0 + t3
    t6 = p_0 * p_0
    t7 = u_0 * t6
    t9 = t7 / 2.0
    t10 = t4 + t9
    t14 = x_3 * p_0
    t15 = x_1 + t14
    t17 = u_1 * t6
    t18 = t17 / 2.0
    t19 = t15 + t18
    t21 = u_0 * p_0
    t22 = x_2 + t21
    t24 = u_1 * p_0
    t25 = x_3 + t24
    t46 = 0.5 * t6
    return _join([t10, t19, t22, t25], (4,), batch, dtype), _join([1.0, 0.0, p_0, 0.0, 0.0, 1.0, 0.0, p_0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0], (4, 4), batch, dtype), _join([t46, 0.0, 0.0, t46, p_0, 0.0, 0.0, p_0], (4, 2), batch, dtype)


def position(x, p):
    """Workspace position [m].  (nx, *b), (np,) -> (2, *b)"""
    dtype = jnp.result_type(x, 0.0)
    batch = jnp.broadcast_shapes(jnp.shape(x)[1:])
    x = jnp.asarray(x, dtype)
    x_0 = x[0]
    x_1 = x[1]
    return _join([x_0, x_1], (2,), batch, dtype)


def position_with_jacobian(x, p):
    """(position, d position / dx).  (nx, *b), (np,) -> (2, *b), (2, nx, *b)"""
    dtype = jnp.result_type(x, 0.0)
    batch = jnp.broadcast_shapes(jnp.shape(x)[1:])
    x = jnp.asarray(x, dtype)
    x_0 = x[0]
    x_1 = x[1]
    return _join([x_0, x_1], (2,), batch, dtype), _join([1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0], (2, 4), batch, dtype)


def state_from_position(q, p):
    """A rest state at position q.  (2, *b), (np,) -> (nx, *b)"""
    dtype = jnp.result_type(q, 0.0)
    batch = jnp.broadcast_shapes(jnp.shape(q)[1:])
    q = jnp.asarray(q, dtype)
    q_0 = q[0]
    q_1 = q[1]
    return _join([q_0, q_1, 0.0, 0.0], (4,), batch, dtype)


def _join(entries, shape, batch, dtype):
    """Stack entries, each scalar or of shape ``batch``, into ``shape + batch``."""
    rows = [jnp.broadcast_to(jnp.asarray(e, dtype), batch) for e in entries]
    return jnp.stack(rows).reshape(shape + batch)
