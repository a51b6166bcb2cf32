"""Each example script runs (with tiny settings) and produces what it promises."""

from __future__ import annotations

import contextlib
import io
import runpy
from pathlib import Path

import pytest
from PIL import Image

import verify
from mdoc.maps import available_maps

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
TINY = ["--samples", "8", "--steps", "4", "--horizon", "16"]


def run_example(name: str, argv: list[str]) -> str:
    """Run ``examples/<name>.py``'s ``main(argv)`` in this process; return its stdout."""
    module = runpy.run_path(str(EXAMPLES / f"{name}.py"))
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert module["main"](argv) == 0
    return out.getvalue()


def test_every_example_is_tested():
    tested = {"plan_each_map", "plan_each_dynamics", "batch_verify", "paper_benchmark_small"}
    tested |= {
        "diffusion_process",
        "custom_bicycle",
        "discrete_drag",
    }  # the last two: tests/dynamics
    assert {p.stem for p in EXAMPLES.glob("*.py")} == tested


@pytest.mark.slow
def test_plan_each_map(tmp_path):
    # one map per code path (circle setup, the map's own task, random setup): every map
    # compiles its own planner, too slow for CI with all eight
    maps = ["empty", "narrow", "random"]
    assert set(maps) <= set(available_maps())
    argv = [*TINY, "--robots", "2", "--maps", *maps, "--out", str(tmp_path)]
    out = run_example("plan_each_map", argv).splitlines()
    assert len(out) == len(maps) + 2  # header, one row per map, the closing line
    for name, row in zip(maps, out[1:], strict=False):
        assert row.split()[0] == name
        assert ("  PASS" in row) != ("  FAIL: " in row)  # a verdict in every row
        plan = verify.read_plan(tmp_path / f"{name}.json")
        assert plan.map_name == name
        assert plan.num_robots == (1 if name == "narrow" else 2)


@pytest.mark.slow
def test_plan_each_dynamics(tmp_path):
    out = run_example("plan_each_dynamics", [*TINY, "--robots", "2", "--out", str(tmp_path)])
    for name in ("single_integrator", "double_integrator", "unicycle"):
        assert name in out
        assert verify.read_plan(tmp_path / f"{name}.json").dynamics == name
        assert (tmp_path / f"{name}.png").is_file()


@pytest.mark.slow
def test_batch_verify(tmp_path):
    argv = [*TINY, "--count", "3", "--robots", "2", "--out", str(tmp_path)]
    out = run_example("batch_verify", argv)
    assert len(list(tmp_path.glob("random_*.json"))) == 3
    assert out.strip().splitlines()[-1].endswith("to verify them all)")
    again = run_example("batch_verify", sorted(str(p) for p in tmp_path.glob("*.json")))
    summary = out.strip().splitlines()[-1].split(" (")[0]  # "k of 3 plans pass"
    assert again.strip().splitlines()[-1].startswith(summary)


@pytest.mark.slow
def test_paper_benchmark_small(tmp_path):
    reference = tmp_path / "ref.csv"
    reference.write_text(
        "instance,method,robots,trials,success_rate,median_time_s,mean_time_s,"
        "median_expansions,mean_path_length,mean_geo_1e4\n"
        "EmptyCircle,MDOC-CBS,2,10,1.0,1.5,1.1,1.0,1.7,0.6\n"
    )
    argv = [*TINY, "--robots", "2", "--trials", "1", "--reference", str(reference)]
    out = run_example("paper_benchmark_small", argv).strip().splitlines()
    assert out[0].startswith("N = 2, seed 0: ")
    row = [c.strip() for c in out[-1].strip("|").split("|")]
    assert row[:5] == ["empty-circle", "single_integrator", "cbs", "2", "1"]
    assert row[5] in ("0.00", "1.00")
    assert row[-5:] == ["1.0", "1.5", "1.0", "1.7", "0.6"]  # the authors' numbers, from the CSV


@pytest.mark.slow
def test_diffusion_process(tmp_path):
    out = run_example("diffusion_process", [*TINY, "--maps", "narrow", "--out", str(tmp_path)])
    assert "narrow:" in out
    with Image.open(tmp_path / "diffusion_narrow.png") as image:
        assert image.format == "PNG" and image.size[0] > 2 * image.size[1]  # three panels
