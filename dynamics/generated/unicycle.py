"""Generated JAX code of the dynamics model 'unicycle'.

Do not edit: written by the dynamics translator (version 3) from the model's CasADi
declaration; regenerate built-ins with ``python -m dynamics.generate``.
The parameter vector p is ordered as PARAM_NAMES.
"""

import math

import jax.numpy as jnp

NAME = 'unicycle'
DESCRIPTION = 'kinematic unicycle, speed and yaw-rate control'
TIME = 'continuous'
INTEGRATOR = 'rk4'
STATE_NAMES = ('x', 'y', 'theta')
STATE_UNITS = ('m', 'm', 'rad')
CONTROL_NAMES = ('v', 'omega')
CONTROL_UNITS = ('m/s', 'rad/s')
CONTROL_LOWER = (-1.0, -2.0)
CONTROL_UPPER = (1.0, 2.0)
STATE_LOWER = (-math.inf, -math.inf, -math.inf)
STATE_UPPER = (math.inf, math.inf, math.inf)
PARAM_NAMES = ('dt',)
PARAM_DEFAULTS = (0.078125,)
HEADING_INDEX = 2
RELATIVE_DEGREE = 1
HASH = '618f4b077471e48630a165c01a8e001c0b261401da5726affd5d4f143740fdd1'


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
    u_0 = u[0]
    u_1 = u[1]
    p_0 = p[0]
    t3 = p_0 / 6.0
    t6 = jnp.cos(x_2)
    t7 = u_0 * t6
    t9 = p_0 / 2.0
    t11 = t9 * u_1
    t12 = x_2 + t11
    t13 = jnp.cos(t12)
    t14 = u_0 * t13
    t15 = t14 + t14
    t16 = t7 + t15
    t17 = t16 + t15
    t18 = p_0 * u_1
    t19 = x_2 + t18
    t20 = jnp.cos(t19)
    t21 = u_0 * t20
    t22 = t17 + t21
    t23 = t3 * t22
    t24 = x_0 + t23
    t27 = jnp.sin(x_2)
    t28 = u_0 * t27
    t29 = jnp.sin(t12)
    t30 = u_0 * t29
    t31 = t30 + t30
    t32 = t28 + t31
    t33 = t32 + t31
    t34 = jnp.sin(t19)
    t35 = u_0 * t34
    t36 = t33 + t35
    t37 = t3 * t36
    t38 = x_1 + t37
    t41 = 3.0 * u_1
    t42 = u_1 + u_1
    t43 = t41 + t42
    t44 = t43 + u_1
    t45 = t3 * t44
    t46 = x_2 + t45
    return _join([t24, t38, t46], (3,), batch, dtype)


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
    u_0 = u[0]
    u_1 = u[1]
    p_0 = p[0]
    t3 = p_0 / 6.0
    t6 = jnp.cos(x_2)
    t7 = u_0 * t6
    t9 = p_0 / 2.0
    t11 = t9 * u_1
    t12 = x_2 + t11
    t13 = jnp.cos(t12)
    t14 = u_0 * t13
    t15 = t14 + t14
    t16 = t7 + t15
    t17 = t16 + t15
    t18 = p_0 * u_1
    t19 = x_2 + t18
    t20 = jnp.cos(t19)
    t21 = u_0 * t20
    t22 = t17 + t21
    t23 = t3 * t22
    t24 = x_0 + t23
    t27 = jnp.sin(x_2)
    t28 = u_0 * t27
    t29 = jnp.sin(t12)
    t30 = u_0 * t29
    t31 = t30 + t30
    t32 = t28 + t31
    t33 = t32 + t31
    t34 = jnp.sin(t19)
    t35 = u_0 * t34
    t36 = t33 + t35
    t37 = t3 * t36
    t38 = x_1 + t37
    t41 = 3.0 * u_1
    t42 = u_1 + u_1
    t43 = t41 + t42
    t44 = t43 + u_1
    t45 = t3 * t44
    t46 = x_2 + t45
    t56 = -t30
    t57 = t56 + t56
    t58 = t57 - t28
    t59 = t58 + t57
    t60 = t59 - t35
    t61 = t3 * t60
    t65 = t13 + t13
    t66 = t6 + t65
    t67 = t66 + t65
    t68 = t67 + t20
    t69 = t3 * t68
    t71 = t29 + t29
    t72 = t27 + t71
    t73 = t72 + t71
    t74 = t73 + t34
    t75 = t3 * t74
    t79 = t29 * t9
    t80 = u_0 * t79
    t81 = 4.0 * t80
    t82 = t34 * p_0
    t83 = u_0 * t82
    t84 = t81 + t83
    t85 = t3 * t84
    t86 = -t85
    t88 = t13 * t9
    t89 = u_0 * t88
    t90 = 4.0 * t89
    t91 = t20 * p_0
    t92 = u_0 * t91
    t93 = t90 + t92
    t94 = t3 * t93
    return _join([t24, t38, t46], (3,), batch, dtype), _join([1.0, 0.0, t61, 0.0, 1.0, t23, 0.0, 0.0, 1.0], (3, 3), batch, dtype), _join([t69, t86, t75, t94, 0.0, p_0], (3, 2), batch, dtype)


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
    return _join([x_0, x_1], (2,), batch, dtype), _join([1.0, 0.0, 0.0, 0.0, 1.0, 0.0], (2, 3), batch, dtype)


def state_from_position(q, p):
    """A rest state at position q.  (2, *b), (np,) -> (nx, *b)"""
    dtype = jnp.result_type(q, 0.0)
    batch = jnp.broadcast_shapes(jnp.shape(q)[1:])
    q = jnp.asarray(q, dtype)
    q_0 = q[0]
    q_1 = q[1]
    return _join([q_0, q_1, 0.0], (3,), batch, dtype)


def _join(entries, shape, batch, dtype):
    """Stack entries, each scalar or of shape ``batch``, into ``shape + batch``."""
    rows = [jnp.broadcast_to(jnp.asarray(e, dtype), batch) for e in entries]
    return jnp.stack(rows).reshape(shape + batch)
