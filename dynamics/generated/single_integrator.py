"""Generated JAX code of the dynamics model 'single_integrator'.

Do not edit: written by the dynamics translator (version 2) from the model's CasADi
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
HASH = '389302197259efc4c63160abc1c762fb756924898d624cc98436ca8e6ebfaf74'


def step(x, u, p):
    """Next state x' = f(x, u; p).  (nx,), (nu,), (np,) -> (nx,)"""
    dtype = jnp.result_type(x, u, 0.0)
    x = jnp.asarray(x, dtype)
    u = jnp.asarray(u, dtype)
    p = jnp.asarray(p, dtype)
    x_0 = x[0:1]
    x_1 = x[1:2]
    u_0 = u[0:1]
    u_1 = u[1:2]
    p_0 = p[0:1]
    t3 = p_0 * u_0
    t4 = x_0 + t3
    t8 = p_0 * u_1
    t9 = x_1 + t8
    return jnp.concatenate([t4, t9])


def step_with_jacobians(x, u, p):
    """(x', A = df/dx, B = df/du).  (nx,), (nu,), (np,) -> (nx,), (nx, nx), (nx, nu)"""
    dtype = jnp.result_type(x, u, 0.0)
    x = jnp.asarray(x, dtype)
    u = jnp.asarray(u, dtype)
    p = jnp.asarray(p, dtype)
    x_0 = x[0:1]
    x_1 = x[1:2]
    u_0 = u[0:1]
    u_1 = u[1:2]
    p_0 = p[0:1]
    t3 = p_0 * u_0
    t4 = x_0 + t3
    t8 = p_0 * u_1
    t9 = x_1 + t8
    return jnp.concatenate([t4, t9]), jnp.asarray([[1.0, 0.0], [0.0, 1.0]], dtype), jnp.concatenate([p_0, jnp.full((1,), 0.0, dtype), jnp.full((1,), 0.0, dtype), p_0]).reshape(2, 2)


def position(x, p):
    """Workspace position [m].  (nx,), (np,) -> (2,)"""
    dtype = jnp.result_type(x, 0.0)
    x = jnp.asarray(x, dtype)
    x_0 = x[0:1]
    x_1 = x[1:2]
    return jnp.concatenate([x_0, x_1])


def position_with_jacobian(x, p):
    """(position, d position / dx).  (nx,), (np,) -> (2,), (2, nx)"""
    dtype = jnp.result_type(x, 0.0)
    x = jnp.asarray(x, dtype)
    x_0 = x[0:1]
    x_1 = x[1:2]
    return jnp.concatenate([x_0, x_1]), jnp.asarray([[1.0, 0.0], [0.0, 1.0]], dtype)


def state_from_position(q, p):
    """A rest state at position q.  (2,), (np,) -> (nx,)"""
    dtype = jnp.result_type(q, 0.0)
    q = jnp.asarray(q, dtype)
    q_0 = q[0:1]
    q_1 = q[1:2]
    return jnp.concatenate([q_0, q_1])
