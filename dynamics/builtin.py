"""Declarations of the built-in models.

The generated JAX code of these lives in ``dynamics/generated/`` and is what
:func:`dynamics.get` loads, so using a built-in never needs CasADi. Each
function here builds the CasADi declaration (imported lazily) and is used by
``python -m dynamics.generate`` to regenerate that code.

=====================  ===================  ============================  ===============
model                  state                control and bounds            discretisation
=====================  ===================  ============================  ===============
``single_integrator``  x, y [m]             vx, vy in [-1, 1] m/s         Euler (exact)
``double_integrator``  x, y [m],            ax, ay in [-1, 1] m/s^2       exact zero-order
                       vx, vy in [-1, 1]                                  hold (discrete)
                       m/s
``unicycle``           x, y [m], theta      v in [-1, 1] m/s,             RK4
                       [rad]                omega in [-2, 2] rad/s
=====================  ===================  ============================  ===============

All use ``dt = 5/64`` s by default; position is ``(x, y)``.
"""

from __future__ import annotations

from dynamics._spec import DEFAULT_DT, ModelSpec


def single_integrator() -> ModelSpec:
    """x' = x + u dt: planar point with velocity control, ``|u|_inf <= 1`` m/s."""
    import casadi as ca

    x, y, vx, vy = (ca.SX.sym(n) for n in ("x", "y", "vx", "vy"))
    return ModelSpec.continuous(
        "single_integrator",
        state=ca.vertcat(x, y),
        control=ca.vertcat(vx, vy),
        xdot=ca.vertcat(vx, vy),
        position=ca.vertcat(x, y),
        control_lower=(-1.0, -1.0),
        control_upper=(1.0, 1.0),
        integrator="euler",
        dt=DEFAULT_DT,
        state_units=("m", "m"),
        control_units=("m/s", "m/s"),
        description="planar point, velocity control",
    )


def double_integrator() -> ModelSpec:
    """Planar point mass with acceleration control, exact zero-order-hold steps.

    ``p' = p + v dt + a dt^2 / 2``, ``v' = v + a dt``; ``|a|_inf <= 1`` m/s^2 and
    velocity state bounds ``|v|_inf <= 1`` m/s.
    """
    import casadi as ca

    x, y, vx, vy = (ca.SX.sym(n) for n in ("x", "y", "vx", "vy"))
    ax, ay = ca.SX.sym("ax"), ca.SX.sym("ay")
    dt = ca.SX.sym("dt")
    return ModelSpec.discrete(
        "double_integrator",
        state=ca.vertcat(x, y, vx, vy),
        control=ca.vertcat(ax, ay),
        next_state=ca.vertcat(
            x + vx * dt + ax * dt**2 / 2,
            y + vy * dt + ay * dt**2 / 2,
            vx + ax * dt,
            vy + ay * dt,
        ),
        position=ca.vertcat(x, y),
        params={"dt": (dt, DEFAULT_DT)},
        control_lower=(-1.0, -1.0),
        control_upper=(1.0, 1.0),
        state_lower=(-float("inf"), -float("inf"), -1.0, -1.0),
        state_upper=(float("inf"), float("inf"), 1.0, 1.0),
        state_units=("m", "m", "m/s", "m/s"),
        control_units=("m/s^2", "m/s^2"),
        description="planar point mass, acceleration control (exact ZOH)",
    )


def unicycle() -> ModelSpec:
    """Kinematic unicycle: ``xdot = v cos(theta)``, ``ydot = v sin(theta)``, ``thetadot = omega``.

    ``v in [-1, 1]`` m/s, ``omega in [-2, 2]`` rad/s, RK4 steps.
    """
    import casadi as ca

    x, y, theta = ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("theta")
    v, omega = ca.SX.sym("v"), ca.SX.sym("omega")
    return ModelSpec.continuous(
        "unicycle",
        state=ca.vertcat(x, y, theta),
        control=ca.vertcat(v, omega),
        xdot=ca.vertcat(v * ca.cos(theta), v * ca.sin(theta), omega),
        position=ca.vertcat(x, y),
        control_lower=(-1.0, -2.0),
        control_upper=(1.0, 2.0),
        integrator="rk4",
        dt=DEFAULT_DT,
        state_units=("m", "m", "rad"),
        control_units=("m/s", "rad/s"),
        heading_index=2,
        description="kinematic unicycle, speed and yaw-rate control",
    )


BUILTINS = {
    "single_integrator": single_integrator,
    "double_integrator": double_integrator,
    "unicycle": unicycle,
}
"""Name -> declaration factory of every built-in model."""
