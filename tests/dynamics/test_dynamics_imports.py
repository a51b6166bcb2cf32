"""Planning with built-in models never imports CasADi; ``mdoc dynamics`` lists the registry."""

import json
import subprocess
import sys
import textwrap

from dynamics.generate import GENERATED_DIR

PLAN_WITHOUT_CASADI = """
import json, sys
import jax, jax.numpy as jnp
import dynamics, mdoc
from mdoc.config import MDOCConfig
from mdoc.maps import load_map
from mdoc.planner import plan
from mdoc.problem import Problem

for name in dynamics.available():
    model = dynamics.get(name, dt=0.1)
    x = jnp.zeros((8, model.nx))
    u = jnp.ones((8, model.nu))
    jax.block_until_ready(jax.jit(jax.vmap(model.step_with_jacobians))(x, u))
model = dynamics.get("single_integrator")
env = load_map("empty")
problem = Problem.create(model, env, [-0.5, 0.0], [0.5, 0.0])
config = MDOCConfig.create(num_samples=4, num_steps=2, horizon=4)
result = plan(model, env, [problem], config, key=jax.random.key(0))
jax.block_until_ready(result)
heavy = sorted(m for m in sys.modules if m.split(".")[0] in ("casadi", "mujoco", "fcl"))
print(json.dumps({"heavy": heavy, "models": list(dynamics.available())}))
"""


def test_planning_with_builtins_does_not_import_casadi():
    out = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(PLAN_WITHOUT_CASADI)],
        capture_output=True,
        text=True,
        timeout=300,
        check=True,
    )
    report = json.loads(out.stdout.strip().splitlines()[-1])
    assert report["heavy"] == []
    assert {"double_integrator", "single_integrator", "unicycle"} <= set(report["models"])


def test_generated_code_has_no_casadi_reference():
    for path in GENERATED_DIR.glob("*.py"):
        text = path.read_text(encoding="utf-8")
        assert "casadi" not in text.replace("CasADi", ""), path.name


def test_mdoc_dynamics_prints_the_registry(capsys):
    from mdoc.cli import main

    assert main(["dynamics"]) == 0
    lines = capsys.readouterr().out.splitlines()
    header = lines[0].split()
    assert header[:3] == ["name", "nx", "nu"] and set(lines[1]) <= {"-", " "}
    rows = {line.split()[0]: line for line in lines[2:]}
    assert {"double_integrator", "single_integrator", "unicycle"} <= set(rows)
    assert rows["unicycle"].split()[1:3] == ["3", "2"]
    assert "[-1, 1], [-2, 2]" in rows["unicycle"] and "0.078125" in rows["unicycle"]
    assert "vx [-1, 1], vy [-1, 1]" in rows["double_integrator"]


def test_mdoc_dynamics_plugin_option(tmp_path, capsys):
    from mdoc.cli import main

    good = tmp_path / "cli_plugin.py"
    good.write_text(
        "import dynamics\nfrom model_specs import point_spec\n"
        "dynamics.register(point_spec('cli_point'))\n",
        encoding="utf-8",
    )
    assert main(["dynamics", "--plugin", str(good)]) == 0
    out = capsys.readouterr().out
    assert any(
        line.startswith("cli_point ") and "plugin cli_plugin.py" in line
        for line in out.splitlines()
    )

    bad = tmp_path / "cli_bad.py"
    bad.write_text("raise ValueError('no model here')\n", encoding="utf-8")
    assert main(["dynamics", "--plugin", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert err.startswith("mdoc: error: plugin ") and "ValueError: no model here" in err
