"""Shared fixtures of the dynamics tests: a private cache directory and a user model."""

import pytest


@pytest.fixture(autouse=True, scope="session")
def _private_cache(tmp_path_factory):
    """Generated code of test models goes to a temporary cache, not ~/.cache."""
    mp = pytest.MonkeyPatch()
    mp.setenv("MDOC_CACHE_DIR", str(tmp_path_factory.mktemp("dynamics-cache")))
    yield
    mp.undo()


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


@pytest.fixture(scope="session")
def kitchen_sink():
    return kitchen_sink_spec
