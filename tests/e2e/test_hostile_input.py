"""Hostile input to the ``mdoc`` command: each case is exit 2, one line on stderr, no file left.

Every case here is refused before any planning (``mdoc.cbs.solve`` is replaced by a
function that fails the test if it is called).
"""

from __future__ import annotations

import pytest

INSTANCE = """\
environment:
  min: [0, 0]
  max: [3, 1.5]
  obstacles:
    - {type: box, center: [1.5, 0.75], size: [0.3, 0.3]}
robots:
  - {type: single_integrator_0, start: [0.5, 0.5], goal: [2.5, 1.0]}
"""


@pytest.fixture
def no_planning(monkeypatch):
    """Fail the test if anything starts planning."""
    from mdoc import cbs

    monkeypatch.setattr(cbs, "solve", lambda *a, **k: pytest.fail("planned"))
    monkeypatch.setattr(cbs.prioritized, "solve", lambda *a, **k: pytest.fail("planned"))


def _one_error_line(code: int, out: str, err: str, expected: str) -> None:
    assert code == 2, err
    assert err.startswith("mdoc: error: ") and len(err.strip().splitlines()) == 1, err
    assert expected in err, err
    assert "Traceback" not in err and out == ""


# ------------------------------------------------------------ dynobench instance keys

MISSPELT = {
    "top level": (("robots:", "robot:"), "unknown key 'robot'; did you mean 'robots'?"),
    "environment": (("obstacles:", "obstacle:"), "did you mean 'obstacles'?"),
    "obstacle": (("center:", "centre:"), "obstacles[0] has unknown key 'centre'"),
    "robot entry": (("goal:", "gaol:"), "robots[0] has unknown key 'gaol'; did you mean 'goal'?"),
}


@pytest.mark.parametrize("case", sorted(MISSPELT))
def test_misspelt_dynobench_key_is_refused(case, tmp_path, run_cli, no_planning):
    (right, wrong), expected = MISSPELT[case]
    assert right in INSTANCE
    instance = tmp_path / "db.yaml"
    instance.write_text(INSTANCE.replace(right, wrong, 1))
    out = tmp_path / "plan.json"
    code, stdout, err = run_cli(["plan", str(instance), "--out", str(out)])
    _one_error_line(code, stdout, err, expected)
    assert err.startswith("mdoc: error: instance db.yaml: ")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["db.yaml"]


def test_misspelt_dynobench_key_is_refused_as_a_map(tmp_path, run_cli):
    instance = tmp_path / "db.yaml"
    instance.write_text(INSTANCE.replace("obstacles:", "obstacle:"))
    code, stdout, err = run_cli(["maps", str(instance)])
    _one_error_line(code, stdout, err, "did you mean 'obstacles'?")


# ------------------------------------------------------------------------------- plugins

REDEFINE_UNICYCLE = """\
import casadi as ca

import dynamics

x, u = ca.SX.sym("x", 2), ca.SX.sym("u", 2)
dynamics.register(
    dynamics.ModelSpec.continuous(
        "unicycle", state=x, control=u, xdot=u, position=x,
        control_lower=(-1.0, -1.0), control_upper=(1.0, 1.0), integrator="euler",
    )
)
"""


def test_plugin_redefining_a_builtin_names_the_plugin_file(tmp_path, run_cli):
    plugin = tmp_path / "my_models.py"
    plugin.write_text(REDEFINE_UNICYCLE)
    code, out, err = run_cli(["dynamics", "--plugin", str(plugin)])
    _one_error_line(code, out, err, f"plugin {plugin}: model 'unicycle' is already registered")
    assert "(builtin)" in err
