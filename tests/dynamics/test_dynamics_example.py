"""examples/custom_bicycle.py: a user model declared in CasADi plans to its goal."""

import importlib.util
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
    assert "status: solved" in out and "goal reached" in out
