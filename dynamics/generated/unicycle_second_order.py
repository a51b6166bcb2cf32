"""Generated JAX code of the dynamics model 'unicycle_second_order'.

Do not edit: written by the dynamics translator (version 3) from the model's CasADi
declaration; regenerate built-ins with ``python -m dynamics.generate``.
The parameter vector p is ordered as PARAM_NAMES.
"""

import math

import jax.numpy as jnp

NAME = 'unicycle_second_order'
DESCRIPTION = 'unicycle with acceleration control (dynobench unicycle2_v0)'
TIME = 'continuous'
INTEGRATOR = 'euler'
STATE_NAMES = ('x', 'y', 'theta', 'v', 'omega')
STATE_UNITS = ('m', 'm', 'rad', 'm/s', 'rad/s')
CONTROL_NAMES = ('a', 'alpha')
CONTROL_UNITS = ('m/s^2', 'rad/s^2')
CONTROL_LOWER = (-0.25, -0.25)
CONTROL_UPPER = (0.25, 0.25)
STATE_LOWER = (-math.inf, -math.inf, -math.inf, -0.5, -0.5)
STATE_UPPER = (math.inf, math.inf, math.inf, 0.5, 0.5)
PARAM_NAMES = ('dt',)
PARAM_DEFAULTS = (0.1,)
HEADING_INDEX = 2
RELATIVE_DEGREE = 2
HASH = '4382991982bf10ea082bff148ff796140fa8da2e615d2fec720ddc1f647b89cb'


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
    x_4 = x[4]
    u_0 = u[0]
    u_1 = u[1]
    p_0 = p[0]
    t4 = jnp.cos(x_2)
    t5 = x_3 * t4
    t6 = p_0 * t5
    t7 = x_0 + t6
    t10 = jnp.sin(x_2)
    t11 = x_3 * t10
    t12 = p_0 * t11
    t13 = x_1 + t12
    t16 = p_0 * x_4
    t17 = x_2 + t16
    t20 = p_0 * u_0
    t21 = x_3 + t20
    t24 = p_0 * u_1
    t25 = x_4 + t24
    return _join([t7, t13, t17, t21, t25], (5,), batch, dtype)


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
    x_4 = x[4]
    u_0 = u[0]
    u_1 = u[1]
    p_0 = p[0]
    t4 = jnp.cos(x_2)
    t5 = x_3 * t4
    t6 = p_0 * t5
    t7 = x_0 + t6
    t10 = jnp.sin(x_2)
    t11 = x_3 * t10
    t12 = p_0 * t11
    t13 = x_1 + t12
    t16 = p_0 * x_4
    t17 = x_2 + t16
    t20 = p_0 * u_0
    t21 = x_3 + t20
    t24 = p_0 * u_1
    t25 = x_4 + t24
    t39 = -t12
    t45 = p_0 * t4
    t47 = p_0 * t10
    return _join([t7, t13, t17, t21, t25], (5,), batch, dtype), _join([1.0, 0.0, t39, t45, 0.0, 0.0, 1.0, t6, t47, 0.0, 0.0, 0.0, 1.0, 0.0, p_0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0], (5, 5), batch, dtype), _join([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, p_0, 0.0, 0.0, p_0], (5, 2), batch, dtype)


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
    return _join([x_0, x_1], (2,), batch, dtype), _join([1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0], (2, 5), batch, dtype)


def state_from_position(q, p):
    """A rest state at position q.  (2, *b), (np,) -> (nx, *b)"""
    dtype = jnp.result_type(q, 0.0)
    batch = jnp.broadcast_shapes(jnp.shape(q)[1:])
    q = jnp.asarray(q, dtype)
    q_0 = q[0]
    q_1 = q[1]
    return _join([q_0, q_1, 0.0, 0.0, 0.0], (5,), batch, dtype)


def _join(entries, shape, batch, dtype):
    """Stack entries, each scalar or of shape ``batch``, into ``shape + batch``."""
    rows = [jnp.broadcast_to(jnp.asarray(e, dtype), batch) for e in entries]
    return jnp.stack(rows).reshape(shape + batch)
