"""examples/custom_bicycle.py and discrete_drag.py: user models declared in CasADi plan to
their goals."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

import dynamics

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
EXAMPLE = EXAMPLES / "custom_bicycle.py"


pytestmark = pytest.mark.slow  # the example scripts plan end to end


def _load(path: Path):
    """The example as a module; loading it registers its model, as a plugin file would."""
    spec = importlib.util.spec_from_file_location(f"{path.stem}_example", path)
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    return example


def test_custom_bicycle_example_plans_to_its_goal(capsys):
    example = _load(EXAMPLE)
    assert "bicycle" in dynamics.available()
    model = dynamics.get("bicycle")
    assert (model.nx, model.nu, model.heading_index, model.relative_degree) == (4, 2, 2, 2)
    assert example.main(["--samples", "32", "--steps", "40", "--horizon", "48"]) == 0
    out = capsys.readouterr().out
    assert "status: feasible" in out and "goal reached" in out


def test_discrete_model_example_steps_exactly_and_plans_to_its_goal(capsys):
    example = _load(EXAMPLES / "discrete_drag.py")
    meta = dynamics.meta("drag_point")
    assert (meta.time, meta.integrator, meta.relative_degree) == ("discrete", None, 2)
    assert dict(zip(meta.param_names, meta.param_defaults, strict=True)) == {
        "drag": 1.0,
        "dt": dynamics.DEFAULT_DT,
    }
    model = dynamics.get("drag_point", drag=3.0, dt=0.1)
    rng = np.random.default_rng(0)
    for _ in range(5):
        x, u = rng.uniform(-1, 1, 4), rng.uniform(-1, 1, 2)
        np.testing.assert_allclose(
            np.asarray(model.step(x, u)), example.exact_step(x, u, 0.1, 3.0), atol=1e-6
        )
    assert example.main(["--drag", "1", "--budget", "32", "40", "48"]) == 0
    (row,) = capsys.readouterr().out.splitlines()
    assert row.startswith("drag [1/s] 1  status feasible") and row.endswith("ok True")
