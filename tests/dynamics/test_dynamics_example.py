"""examples/custom_bicycle.py: a user model declared in CasADi plans to its goal."""

import importlib.util
import subprocess
import sys
from pathlib import Path

import dynamics

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "custom_bicycle.py"


def test_custom_bicycle_example_plans_to_its_goal(capsys):
    spec = importlib.util.spec_from_file_location("custom_bicycle_example", EXAMPLE)
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)  # registers the model, as a plugin file would
    assert "bicycle" in dynamics.available()
    model = dynamics.get("bicycle")
    assert (model.nx, model.nu, model.heading_index, model.relative_degree) == (4, 2, 2, 2)
    assert example.main(["--samples", "32", "--steps", "40", "--horizon", "48"]) == 0
    out = capsys.readouterr().out
    assert "status: feasible" in out and "goal reached" in out


def test_readme_custom_model_snippet_runs():
    readme = (EXAMPLE.parents[1] / "README.md").read_text(encoding="utf-8")
    section = readme[readme.index("### A custom model in about 20 lines") :]
    code = section[section.index("```python\n") + len("```python\n") :]
    code = code[: code.index("```")]
    check = "\nprint(model.params, model.nx, model.nu, model.relative_degree)\n"
    out = subprocess.run(
        [sys.executable, "-c", code + check], capture_output=True, text=True, timeout=120
    )
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.split() == ["(('dt',", "0.05),", "('wheelbase',", "0.5))", "4", "2", "2"]
