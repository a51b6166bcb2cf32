"""Generated JAX code of the dynamics model 'unicycle'.

Do not edit: written by the dynamics translator (version 2) from the model's CasADi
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
HASH = 'f93cccddd81b249cdd3ef4cc09c707ad9fad0840e616fce5be91a83fdf31a83b'


def step(x, u, p):
    """Next state x' = f(x, u; p).  (nx,), (nu,), (np,) -> (nx,)"""
    dtype = jnp.result_type(x, u, 0.0)
    x = jnp.asarray(x, dtype)
    u = jnp.asarray(u, dtype)
    p = jnp.asarray(p, dtype)
    x_0 = x[0:1]
    x_1 = x[1:2]
    x_2 = x[2:3]
    u_0 = u[0:1]
    u_1 = u[1:2]
    p_0 = p[0:1]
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
    return jnp.concatenate([t24, t38, t46])


def step_with_jacobians(x, u, p):
    """(x', A = df/dx, B = df/du).  (nx,), (nu,), (np,) -> (nx,), (nx, nx), (nx, nu)"""
    dtype = jnp.result_type(x, u, 0.0)
    x = jnp.asarray(x, dtype)
    u = jnp.asarray(u, dtype)
    p = jnp.asarray(p, dtype)
    x_0 = x[0:1]
    x_1 = x[1:2]
    x_2 = x[2:3]
    u_0 = u[0:1]
    u_1 = u[1:2]
    p_0 = p[0:1]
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
    return jnp.concatenate([t24, t38, t46]), jnp.concatenate([jnp.full((1,), 1.0, dtype), jnp.full((1,), 0.0, dtype), t61, jnp.full((1,), 0.0, dtype), jnp.full((1,), 1.0, dtype), t23, jnp.full((1,), 0.0, dtype), jnp.full((1,), 0.0, dtype), jnp.full((1,), 1.0, dtype)]).reshape(3, 3), jnp.concatenate([t69, t86, t75, t94, jnp.full((1,), 0.0, dtype), p_0]).reshape(3, 2)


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
    return jnp.concatenate([x_0, x_1]), jnp.asarray([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], dtype)


def state_from_position(q, p):
    """A rest state at position q.  (2,), (np,) -> (nx,)"""
    dtype = jnp.result_type(q, 0.0)
    q = jnp.asarray(q, dtype)
    q_0 = q[0:1]
    q_1 = q[1:2]
    return jnp.concatenate([q_0, q_1, jnp.full((1,), 0.0, dtype)])
