"""Plan file: round trips, validation errors, malformed files, dynobench YAML export."""

from __future__ import annotations

import json
import re
import subprocess
import sys

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from verify.errors import PlanFormatError
from verify.planfile import (
    Plan,
    dynobench_result,
    plan_from_dict,
    plan_to_dict,
    read_plan,
    write_dynobench_result,
    write_plan,
)


def _plan(n=2, h=4, nx=2, nu=2, seed=0, **kw) -> Plan:
    rng = np.random.default_rng(seed)
    x = rng.uniform(-0.5, 0.5, (n, h, nx))
    args = dict(
        states=x,
        controls=rng.uniform(-1, 1, (n, h - 1, nu)),
        starts=x[:, 0],
        goals=x[:, -1],
        dt=0.1,
        dynamics="single_integrator",
        bounds=[-1, 1, -1, 1],
        boxes=[[0.0, 0.5, 0.2, 0.1]],
        circles=[[0.3, -0.3, 0.07]],
        map_name="tiny",
        planner={"name": "test", "status": "ok", "expansions": 3, "wall_time_s": 0.25},
    )
    args.update(kw)
    return Plan.create(**args)


def _same(a: Plan, b: Plan) -> None:
    for f in ("states", "controls", "starts", "goals", "radii", "bounds", "boxes", "circles"):
        np.testing.assert_array_equal(getattr(a, f), getattr(b, f), err_msg=f)
    for f in ("dt", "dynamics", "dynamics_params", "map_name", "goal_tolerance", "created"):
        assert getattr(a, f) == getattr(b, f), f
    assert plan_to_dict(a)["planner"] == plan_to_dict(b)["planner"]


finite = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False)
size = st.floats(1e-3, 10.0)


@settings(max_examples=40, deadline=None)
@given(
    n=st.integers(1, 3),
    h=st.integers(2, 5),
    nx=st.integers(1, 5),
    nu=st.integers(1, 3),
    data=st.data(),
)
def test_round_trip_is_exact(tmp_path_factory, n, h, nx, nu, data):
    arr = lambda shape: np.array(
        data.draw(st.lists(finite, min_size=int(np.prod(shape)), max_size=int(np.prod(shape))))
    ).reshape(shape)
    radii = data.draw(
        st.one_of(st.just(0.05), st.lists(st.floats(1e-3, 1.0), min_size=n, max_size=n))
    )
    goal_dim = data.draw(st.sampled_from(sorted({2, nx})))
    plan = Plan.create(
        states=arr((n, h, nx)),
        controls=arr((n, h - 1, nu)),
        starts=arr((n, nx)),
        goals=arr((n, goal_dim)),
        dt=data.draw(st.floats(1e-4, 10.0)),
        dynamics=data.draw(st.sampled_from(["single_integrator", "unicycle", "my model"])),
        dynamics_params=data.draw(
            st.dictionaries(st.text("abcxyz_", min_size=1), finite, max_size=3)
        ),
        bounds=[-1.0, 2.0, -3.0, 0.5],
        boxes=data.draw(st.lists(st.tuples(finite, finite, size, size), max_size=2)),
        circles=[[0.1, 0.2, 0.3]],
        robot_radius=radii,
        goal_tolerance=data.draw(st.one_of(st.none(), st.floats(1e-3, 1.0))),
        planner=data.draw(
            st.dictionaries(st.text(min_size=1), st.one_of(finite, st.text(), st.integers()))
        ),
        created=data.draw(st.one_of(st.none(), st.just("2026-01-01T00:00:00Z"))),
    )
    path = tmp_path_factory.mktemp("rt") / "plan.json"
    _same(plan, read_plan(write_plan(plan, path)))
    assert json.loads(path.read_text())["format"] == "mdoc-plan"


