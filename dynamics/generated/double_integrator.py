"""Generated JAX code of the dynamics model 'double_integrator'.

Do not edit: written by the dynamics translator (version 2) from the model's CasADi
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
HASH = 'a56856dc7c960643ac3ac7882b93220b709a75c9a0b61be54bb389b4d232e3e0'


def step(x, u, p):
    """Next state x' = f(x, u; p).  (nx,), (nu,), (np,) -> (nx,)"""
    dtype = jnp.result_type(x, u, 0.0)
    x = jnp.asarray(x, dtype)
    u = jnp.asarray(u, dtype)
    p = jnp.asarray(p, dtype)
    x_0 = x[0:1]
    x_1 = x[1:2]
    x_2 = x[2:3]
    x_3 = x[3:4]
    u_0 = u[0:1]
    u_1 = u[1:2]
    p_0 = p[0:1]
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
    return jnp.concatenate([t10, t19, t22, t25])


def step_with_jacobians(x, u, p):
    """(x', A = df/dx, B = df/du).  (nx,), (nu,), (np,) -> (nx,), (nx, nx), (nx, nu)"""
    dtype = jnp.result_type(x, u, 0.0)
    x = jnp.asarray(x, dtype)
    u = jnp.asarray(u, dtype)
    p = jnp.asarray(p, dtype)
    x_0 = x[0:1]
    x_1 = x[1:2]
    x_2 = x[2:3]
    x_3 = x[3:4]
    u_0 = u[0:1]
    u_1 = u[1:2]
    p_0 = p[0:1]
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
    return jnp.concatenate([t10, t19, t22, t25]), jnp.concatenate([jnp.full((1,), 1.0, dtype), jnp.full((1,), 0.0, dtype), p_0, jnp.full((1,), 0.0, dtype), jnp.full((1,), 0.0, dtype), jnp.full((1,), 1.0, dtype), jnp.full((1,), 0.0, dtype), p_0, jnp.full((1,), 0.0, dtype), jnp.full((1,), 0.0, dtype), jnp.full((1,), 1.0, dtype), jnp.full((1,), 0.0, dtype), jnp.full((1,), 0.0, dtype), jnp.full((1,), 0.0, dtype), jnp.full((1,), 0.0, dtype), jnp.full((1,), 1.0, dtype)]).reshape(4, 4), jnp.concatenate([t46, jnp.full((1,), 0.0, dtype), jnp.full((1,), 0.0, dtype), t46, p_0, jnp.full((1,), 0.0, dtype), jnp.full((1,), 0.0, dtype), p_0]).reshape(4, 2)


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
    return jnp.concatenate([x_0, x_1]), jnp.asarray([[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]], dtype)


def state_from_position(q, p):
    """A rest state at position q.  (2,), (np,) -> (nx,)"""
    dtype = jnp.result_type(q, 0.0)
    q = jnp.asarray(q, dtype)
    q_0 = q[0:1]
    q_1 = q[1:2]
    return jnp.concatenate([q_0, q_1, jnp.full((1,), 0.0, dtype), jnp.full((1,), 0.0, dtype)])
