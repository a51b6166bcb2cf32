"""Generated JAX code of the dynamics model 'single_integrator'.

Do not edit: written by the dynamics translator (version 3) from the model's CasADi
declaration; regenerate built-ins with ``python -m dynamics.generate``.
The parameter vector p is ordered as PARAM_NAMES.
"""

import math

import jax.numpy as jnp

NAME = 'single_integrator'
DESCRIPTION = 'planar point, velocity control'
TIME = 'continuous'
INTEGRATOR = 'euler'
STATE_NAMES = ('x', 'y')
STATE_UNITS = ('m', 'm')
CONTROL_NAMES = ('vx', 'vy')
CONTROL_UNITS = ('m/s', 'm/s')
CONTROL_LOWER = (-1.0, -1.0)
CONTROL_UPPER = (1.0, 1.0)
STATE_LOWER = (-math.inf, -math.inf)
STATE_UPPER = (math.inf, math.inf)
PARAM_NAMES = ('dt',)
PARAM_DEFAULTS = (0.078125,)
HEADING_INDEX = None
RELATIVE_DEGREE = 1
HASH = 'ddf514863bdb03a466ac4f0ef69256a9ae1be27090528000c0c568e67a611868'


def step(x, u, p):
    """Next state x' = f(x, u; p).  (nx, *b), (nu, *b), (np,) -> (nx, *b)"""
    dtype = jnp.result_type(x, u, 0.0)
    batch = jnp.broadcast_shapes(jnp.shape(x)[1:], jnp.shape(u)[1:])
    x = jnp.asarray(x, dtype)
    u = jnp.asarray(u, dtype)
    p = jnp.asarray(p, dtype)
    x_0 = x[0]
    x_1 = x[1]
    u_0 = u[0]
    u_1 = u[1]
    p_0 = p[0]
    t3 = p_0 * u_0
    t4 = x_0 + t3
    t8 = p_0 * u_1
    t9 = x_1 + t8
    return _join([t4, t9], (2,), batch, dtype)


def step_with_jacobians(x, u, p):
    """(x', A = df/dx, B = df/du).  (nx, *b), (nu, *b), (np,) -> (nx, *b), (nx, nx, *b), (nx, nu, *b)"""
    dtype = jnp.result_type(x, u, 0.0)
    batch = jnp.broadcast_shapes(jnp.shape(x)[1:], jnp.shape(u)[1:])
    x = jnp.asarray(x, dtype)
    u = jnp.asarray(u, dtype)
    p = jnp.asarray(p, dtype)
    x_0 = x[0]
    x_1 = x[1]
    u_0 = u[0]
    u_1 = u[1]
    p_0 = p[0]
    t3 = p_0 * u_0
    t4 = x_0 + t3
    t8 = p_0 * u_1
    t9 = x_1 + t8
    return _join([t4, t9], (2,), batch, dtype), _join([1.0, 0.0, 0.0, 1.0], (2, 2), batch, dtype), _join([p_0, 0.0, 0.0, p_0], (2, 2), batch, dtype)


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
    return _join([x_0, x_1], (2,), batch, dtype), _join([1.0, 0.0, 0.0, 1.0], (2, 2), batch, dtype)


def state_from_position(q, p):
    """A rest state at position q.  (2, *b), (np,) -> (nx, *b)"""
    dtype = jnp.result_type(q, 0.0)
    batch = jnp.broadcast_shapes(jnp.shape(q)[1:])
    q = jnp.asarray(q, dtype)
    q_0 = q[0]
    q_1 = q[1]
    return _join([q_0, q_1], (2,), batch, dtype)


def _join(entries, shape, batch, dtype):
    """Stack entries, each scalar or of shape ``batch``, into ``shape + batch``."""
    rows = [jnp.broadcast_to(jnp.asarray(e, dtype), batch) for e in entries]
    return jnp.stack(rows).reshape(shape + batch)