def test_per_robot_radius_and_model_object(tmp_path):
    class FakeModel:
        name = "double_integrator"
        params = (("dt", 0.1), ("mass", 2.0))

    plan = _plan(robot_radius=[0.05, 0.08], dynamics=FakeModel())
    assert plan.dynamics == "double_integrator"
    assert plan.dynamics_params == (("mass", 2.0),)
    assert plan.model_params() == {"mass": 2.0, "dt": 0.1}
    d = plan_to_dict(plan)
    assert [r["radius"] for r in d["robots"]] == [0.05, 0.08]
    back = read_plan(write_plan(plan, tmp_path / "p.json"))
    np.testing.assert_array_equal(back.radii, [0.05, 0.08])
    np.testing.assert_array_equal(back.goal_tolerances, [0.05, 0.08])


def test_model_dt_must_match():
    class FakeModel:
        name = "double_integrator"
        params = (("dt", 0.05),)

    with pytest.raises(PlanFormatError, match="dt"):
        _plan(dynamics=FakeModel())


def test_arrays_are_read_only():
    plan = _plan()
    with pytest.raises(ValueError):
        plan.states[0, 0, 0] = 1.0


@pytest.mark.parametrize(
    "change, message",
    [
        (dict(states=np.zeros((2, 1, 2))), "H >= 2"),
        (dict(controls=np.zeros((2, 4, 2))), "controls: expected shape"),
        (dict(starts=np.zeros((2, 3))), "starts: expected shape"),
        (dict(goals=np.zeros((2, 3))), "goals: expected shape"),
        (dict(dt=0.0), "dt: must be a positive"),
        (dict(robot_radius=-0.1), "robot_radius"),
        (dict(robot_radius=[0.1]), "robot_radius: expected 2 radii"),
        (dict(bounds=[1, -1, -1, 1]), "xmin < xmax"),
        (dict(boxes=[[0, 0, 0, 1]]), "side lengths"),
        (dict(circles=[[0, 0, 0]]), "radii must be positive"),
        (dict(goal_tolerance=0), "goal_tolerance"),
        (dict(planner={"cost": float("inf")}), "planner"),
        (dict(dynamics=""), "non-empty"),
    ],
)
def test_create_rejects(change, message):
    with pytest.raises(PlanFormatError, match=message) as e:
        _plan().replace(**change)
    assert "\n" not in str(e.value)


def test_non_finite_states_rejected():
    x = _plan().states.copy()
    x[1, 2, 0] = np.nan
    with pytest.raises(PlanFormatError, match="states: contains non-finite"):
        _plan().replace(states=x)


def _write(tmp_path, text):
    p = tmp_path / "bad.json"
    p.write_text(text)
    return p


@pytest.mark.parametrize(
    "edit, message",
    [
        (lambda d: d.pop("robots"), "missing key 'robots'"),
        (lambda d: d["robots"][1].pop("controls"), r"missing key 'robots\[1\].controls'"),
        (lambda d: d["map"].pop("bounds"), "missing key 'map.bounds'"),
        (lambda d: d["dynamics"].pop("name"), "missing key 'dynamics.name'"),
        (lambda d: d.update(version=2), "unsupported plan version 2"),
        (lambda d: d.update(format="other"), "not an mdoc plan"),
        (lambda d: d["robots"][0]["states"].pop(), r"robots\[\*\].states: robots differ"),
        (lambda d: d["robots"][0]["states"][0].append(1.0), r"robots\[0\].states: expected a rect"),
        (lambda d: d["robots"][0].update(start="x"), r"robots\[0\].start"),
        (lambda d: d.update(robots=[]), "robots: expected a non-empty list"),
        (lambda d: d["robots"][1].update(radius=-0.1), r"robots\[1\].radius: must be a positive"),
    ],
)
def test_malformed_file_one_line_error(tmp_path, edit, message):
    d = plan_to_dict(_plan())
    edit(d)
    path = _write(tmp_path, json.dumps(d))
    with pytest.raises(PlanFormatError, match=message) as e:
        read_plan(path)
    assert str(e.value).startswith(str(path))
    assert "\n" not in str(e.value)


