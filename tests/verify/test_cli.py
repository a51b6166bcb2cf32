"""``python -m verify`` and ``verify.main``: exit codes, output, bad input, no mdoc import."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

import verify


@pytest.fixture(scope="module")
def files(tmp_path_factory, base_plan):
    d = tmp_path_factory.mktemp("cli")
    goals = np.array(base_plan.goals)
    goals[1] += [0.3, 0.0]
    paths = {
        "good": verify.write_plan(base_plan, d / "good.json"),
        "bad": verify.write_plan(base_plan.replace(goals=goals), d / "bad.json"),
        "broken": d / "broken.json",
        "unknown": d / "unknown.json",
    }
    paths["broken"].write_text('{"format": "mdoc-plan", "version": 1', encoding="utf-8")
    data = json.loads(paths["good"].read_text(encoding="utf-8"))
    data["dynamics"]["name"] = "hovercraft"
    paths["unknown"].write_text(json.dumps(data), encoding="utf-8")
    data["dynamics"]["name"] = "unicycle"  # 2-D states, but the unicycle has nx = 3
    paths["mismatch"] = d / "mismatch.json"
    paths["mismatch"].write_text(json.dumps(data), encoding="utf-8")
    good = paths["good"].read_text(encoding="utf-8")
    paths["robots twice"] = d / "twice.json"  # the second list is the bad plan's
    bad_robots = json.dumps(json.loads(paths["bad"].read_text(encoding="utf-8"))["robots"])
    paths["robots twice"].write_text(good.rstrip()[:-1] + f', "robots": {bad_robots}}}')
    data = json.loads(good)
    data["planner"]["deep"] = json.loads("[" * 900 + "]" * 900)
    paths["deep planner"] = d / "deep.json"
    paths["deep planner"].write_text(json.dumps(data), encoding="utf-8")
    paths["5000 deep"] = d / "deep5000.json"
    paths["5000 deep"].write_text(good.rstrip()[:-1] + ', "x": ' + "[" * 5000 + "]" * 5000 + "}")
    return paths


def test_pass_table(files, capsys):
    assert verify.main([str(files["good"]), "--no-dynamic"]) == 0
    out = capsys.readouterr().out
    assert "verdict: PASS" in out and "mujoco.kinematic_contacts" in out
    assert "mujoco.tracking" not in out  # --no-dynamic skips the dynamic replay


def test_fail_json(files, capsys):
    assert verify.main([str(files["bad"]), "--json"]) == 1
    report = json.loads(capsys.readouterr().out)
    assert report["verdict"] == "FAIL"
    (goal,) = [c for c in report["checks"] if c["name"] == "model.goal"]
    assert not goal["passed"] and goal["value"] == pytest.approx(0.3)
    assert goal["limit"] == 0.05 and goal["unit"] == "m" and "robot 1 ends at" in goal["reason"]
    assert all(
        set(c) >= {"name", "passed", "value", "limit", "unit", "reason"} for c in report["checks"]
    )


@pytest.mark.parametrize(
    ("name", "message"),
    [
        ("broken", "not valid JSON"),
        ("unknown", "hovercraft"),
        ("mismatch", "nx=2, nu=2 but model 'unicycle' has nx=3"),
        ("missing", "no such file"),
        ("robots twice", "duplicate key 'robots'"),
        ("deep planner", "nested more than 64 levels deep"),
        ("5000 deep", "nested more than 64 levels deep"),
    ],
)
def test_bad_input_one_line_exit_2(files, tmp_path, capsys, name, message):
    path = files.get(name, tmp_path / "missing.json")
    assert verify.main([str(path)]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and "Traceback" not in err


def test_module_entry_point_and_no_mdoc_import(files):
    code = (
        "import sys, runpy; sys.argv = ['verify', sys.argv[1], '--no-dynamic']\n"
        "try:\n    runpy.run_module('verify', run_name='__main__')\n"
        "except SystemExit as e:\n    status = e.code\n"
        "bad = sorted(m for m in sys.modules if m == 'mdoc' or m.startswith('mdoc.'))\n"
        "print('STATUS', status, 'MDOC', bad)\n"
    )
    run = subprocess.run(
        [sys.executable, "-c", code, str(files["bad"])], capture_output=True, text=True, timeout=300
    )
    assert "STATUS 1 MDOC []" in run.stdout, run.stdout + run.stderr
    assert "verdict: FAIL" in run.stdout


def test_import_is_cheap():
    code = (
        "import sys, verify\n"
        "heavy = [m for m in ('jax', 'mujoco', 'fcl', 'mdoc') if m in sys.modules]\n"
        "print(heavy)\n"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert run.stdout.strip() == "[]", run.stdout + run.stderr
