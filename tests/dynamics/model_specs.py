"""User models declared in the tests (helpers, not tests)."""


def kitchen_sink_spec(name: str = "kitchen_sink"):
    """A user model with parameters, bounds and many CasADi operations (smooth where probed)."""
    import casadi as ca

    import dynamics

    px, py, a, b = (ca.SX.sym(n) for n in ("px", "py", "a", "b"))
    u1, u2 = ca.SX.sym("u1"), ca.SX.sym("u2")
    k, c = ca.SX.sym("k"), ca.SX.sym("c")
    xdot = ca.vertcat(
        ca.tanh(u1) * ca.cos(a) + k * ca.sqrt(1 + b**2),
        u2 * ca.sin(a) + ca.atan2(b, 1 + px**2) - c * py**3,
        ca.exp(-(px**2)) * u1 + ca.fmin(b, 0.5) + 0.1 * ca.fabs(py) + ca.if_else(px > 0, u2, -u2),
        0.1 * (b * b + 1) ** 1.5 - ca.log(2 + ca.cos(b)) + ca.fmax(u1, u2) / (1 + k),
    )
    return dynamics.ModelSpec.continuous(
        name,
        state=ca.vertcat(px, py, a, b),
        control=ca.vertcat(u1, u2),
        xdot=xdot,
        position=ca.vertcat(px + c * ca.cos(a), py + c * ca.sin(a)),
        state_from_position=lambda q: ca.vertcat(q[0] - c, q[1], 0, 0),
        params={"k": (k, 0.5), "c": (c, 0.1)},
        control_lower=(-1.0, -2.0),
        control_upper=(1.0, 2.0),
        integrator="rk4",
        heading_index=2,
    )


def point_spec(name: str, **changes):
    """A small valid continuous-time model (2 states, 2 controls, param ``gain``); ``changes``
    replaces any ``ModelSpec.continuous`` argument, for validation tests."""
    import casadi as ca

    import dynamics

    x = ca.SX.sym("x", 2)
    u = ca.SX.sym("u", 2)
    gain = ca.SX.sym("gain")
    args = dict(
        state=x,
        control=u,
        xdot=gain * u,
        position=x,
        params={"gain": (gain, 1.0)},
        control_lower=(-1.0, -1.0),
        control_upper=(1.0, 1.0),
        integrator="euler",
    )
    args.update(changes)
    return dynamics.ModelSpec.continuous(name, **args)
