"""User models declared in the tests (helpers, not tests)."""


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
