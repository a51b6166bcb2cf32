"""Declare a kinematic bicycle in CasADi, register it, and step it with JAX.

Run: ``python examples/custom_bicycle.py`` (a few seconds). Other scripts can
``from examples.custom_bicycle import register_bicycle`` or pass this file to
``mdoc dynamics --plugin examples/custom_bicycle.py``.
"""

import casadi as ca
import jax.numpy as jnp

import dynamics


def bicycle() -> dynamics.ModelSpec:
    """Kinematic bicycle, rear-axle reference point; wheelbase L [m]."""
    x, y, theta, v = (ca.SX.sym(n) for n in ("x", "y", "theta", "v"))
    accel, steer = ca.SX.sym("accel"), ca.SX.sym("steer")
    wheelbase = ca.SX.sym("wheelbase")
    return dynamics.ModelSpec.continuous(
        "bicycle",
        state=ca.vertcat(x, y, theta, v),
        control=ca.vertcat(accel, steer),
        xdot=ca.vertcat(v * ca.cos(theta), v * ca.sin(theta), v / wheelbase * ca.tan(steer), accel),
        position=ca.vertcat(x, y),
        params={"wheelbase": (wheelbase, 0.3)},
        control_lower=(-1.0, -0.5),
        control_upper=(1.0, 0.5),
        state_lower=(-ca.inf, -ca.inf, -ca.inf, -1.0),
        state_upper=(ca.inf, ca.inf, ca.inf, 1.0),
        state_units=("m", "m", "rad", "m/s"),
        control_units=("m/s^2", "rad"),
        integrator="rk4",
        heading_index=2,
        description="kinematic bicycle, acceleration and steering control",
    )


def register_bicycle() -> dynamics.Model:
    """Register ``bicycle`` once (calling again is fine) and return it with default parameters."""
    if "bicycle" not in dynamics.available():
        dynamics.register(bicycle)
    return dynamics.get("bicycle")


if __name__ == "__main__":
    model = register_bicycle()
    x = jnp.array([0.0, 0.0, 0.0, 0.5])
    u = jnp.array([0.2, 0.3])
    x_next, A, B = model.step_with_jacobians(x, u)
    print(f"{model.name}: nx={model.nx}, nu={model.nu}, dt={model.dt} s")
    print(
        "relative degree", model.relative_degree, "bounds", model.control_lower, model.control_upper
    )
    print("x_next =", x_next)
    print("A =\n", A)
    print("B =\n", B)
    longer = dynamics.get("bicycle", wheelbase=0.5, dt=0.05)
    print("wheelbase 0.5, dt 0.05: x_next =", longer.step(x, u))
else:
    # Loaded as a plugin file (mdoc dynamics --plugin ...): register on import.
    register_bicycle()
