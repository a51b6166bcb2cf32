"""Finite but huge values: a FAIL with a reason, never a crash, a hang or a log file.

The plans run in a subprocess, so a segfault (FCL's broad phase on 1e200 once
did that) is a failed test with its exit status, not a dead test session.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import verify
from verify._reach import far_outside
from verify.mjx_replay import mjx_check
from verify.planfile import PlanFormatError, plan_from_dict

DATA = Path(__file__).parent / "data" / "valid"
VALUES = (1e200, -1e200, 1e30, 1e8)
GEOMETRIC = (
    "fcl.robot_clearance",
    "fcl.obstacle_clearance",
    "fcl.continuous_robot",
    "fcl.continuous_obstacle",
    "mujoco.kinematic_contacts",
    "mujoco.dynamic_contacts",
    "mujoco.tracking",
)
# Run every file through the command line's main in one process (one JAX start-up);
# each verdict is one JSON line, so anything else on stdout (MuJoCo's printed
# warnings) breaks the parse.
RUNNER = """
import contextlib, io, json, sys, verify
for path in sys.argv[1:]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = verify.main([path, "--json"])
    print(json.dumps({"path": path, "status": status, "out": out.getvalue(),
                      "err": err.getvalue()}), flush=True)
"""


def _cases() -> dict[str, dict]:
    """name -> plan dict: one huge value at one state, or a whole robot moved by it."""
    cases = {}
    for model, k in (("single_integrator", 0), ("unicycle", 0), ("unicycle", 2)):
        base = json.loads((DATA / f"{model}-conveyor.json").read_text(encoding="utf-8"))
        for v in VALUES:
            one = json.loads(json.dumps(base))
            one["robots"][0]["states"][10][k] = v
            cases[f"{model}-x{k}-{v:g}-one-state"] = one
            shifted = json.loads(json.dumps(base))
            for row in (*shifted["robots"][1]["states"], shifted["robots"][1]["start"]):
                row[k] += v
            cases[f"{model}-x{k}-{v:g}-whole-robot"] = shifted
    base = json.loads((DATA / "single_integrator-conveyor.json").read_text(encoding="utf-8"))
    wide = json.loads(json.dumps(base))
    wide["robot_radius"] = 3.0  # wider than the 2 m map: left out of the engines
    cases["radius-wider-than-map"] = wide
    # Robots of radius 1 km around 0.1 m boxes on a 10 km map: FCL's penetration solver
    # never returned for such nested pairs; the closed form answers them.
    nested = json.loads(json.dumps(base))
    nested["robot_radius"] = 1e3
    nested["map"]["bounds"] = [-5e3, 5e3, -5e3, 5e3]
    cases["radius-1km-around-boxes"] = nested
    return cases


CASES = _cases()


@pytest.fixture(scope="module")
def verdicts(tmp_path_factory) -> dict[str, dict]:
    d = tmp_path_factory.mktemp("huge")
    paths = []
    for name, data in CASES.items():
        paths.append(d / f"{name}.json")
        paths[-1].write_text(json.dumps(data), encoding="utf-8")
    run = subprocess.run(
        [sys.executable, "-c", RUNNER, *map(str, paths)],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=d,
    )
    assert run.returncode == 0, f"exit {run.returncode}: {run.stderr[-2000:]}"
    assert not (d / "MUJOCO_LOG.TXT").exists(), "MuJoCo wrote a log file"
    lines = run.stdout.splitlines()
    assert len(lines) == len(paths), run.stdout[-2000:]
    out = {}
    for line in lines:
        row = json.loads(line)  # no stray MuJoCo warnings between the verdicts
        out[Path(row["path"]).stem] = row
    return out


@pytest.mark.parametrize("name", sorted(CASES))
def test_huge_value_is_a_fail_with_a_reason(verdicts, name):
    row = verdicts[name]
    assert row["status"] == 1 and row["err"] == "", row["err"]
    report = json.loads(row["out"])
    assert report["verdict"] == "FAIL"
    checks = {c["name"]: c for c in report["checks"]}
    assert all(c["reason"] for c in checks.values() if not c["passed"])
    robot = 0 if name.endswith("one-state") else 1
    if name == "radius-wider-than-map":
        for geometric in GEOMETRIC:
            reason = checks[geometric]["reason"]
            assert "robot(s) 0, 1 not checked: radius up to 3 m" in reason, geometric
        assert not checks["fcl.workspace"]["passed"]
    if name == "radius-1km-around-boxes":
        assert "robot 0 touches box 0" in checks["fcl.obstacle_clearance"]["reason"]
        assert not checks["fcl.continuous_obstacle"]["passed"]
    if "-x0-" in name:  # a position: outside the workspace, left out of the engines
        assert not checks["fcl.workspace"]["passed"]
        assert f"robot {robot} touches wall" in checks["fcl.workspace"]["reason"]
        for geometric in GEOMETRIC:
            assert f"robot(s) {robot} not checked" in checks[geometric]["reason"], geometric
    if name.endswith("one-state"):  # a jump there and back: states no control produces
        assert not checks["model.residual"]["passed"]
        assert "worst: robot 0, step " in checks["model.residual"]["reason"]
    elif name.endswith("whole-robot"):  # moved: starts and ends elsewhere, or heading unusable
        failed = {n for n, c in checks.items() if not c["passed"]}
        assert failed & {"model.start", "model.goal", "model.residual"}, failed


def test_command_line_on_1e200_exits_1_without_log(tmp_path):
    path = tmp_path / "plan.json"
    path.write_text(json.dumps(CASES["single_integrator-x0-1e+200-one-state"]), encoding="utf-8")
    run = subprocess.run(
        [sys.executable, "-m", "verify", str(path)],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=tmp_path,
    )
    assert run.returncode == 1, f"exit {run.returncode}: {run.stderr[-2000:]}"
    assert "verdict: FAIL" in run.stdout and "not checked" in run.stdout
    assert run.stderr == "" and not (tmp_path / "MUJOCO_LOG.TXT").exists()


def test_far_outside_flags_only_that_robot():
    plan = verify.read_plan(DATA / "single_integrator-conveyor.json")
    p = np.array(plan.states)
    assert not far_outside(plan, p).any()
    p[1, 5, 1] = 2.9  # 1.9 m outside a 2 m wide map: within reach
    assert not far_outside(plan, p).any()
    p[1, 5, 1] = 3.1
    np.testing.assert_array_equal(far_outside(plan, p), [False, True])
    p[0, 0, 0] = np.nan
    np.testing.assert_array_equal(far_outside(plan, p), [True, True])
    # An engine left with no robot fails at once, naming them (MJX is never compiled here).
    check = mjx_check(plan, p, None)
    assert not check.passed and "robot(s) 0, 1 not checked" in check.reason


@pytest.mark.parametrize(
    "edit, message",
    [
        (lambda d: d["map"].update(bounds=[-1e200, 1e200, -1, 1]), "map.bounds: 1e+200 m is"),
        (lambda d: d["map"].update(boxes=[[1e7, 0, 1, 1]]), "map.boxes: 1e+07 m is beyond"),
        (lambda d: d["map"].update(circles=[[0, 0, 1e30]]), "map.circles: 1e+30 m is beyond"),
        (lambda d: d.update(robot_radius=1e8), "robot_radius: 1e+08 m is beyond"),
        # Too small for the engines (MuJoCo refused a box of side 5e-324, a robot of 1e-9 m).
        (lambda d: d.update(robot_radius=5e-324), "robot_radius: .* at least 1e-06, got 4.9"),
        (lambda d: d["robots"][1].update(radius=1e-9), r"robots\[1\].radius: .* at least 1e-06"),
        (lambda d: d["map"].update(boxes=[[0, 0, 5e-324, 1]]), "map.boxes: .* at least 1e-06 m"),
        (lambda d: d["map"].update(circles=[[0, 0, 1e-300]]), "map.circles: .* at least 1e-06"),
    ],
)
def test_extreme_map_geometry_is_a_format_error(edit, message):
    data = json.loads((DATA / "single_integrator-conveyor.json").read_text(encoding="utf-8"))
    edit(data)
    with pytest.raises(PlanFormatError, match=message.replace("+", r"\+")) as e:
        plan_from_dict(data)
    assert "\n" not in str(e.value)