def test_bad_json_and_missing_file(tmp_path):
    with pytest.raises(PlanFormatError, match=r"not valid JSON \(line 1, column"):
        read_plan(_write(tmp_path, '{"format": '))
    with pytest.raises(PlanFormatError, match="no such file"):
        read_plan(tmp_path / "nope.json")


def test_dynobench_result_yaml(tmp_path):
    plan = _plan(n=3, h=6, nx=4, nu=2)
    path = write_dynobench_result(plan, tmp_path / "result.yaml")
    loaded = yaml.safe_load(path.read_text())
    assert loaded == dynobench_result(plan)
    assert len(loaded["result"]) == 3
    for i, entry in enumerate(loaded["result"]):
        assert len(entry["states"]) == len(entry["actions"]) + 1
        np.testing.assert_array_equal(entry["states"], plan.states[i])
        np.testing.assert_array_equal(entry["actions"], plan.controls[i])


def test_planfile_imports_no_heavy_modules():
    code = (
        "import sys, verify, verify.planfile\n"
        "heavy = ('mujoco', 'fcl', 'jax', 'yaml', 'mdoc', 'dynamics')\n"
        "bad = [m for m in heavy if m in sys.modules]\n"
        "assert not bad, bad\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_unknown_keys_are_refused(tmp_path):
    data = plan_to_dict(_plan())
    data["goal_tolerence"] = 0.1  # misspelt: must not silently mean "no tolerance"
    path = tmp_path / "typo.json"
    path.write_text(json.dumps(data), encoding="utf-8")
    with pytest.raises(PlanFormatError, match="unknown key.*'goal_tolerence'"):
        read_plan(path)
    data = plan_to_dict(_plan())
    data["robots"][1]["control"] = data["robots"][1].pop("controls")
    with pytest.raises(PlanFormatError, match=r"robots\[1\]: unknown key.*'control'"):
        plan_from_dict(data)


@pytest.mark.parametrize(
    "edit, where, key, hint",
    [
        (lambda d: d.update(robot_radus=0.1), "plan", "robot_radus", "robot_radius"),
        (lambda d: d["map"].update(obstacles=[]), "map", "obstacles", None),
        (lambda d: d["map"].update(box=[[0, 0, 1, 1]]), "map", "box", "boxes"),
        (lambda d: d["dynamics"].update(parms={}), "dynamics", "parms", "params"),
        (lambda d: d["robots"][1].update(goals=[0, 0]), r"robots\[1\]", "goals", "goal"),
        (lambda d: d["robots"][0].update(radious=0.1), r"robots\[0\]", "radious", "radius"),
    ],
)
def test_unknown_keys_at_every_level_suggest_the_known_key(tmp_path, edit, where, key, hint):
    d = plan_to_dict(_plan())
    edit(d)
    path = _write(tmp_path, json.dumps(d))
    with pytest.raises(PlanFormatError) as e:
        read_plan(path)
    message = str(e.value)
    assert re.search(f"{where}: unknown key\\(s\\) '{key}'", message), message
    assert (f"(did you mean '{hint}'?)" in message) if hint else ("did you mean" not in message)
    assert "known: " in message and "\n" not in message


def test_planner_statistics_stay_free_form():
    d = plan_to_dict(_plan())
    d["planner"] = {"anything": {"nested": [1, "two", None]}, "raidus": 3}
    assert plan_from_dict(d).planner["raidus"] == 3


@pytest.mark.parametrize("version", [True, 1.0, "1", [1], None, 1.5])
def test_version_must_be_the_integer_1(tmp_path, version):
    d = plan_to_dict(_plan())
    d["version"] = version
    path = _write(tmp_path, json.dumps(d))
    with pytest.raises(PlanFormatError, match="version: expected the integer 1, got ") as e:
        read_plan(path)
    assert str(e.value).endswith(json.dumps(version))
    d["version"] = 1
    assert plan_from_dict(d).num_robots == 2
