"""Generated JAX code of the dynamics model 'unicycle'.

Do not edit: written by the dynamics translator (version 1) from the model's CasADi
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
HASH = 'b05786cc73cb4c89fd1edcb605063a4524792ae84936a8d2469a818dc7c2bf99'


def step(x, u, p):
    """Next state x' = f(x, u; p).  (nx,), (nu,), (np,) -> (nx,)"""
    dtype = jnp.result_type(x, u, 0.0)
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
    t17 = p_0 / 2.0
    t18 = t17 * u_1
    t19 = x_2 + t18
    t20 = jnp.cos(t19)
    t21 = u_0 * t20
    t22 = t21 + t21
    t23 = t16 + t22
    t24 = p_0 * u_1
    t25 = x_2 + t24
    t26 = jnp.cos(t25)
    t27 = u_0 * t26
    t28 = t23 + t27
    t29 = t3 * t28
    t30 = x_0 + t29
    t33 = jnp.sin(x_2)
    t34 = u_0 * t33
    t35 = jnp.sin(t12)
    t36 = u_0 * t35
    t37 = t36 + t36
    t38 = t34 + t37
    t39 = jnp.sin(t19)
    t40 = u_0 * t39
    t41 = t40 + t40
    t42 = t38 + t41
    t43 = jnp.sin(t25)
    t44 = u_0 * t43
    t45 = t42 + t44
    t46 = t3 * t45
    t47 = x_1 + t46
    t50 = 3.0 * u_1
    t51 = u_1 + u_1
    t52 = t50 + t51
    t53 = t52 + u_1
    t54 = t3 * t53
    t55 = x_2 + t54
    return jnp.stack([t30, t47, t55])


def step_with_jacobians(x, u, p):
    """(x', A = df/dx, B = df/du).  (nx,), (nu,), (np,) -> (nx,), (nx, nx), (nx, nu)"""
    dtype = jnp.result_type(x, u, 0.0)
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
    t17 = p_0 / 2.0
    t18 = t17 * u_1
    t19 = x_2 + t18
    t20 = jnp.cos(t19)
    t21 = u_0 * t20
    t22 = t21 + t21
    t23 = t16 + t22
    t24 = p_0 * u_1
    t25 = x_2 + t24
    t26 = jnp.cos(t25)
    t27 = u_0 * t26
    t28 = t23 + t27
    t29 = t3 * t28
    t30 = x_0 + t29
    t33 = jnp.sin(x_2)
    t34 = u_0 * t33
    t35 = jnp.sin(t12)
    t36 = u_0 * t35
    t37 = t36 + t36
    t38 = t34 + t37
    t39 = jnp.sin(t19)
    t40 = u_0 * t39
    t41 = t40 + t40
    t42 = t38 + t41
    t43 = jnp.sin(t25)
    t44 = u_0 * t43
    t45 = t42 + t44
    t46 = t3 * t45
    t47 = x_1 + t46
    t50 = 3.0 * u_1
    t51 = u_1 + u_1
    t52 = t50 + t51
    t53 = t52 + u_1
    t54 = t3 * t53
    t55 = x_2 + t54
    t65 = jnp.sin(t12)
    t66 = u_0 * t65
    t67 = -t66
    t68 = t67 + t67
    t69 = jnp.sin(x_2)
    t70 = u_0 * t69
    t71 = t68 - t70
    t72 = jnp.sin(t19)
    t73 = u_0 * t72
    t74 = -t73
    t75 = t74 + t74
    t76 = t71 + t75
    t77 = jnp.sin(t25)
    t78 = u_0 * t77
    t79 = t76 - t78
    t80 = t3 * t79
    t82 = jnp.cos(x_2)
    t83 = u_0 * t82
    t84 = jnp.cos(t12)
    t85 = u_0 * t84
    t86 = t85 + t85
    t87 = t83 + t86
    t88 = jnp.cos(t19)
    t89 = u_0 * t88
    t90 = t89 + t89
    t91 = t87 + t90
    t92 = jnp.cos(t25)
    t93 = u_0 * t92
    t94 = t91 + t93
    t95 = t3 * t94
    t98 = t13 + t13
    t99 = t6 + t98
    t100 = t20 + t20
    t101 = t99 + t100
    t102 = t101 + t26
    t103 = t3 * t102
    t105 = t35 + t35
    t106 = t33 + t105
    t107 = t39 + t39
    t108 = t106 + t107
    t109 = t108 + t43
    t110 = t3 * t109
    t113 = jnp.sin(t12)
    t114 = t113 * t9
    t115 = u_0 * t114
    t116 = -t115
    t117 = t116 + t116
    t118 = jnp.sin(t19)
    t119 = t118 * t17
    t120 = u_0 * t119
    t121 = -t120
    t122 = t121 + t121
    t123 = t117 + t122
    t124 = jnp.sin(t25)
    t125 = t124 * p_0
    t126 = u_0 * t125
    t127 = t123 - t126
    t128 = t3 * t127
    t130 = jnp.cos(t12)
    t131 = t130 * t9
    t132 = u_0 * t131
    t133 = t132 + t132
    t134 = jnp.cos(t19)
    t135 = t134 * t17
    t136 = u_0 * t135
    t137 = t136 + t136
    t138 = t133 + t137
    t139 = jnp.cos(t25)
    t140 = t139 * p_0
    t141 = u_0 * t140
    t142 = t138 + t141
    t143 = t3 * t142
    return jnp.stack([t30, t47, t55]), jnp.stack([1.0, 0.0, t80, 0.0, 1.0, t95, 0.0, 0.0, 1.0]).reshape(3, 3), jnp.stack([t103, t128, t110, t143, 0.0, p_0]).reshape(3, 2)


def position(x, p):
    """Workspace position [m].  (nx,), (np,) -> (2,)"""
    dtype = jnp.result_type(x, 0.0)
    x = jnp.asarray(x, dtype)
    x_0 = x[0]
    x_1 = x[1]
    return jnp.stack([x_0, x_1])


def position_with_jacobian(x, p):
    """(position, d position / dx).  (nx,), (np,) -> (2,), (2, nx)"""
    dtype = jnp.result_type(x, 0.0)
    x = jnp.asarray(x, dtype)
    x_0 = x[0]
    x_1 = x[1]
    return jnp.stack([x_0, x_1]), jnp.asarray([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], dtype)


def state_from_position(q, p):
    """A rest state at position q.  (2,), (np,) -> (nx,)"""
    dtype = jnp.result_type(q, 0.0)
    q = jnp.asarray(q, dtype)
    q_0 = q[0]
    q_1 = q[1]
    return jnp.stack([q_0, q_1, 0.0])
