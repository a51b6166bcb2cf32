"""Property test: ``read_plan`` + ``verify_plan`` over mutated valid plans.

Each example takes a planner-made plan file's content, drops random keys,
replaces random values (of any key, or any number inside the arrays) by hostile
ones -- huge, tiny, NaN, infinities, wrong types, nested lists -- and may plant a
teleport larger than 1 mm of any robot at any step. Asserted for every example:

* the only exception is the documented ``VerifyError`` (one line);
* a planted teleport is never a PASS, and ``model.residual`` names it;
* an unmutated plan passes (so the property is not met by failing everything).

Every example runs the model checks; every ``FCL_EVERY``-th also runs FCL and the
MuJoCo kinematic replay, every ``DYNAMIC_EVERY``-th the dynamic replay too (the
slow check), so a few thousand examples fit in well under a minute of CI. The
profile is derandomized, so CI replays the same examples on every run.
"""

from __future__ import annotations

import json
import math
import time
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import verify
from verify.errors import VerifyError
from verify.planfile import plan_from_dict

DATA = Path(__file__).parent / "data" / "valid"
BASES = ("single_integrator-conveyor", "double_integrator-narrow", "unicycle-conveyor")
EXAMPLES = 2500
FCL_EVERY = 10
DYNAMIC_EVERY = 250
TELEPORT_MIN = 1e-3  # m: a planted teleport is larger than this

# Finite numbers keep the file readable, so their examples reach the checks.
HOSTILE_NUMBERS = (1e200, -1e200, 1e30, 1e8, -1e8, 1e-300, 5e-324, 0.0, -0.0, -1, 2**63)
HOSTILE_OTHER = (
    10**400,
    math.nan,
    math.inf,
    -math.inf,
    True,
    False,
    None,
    "",
    "1",
    "NaN",
    [],
    [1.0],
    [[1.0, 2.0], [3.0]],
    [None, 0.5],
    {},
    {"x": 1.0},
)
hostile = st.one_of(
    st.sampled_from(HOSTILE_NUMBERS),
    st.sampled_from(HOSTILE_NUMBERS),
    st.sampled_from(HOSTILE_OTHER),
)


def _base(name: str) -> dict:
    data = json.loads((DATA / f"{name}.json").read_text(encoding="utf-8"))
    if name.startswith("unicycle"):  # exercise the goal-state keys too
        final = data["robots"][0]["states"][-1]
        data["robots"][0]["goal_state"] = [final[0], final[1], None]
        data["robots"][0]["goal_state_tolerance"] = [0.05, 0.05, None]
    return data


BASE_DATA = {name: _base(name) for name in BASES}


def _slots(node, keys_only: bool) -> list[tuple]:
    """Every (container, key) below ``node``: dict entries, and list items unless ``keys_only``."""
    out = []
    stack = [node]
    while stack:
        n = stack.pop()
        items = n.items() if isinstance(n, dict) else enumerate(n) if isinstance(n, list) else ()
        for k, v in items:
            if isinstance(n, dict) or not keys_only:
                out.append((n, k))
            if isinstance(v, (dict, list)):
                stack.append(v)
    return out


mutation = st.tuples(
    st.sampled_from(["drop", "replace", "replace", "replace"]),
    st.booleans(),  # target a dict key (True) or any slot, numbers in arrays included
    st.integers(0, 10**6),
    hostile,
)
teleport = st.tuples(
    st.integers(0, 7),  # robot (mod N)
    st.integers(1, 10**4),  # step (mod H - 1, plus 1)
    st.integers(0, 1),  # position component x or y
    st.floats(TELEPORT_MIN * 1.0001, 1.0) | st.sampled_from([TELEPORT_MIN * 1.0001, 0.2]),
    st.booleans(),  # sign
)


def _mutate(data: dict, mutations: list) -> None:
    for kind, keys_only, pick, value in mutations:
        slots = [s for s in _slots(data, keys_only) if kind == "replace" or isinstance(s[0], dict)]
        if not slots:
            continue
        container, key = slots[pick % len(slots)]
        if kind == "drop":
            del container[key]
        else:
            container[key] = json.loads(json.dumps(value))  # a fresh copy


def _plant(data: dict, spec) -> bool:
    """Shift robot i's position component k by d from step h on; False if nothing moved."""
    i, h, k, d, negative = spec
    robots = data.get("robots")
    if not isinstance(robots, list) or not robots or not isinstance(robots[i % len(robots)], dict):
        return False
    states = robots[i % len(robots)].get("states")
    if not isinstance(states, list) or len(states) < 2:
        return False
    moved = False
    for row in states[1 + h % (len(states) - 1) :]:
        if isinstance(row, list) and len(row) > k and type(row[k]) is float:
            before = row[k]
            row[k] = before + (-d if negative else d)
            moved |= abs(row[k] - before) > TELEPORT_MIN
    return moved


def fuzz_plan_files(examples: int = EXAMPLES) -> Counter:
    """Run the plan-file fuzz; the counts by outcome (``python tests/verify/fuzz_report.py``).

    ``crashed``: an exception other than a one-line ``VerifyError``; ``teleports
    missed``: a planted teleport that PASSed or failed without ``model.residual``;
    ``false FAIL``: an unmutated plan that did not PASS. Each ``problem: ...`` key
    is the first such example, shown when the test fails.
    """
    stats: Counter = Counter()

    def problem(kind: str, text: str) -> None:
        stats[kind] += 1
        if not any(k.startswith("problem:") for k in stats):
            stats[f"problem: {kind}: {' '.join(text.split())[:300]}"] = 1

    @settings(
        max_examples=examples,
        derandomize=True,
        database=None,
        deadline=None,
        suppress_health_check=list(HealthCheck),
    )
    @given(
        base=st.sampled_from(BASES),
        mutations=st.lists(mutation, max_size=3),
        planted=st.none() | teleport,
    )
    def one(base, mutations, planted):
        stats["examples"] += 1
        data = json.loads(json.dumps(BASE_DATA[base]))
        _mutate(data, mutations)
        moved = planted is not None and _plant(data, planted)
        stats["teleports"] += moved
        n = stats["examples"]
        options = dict(fcl=n % FCL_EVERY == 0, mujoco=n % FCL_EVERY == 0)
        options["dynamic"] = n % DYNAMIC_EVERY == 0
        stats["full"] += options["fcl"]
        stats["dynamic"] += options["dynamic"]
        try:
            plan = plan_from_dict(json.loads(json.dumps(data)))  # what a file holds
            verdict = verify.verify_plan(plan, **options)
        except VerifyError as e:
            if not str(e) or "\n" in str(e):
                problem("crashed", repr(e))
            stats["format errors"] += 1
            stats["teleports refused"] += moved
            return
        except Exception as e:  # noqa: BLE001 - a crash is what this counts
            problem("crashed", f"{type(e).__name__}: {e}")
            return
        stats["pass" if verdict.passed else "fail"] += 1
        if moved:
            caught = not verdict.passed and not verdict["model.residual"].passed
            if caught:
                stats["teleports caught"] += 1
            else:
                problem("teleports missed", verdict.table())
        if not mutations and planted is None:
            stats["unmutated"] += 1
            if not verdict.passed:
                problem("false FAIL", verdict.table())

    t0, cpu0 = time.perf_counter(), time.process_time()
    one()
    stats["seconds"] = round(time.perf_counter() - t0, 1)
    stats["cpu seconds"] = round(time.process_time() - cpu0, 1)
    return stats


@pytest.mark.slow
def test_fuzz_mutated_plans():
    stats = fuzz_plan_files()
    print(f"\nfuzz: {dict(stats)}")
    assert stats["crashed"] == stats["teleports missed"] == stats["false FAIL"] == 0, dict(stats)
    assert stats["examples"] >= EXAMPLES
    assert stats["teleports caught"] >= EXAMPLES // 10
    assert stats["pass"] and stats["fail"] and stats["format errors"] and stats["unmutated"]
    assert stats["dynamic"] >= 5


# ------------------------------------------------------------ inter-sample cuts at large dt

CUT_EXAMPLES = 160
CUT_DEPTH = 1e-3  # m: a cut (or a miss) is deeper (wider) than this; chords follow to 1e-4 m
R = 0.05  # robot radius [m]


def _true_path(name: str, x0: np.ndarray, u: np.ndarray, dt: float, t: np.ndarray) -> np.ndarray:
    """(T, 2) positions [m] of the closed-form zero-order-hold motion at times ``t`` (T,)."""
    if name == "double_integrator":
        return x0[:2] + np.outer(t, x0[2:]) + 0.5 * np.outer(t**2, u)
    v, w = u
    theta = x0[2] + w * t
    return x0[:2] + (v / w) * np.stack(
        [np.sin(theta) - np.sin(x0[2]), np.cos(x0[2]) - np.cos(theta)], axis=1
    )


def _segment_distance(c: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    ab = b - a
    s = np.clip(np.dot(c - a, ab) / max(np.dot(ab, ab), 1e-300), 0.0, 1.0)
    return float(np.linalg.norm(c - (a + s * ab)))


cut_case = st.tuples(
    st.sampled_from(["double_integrator", "unicycle"]),
    st.sampled_from([0.5, 1.0]),
    st.tuples(*[st.floats(-1.0, 1.0)] * 4),  # DI: v0, a; unicycle: theta, v, omega (scaled)
    st.sampled_from(["circle", "robot"]),
    st.sampled_from([1.0, 1.0, -1.0]),  # side of the chord: the path's bulge (+1), the other
    st.floats(0.0, 1.3),  # gap at the chord's midpoint, a fraction of the path's bow
    st.floats(0.03, 0.2),  # circle radius [m]
)


def _cut_plan(case):
    """A one-step plan of a robot beside a circle or a parked robot; None if it is unusable.

    Returns ``(plan, check name, oracle clearance [m])``: the oracle is the closed-form
    path's distance to the other disk (dense in time), the chord is clear by construction.
    """
    import jax

    import dynamics
    from verify.planfile import Plan

    name, dt, (p, q, r, s), kind, side, fraction, radius = case
    if name == "double_integrator":
        u = np.array([r, s])
        if np.linalg.norm(u) < 0.2:  # hardly bends: at least 0.2 m/s^2
            u = 0.2 * (u / np.linalg.norm(u) if np.linalg.norm(u) > 0 else np.array([1.0, 0.0]))
        # The velocity stays inside its box (|v| <= 1 m/s) over the step.
        x0 = np.array([-0.3, 0.0, *(np.array([p, q]) * np.maximum(0.0, 1.0 - np.abs(u) * dt))])
    else:
        omega = 2.0 * s if abs(s) > 0.2 else 0.4
        x0, u = np.array([-0.3, 0.0, np.pi * p]), np.array([0.3 + 0.7 * abs(q), omega])
    model = dynamics.get(name, dt=dt)
    with jax.enable_x64(True):
        x1 = np.asarray(model.step(x0, u), dtype=np.float64)
    p0, p1 = x0[:2], x1[:2]
    chord = p1 - p0
    if np.linalg.norm(chord) < 1e-3:
        return None
    normal = np.array([-chord[1], chord[0]]) / np.linalg.norm(chord)
    curve = _true_path(name, x0, u, dt, np.linspace(0.0, dt, 20001))
    off = (curve - p0) @ normal
    bulge = 1.0 if off.max() >= -off.min() else -1.0
    bow = float(np.max(np.abs(off)))  # how far the path strays from its chord [m]
    other_r = R if kind == "robot" else radius
    centre = 0.5 * (p0 + p1) + side * bulge * normal * (R + other_r + fraction * bow)
    if _segment_distance(centre, p0, p1) - other_r - R <= 0.0:
        return None
    oracle = float(np.min(np.linalg.norm(curve - centre, axis=1)) - other_r - R)
    states, controls = np.stack([x0, x1])[None], u[None, None]
    goals, starts = [p1], [x0]
    circles = np.zeros((0, 3))
    if kind == "robot":  # parked at the centre for the whole step
        rest = np.zeros(model.nx)
        rest[:2] = centre
        states = np.concatenate([states, np.stack([rest, rest])[None]])
        controls = np.concatenate([controls, np.zeros((1, 1, model.nu))])
        goals, starts = [p1, centre], [x0, rest]
    else:
        circles = np.array([[*centre, radius]])
    plan = Plan.create(
        states=states,
        controls=controls,
        starts=np.array(starts),
        goals=np.array(goals),
        dt=dt,
        dynamics=name,
        bounds=[-3.0, 3.0, -3.0, 3.0],
        circles=circles,
        map_name="cut",
    )
    check = "fcl.continuous_robot" if kind == "robot" else "fcl.continuous_obstacle"
    return plan, check, oracle


def fuzz_inter_sample_cuts(examples: int = CUT_EXAMPLES) -> Counter:
    """Plans whose states and chords are clear but whose motion between them may cut in.

    A robot of the double integrator (a parabola) or the unicycle (an arc) at dt 0.5 or
    1 s passes a circle or a parked robot on either side of its chord. The oracle is the
    closed-form path: a cut deeper than CUT_DEPTH must fail the continuous check of its
    kind (caught; else missed), a miss wider than CUT_DEPTH must pass it (else a false FAIL).
    """
    stats: Counter = Counter()

    @settings(
        max_examples=examples,
        derandomize=True,
        database=None,
        deadline=None,
        suppress_health_check=list(HealthCheck),
    )
    @given(case=cut_case)
    def one(case):
        made = _cut_plan(case)
        if made is None:
            stats["unusable"] += 1
            return
        plan, check, oracle = made
        if abs(oracle) <= CUT_DEPTH:
            stats["grazing"] += 1
            return
        try:
            verdict = verify.verify_plan(plan, mujoco=False)
        except Exception:  # noqa: BLE001 -- counted, then asserted to be none
            stats["crashed"] += 1
            return
        failed = {c.name for c in verdict.checks if not c.passed}
        if oracle < 0:
            stats["cuts"] += 1
            stats["caught" if failed == {check} else "missed"] += 1
        else:
            stats["clear"] += 1
            stats["false FAIL" if failed else "clear PASS"] += 1

    one()
    return stats


@pytest.mark.slow
def test_fuzz_inter_sample_cuts():
    stats = fuzz_inter_sample_cuts()
    print(f"\ninter-sample cuts: {dict(stats)}")
    assert stats["crashed"] == stats["missed"] == stats["false FAIL"] == 0, dict(stats)
    # not vacuous: enough of each kind (the derandomised draw moves with this file's source)
    assert stats["cuts"] >= CUT_EXAMPLES // 8 and stats["clear"] >= CUT_EXAMPLES // 8


def _malformed(tmp_path, edit) -> Path:
    data = json.loads(json.dumps(BASE_DATA["unicycle-conveyor"]))
    edit(data)
    path = tmp_path / "plan.json"
    path.write_text(json.dumps(data), encoding="utf-8")
    return path


@pytest.mark.parametrize(
    "edit",
    [
        lambda d: d.pop("dt"),
        lambda d: d.update(dt="0.1"),
        lambda d: d["robots"][1]["states"][5].append(1.0),
        lambda d: d["robots"][0].update(controls=[[math.nan, 0.0]] * 63),
        lambda d: d["map"].update(bounds=[10**400, 0, 0, 1]),
        lambda d: d["robots"][0]["goal_state"].__setitem__(2, True),
        lambda d: d["robots"][1].update(start=[1.0]),  # found by the fuzz: was a ValueError
    ],
)
def test_command_line_exits_2_on_malformed_files(tmp_path, capsys, edit):
    assert verify.main([str(_malformed(tmp_path, edit))]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err and "error:" in err


def test_mutation_helpers_do_what_they_say():
    data = json.loads(json.dumps(BASE_DATA["single_integrator-conveyor"]))
    assert _plant(data, (1, 9, 0, 0.002, True))
    before = np.array(BASE_DATA["single_integrator-conveyor"]["robots"][1]["states"])
    after = np.array(data["robots"][1]["states"])
    shift = np.where(np.arange(64)[:, None] >= 10, [-0.002, 0.0], 0.0)
    np.testing.assert_allclose(after - before, shift)
    _mutate(data, [("drop", True, 0, None), ("replace", False, 5, 1e200)])
    assert len(_slots(data, True)) < len(_slots(BASE_DATA["single_integrator-conveyor"], True))


# ------------------------------------------- text mutants: duplicate keys, deep nesting
#
# A parsed dict cannot hold two equal keys or come from text nested thousands of levels
# deep, so these mutants edit the file text and go through ``read_plan``. A sentinel
# string stands where the planted text goes; it is swapped in after ``json.dumps``.

TEXT_EXAMPLES = 300
_SLOT = "\x00planted\x00"  # json.dumps writes it as "\u0000planted\u0000"
_SLOT_TEXT = json.dumps(_SLOT)


def _levels(node, level: int = 0) -> list[tuple[dict | list, object, int]]:
    """Every (container, key, container's nesting level, 1 for the file's top object)."""
    out = []
    items = node.items() if isinstance(node, dict) else enumerate(node)
    for k, v in items:
        out.append((node, k, level + 1))
        if isinstance(v, (dict, list)):
            out += _levels(v, level + 1)
    return out


def _depth_of(value) -> int:
    """Nesting depth of a (shallow) parsed value; a scalar is 0."""
    if isinstance(value, dict):
        return 1 + max(map(_depth_of, value.values()), default=0)
    if isinstance(value, list):
        return 1 + max(map(_depth_of, value), default=0)
    return 0


def _duplicated(data: dict, pick: int, value) -> tuple[str, str]:
    """File text with one mapping holding a key twice (the copy's value: ``value`` or
    the original's, when ``value`` is None); returns (text, the key)."""
    slots = [(c, k) for c, k, _ in _levels(data) if isinstance(c, dict)]
    container, key = slots[pick % len(slots)]
    copy = container[key] if value is None else value
    container[_SLOT] = copy  # after the original: the copy would win in json.loads
    return json.dumps(data).replace(_SLOT_TEXT, json.dumps(key)), key


def _nested(data: dict, pick: int, depth: int, as_dicts: bool) -> tuple[str, int]:
    """File text with one value wrapped ``depth`` times in lists (or ``{"x": ...}``);
    returns (text, the file's nesting depth)."""
    slots = _levels(data)
    container, key, level = slots[pick % len(slots)]
    inner = json.dumps(container[key])
    open_, close = ('{"x": ', "}") if as_dicts else ("[", "]")
    deepest = max(_depth_of(data), level + depth + _depth_of(container[key]))
    container[key] = _SLOT
    return json.dumps(data).replace(_SLOT_TEXT, open_ * depth + inner + close * depth), deepest


def fuzz_text(examples: int = TEXT_EXAMPLES) -> Counter:
    """Text mutants of plan files: a key written twice (its own value or a hostile one)
    in any mapping, or any value wrapped 1 to 100,000 levels deep in lists or mappings.

    Caught: the duplicate refused naming its key, a file past 64 levels refused as
    nested too deep (both one line); missed: such a file read; crashed: any other
    exception or a multi-line error. Files within the limit are counted by outcome.
    """
    import tempfile

    stats: Counter = Counter()
    path = Path(tempfile.mkdtemp()) / "plan.json"

    @settings(
        max_examples=examples,
        derandomize=True,
        database=None,
        deadline=None,
        suppress_health_check=list(HealthCheck),
    )
    @given(
        base=st.sampled_from(BASES),
        kind=st.sampled_from(["duplicate", "nest"]),
        pick=st.integers(0, 10**6),
        value=st.none() | hostile,
        depth=st.integers(1, 80) | st.sampled_from([5000, 100_000]),
        as_dicts=st.booleans(),
    )
    def one(base, kind, pick, value, depth, as_dicts):
        data = json.loads(json.dumps(BASE_DATA[base]))
        if kind == "duplicate":
            text, key = _duplicated(data, pick, value)
            expected = f"duplicate key {key!r}"
        else:
            text, deepest = _nested(data, pick, depth, as_dicts)
            expected = "nested more than 64 levels deep" if deepest > 64 else None
        path.write_text(text, encoding="utf-8")
        try:
            verdict = verify.verify_plan(verify.read_plan(path), fcl=False, mujoco=False)
        except VerifyError as e:
            if not str(e) or "\n" in str(e):
                stats["crashed"] += 1
            elif expected is None:
                stats[f"{kind} within the limit, format error"] += 1
            else:
                stats["caught" if expected in str(e) else "missed"] += 1
                stats[f"{kind} {'refused' if expected in str(e) else 'missed'}"] += 1
            return
        except Exception:  # noqa: BLE001 - a crash is what this counts
            stats["crashed"] += 1
            return
        if expected is not None:
            stats["missed"] += 1
            stats[f"{kind} missed"] += 1
        else:
            stats[f"{kind} within the limit, {'pass' if verdict.passed else 'fail'}"] += 1

    one()
    path.unlink(missing_ok=True)
    path.parent.rmdir()
    return stats


@pytest.mark.slow
def test_fuzz_duplicate_keys_and_deep_nesting():
    stats = fuzz_text()
    print(f"\ntext fuzz: {dict(stats)}")
    assert stats["missed"] == stats["crashed"] == 0, dict(stats)
    assert stats["duplicate refused"] >= TEXT_EXAMPLES // 4
    assert stats["nest refused"] >= TEXT_EXAMPLES // 10
    assert sum(v for k, v in stats.items() if k.startswith("nest within")) >= TEXT_EXAMPLES // 10


@pytest.mark.parametrize(
    "plant",
    [
        lambda d: _duplicated(d, 0, None)[0],  # the first key of the top mapping, twice
        lambda d: _duplicated(d, 7, 1e200)[0],
        lambda d: _nested(d, 3, 5000, False)[0],
        lambda d: _nested(d, 11, 65, True)[0],
    ],
)
def test_command_line_exits_2_on_duplicate_keys_and_deep_nesting(tmp_path, capsys, plant):
    path = tmp_path / "plan.json"
    path.write_text(plant(json.loads(json.dumps(BASE_DATA["unicycle-conveyor"]))))
    assert verify.main([str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert "duplicate key" in err or "nested more than 64 levels deep" in err, err


def test_text_mutant_helpers_do_what_they_say():
    data = {"a": {"b": [1.0, [2.0]]}, "c": 3.0}
    text, key = _duplicated(json.loads(json.dumps(data)), 0, None)
    assert key == "a" and text.count('"a"') == 2 and json.loads(text) == data  # last wins
    text, deepest = _nested(json.loads(json.dumps(data)), 0, 3, False)
    assert deepest == 7 and json.loads(text)["a"] == [[[{"b": [1.0, [2.0]]}]]]
    assert _depth_of(json.loads(text)) == deepest


@pytest.mark.parametrize(("depth", "passes"), [(62, True), (63, False)])
def test_a_planner_value_is_read_up_to_64_levels_and_refused_past(tmp_path, depth, passes):
    data = json.loads(json.dumps(BASE_DATA["single_integrator-conveyor"]))
    data["planner"]["note"] = _SLOT  # levels: the file 1, planner 2, note 3 .. depth + 2
    inner = "[" * depth + "1.0" + "]" * depth
    path = tmp_path / "plan.json"
    path.write_text(json.dumps(data).replace(_SLOT_TEXT, inner), encoding="utf-8")
    if passes:
        assert verify.verify_plan(verify.read_plan(path), fcl=False, mujoco=False).passed
    else:
        with pytest.raises(VerifyError, match="nested more than 64 levels deep"):
            verify.read_plan(path)


# ------------------------------------------------- a heading on a position coordinate

HEADING_EXAMPLES = 60


def fuzz_heading(examples: int = HEADING_EXAMPLES) -> Counter:
    """Mutants of the model: ``heading_index`` on a coordinate that ``position`` uses.

    verify compares a heading modulo full turns, so with the heading on ``x`` a plan
    whose ``x`` jumps by a multiple of 2 pi m would pass ``model.residual``. Each
    example declares a built-in with such a heading (or ``True``) and plants that
    jump in its plan. Caught: the declaration is refused (one line) or, were it
    accepted, ``model.residual`` fails; missed: the mutant passes; crashed: any
    other exception.
    """
    import dataclasses

    import dynamics
    from dynamics.builtin import BUILTINS
    from verify.model_check import model_checks

    stats: Counter = Counter()

    @settings(max_examples=examples, derandomize=True, database=None, deadline=None)
    @given(
        base=st.sampled_from(["single_integrator-conveyor", "unicycle-conveyor"]),
        coordinate=st.integers(0, 1),
        as_bool=st.booleans(),
        turns=st.sampled_from([1, -1, 2, -3]),
        robot=st.integers(0, 7),
        step=st.integers(1, 10**4),
    )
    def one(base, coordinate, as_bool, turns, robot, step):
        name = base.split("-")[0]
        heading = True if as_bool and coordinate == 1 else coordinate
        spec = dataclasses.replace(BUILTINS[name](), name=f"{name}_mutant", heading_index=heading)
        data = json.loads(json.dumps(BASE_DATA[base]))
        robots = data["robots"]
        states = robots[robot % len(robots)]["states"]
        for row in states[1 + step % (len(states) - 1) :]:
            row[coordinate] += 2 * math.pi * turns
        try:
            registry = dynamics.Registry(builtins=False, entry_points=False)
            try:
                registry.register(spec)
            except dynamics.InvalidModelError as e:
                assert "\n" not in str(e) and "heading_index" in str(e), str(e)
                stats["caught at registration"] += 1
                return
            model = registry.get(spec.name, dt=data["dt"])
            checks = {c.name: c for c in model_checks(plan_from_dict(data), model)}
        except Exception as e:  # noqa: BLE001 - a crash is what this counts
            stats["crashed"] += 1
            stats[f"crash {type(e).__name__}"] += 1
            return
        stats["missed" if checks["model.residual"].passed else "caught by model.residual"] += 1

    one()
    return stats


@pytest.mark.slow
def test_fuzz_heading_on_a_position_coordinate():
    stats = fuzz_heading()
    print(f"\nheading fuzz: {dict(stats)}")
    assert sum(stats.values()) >= HEADING_EXAMPLES
    assert stats["caught at registration"] == HEADING_EXAMPLES, dict(stats)


# ------------------------------------------------------- an edited instance (--against)

INSTANCE_EXAMPLES = 300
INSTANCE_BASES = ("single_integrator-conveyor", "double_integrator-narrow", "unicycle-conveyor")
MODELS = ("single_integrator", "double_integrator", "unicycle")


def _edit_instance(data: dict, kind: str, robot: int, k: int, size: float) -> None:
    """Change one field of the instance in a plan file's content by a real amount."""
    robots = data["robots"]
    r = robots[robot % len(robots)]
    if kind == "radius":  # shrink or grow every robot by a factor 1 - size or 1 / size
        data["robot_radius"] *= size if k else 1 / size
    elif kind == "obstacle":  # remove one (or, on a map without, add one)
        obstacles = data["map"]["boxes"] or data["map"]["circles"]
        if obstacles:
            obstacles.pop(robot % len(obstacles))
        else:
            data["map"]["circles"] = [[0.0, 0.0, size]]
    elif kind == "bounds":
        data["map"]["bounds"][k % 4] += size
    elif kind == "goal_tolerance":
        data["goal_tolerance"] = 10 * size
    elif kind in ("goal", "start"):
        r[kind][k % 2] += size
    elif kind == "dt":
        data["dt"] *= 1 + size
    else:  # another model
        data["dynamics"]["name"] = next(m for m in MODELS if m != data["dynamics"]["name"])


def fuzz_instance(examples: int = INSTANCE_EXAMPLES) -> Counter:
    """Plan files whose instance was edited, checked against the file before the edit.

    Each example changes one of the radius (x0.1 .. x0.99 or its inverse), an
    obstacle (removed, or one added), the bounds, ``goal_tolerance``, a goal or
    start (by 1e-4 to 0.5 m), ``dt`` or the model. Caught: ``instance.match``
    fails or the plan is refused (one-line ``VerifyError``: another model's
    states); missed: ``instance.match`` passes; crashed: any other exception.
    """
    from verify.instance import instance_of

    stats: Counter = Counter()
    meant = {b: instance_of(plan_from_dict(BASE_DATA[b]), source="the original") for b in BASES}

    @settings(max_examples=examples, derandomize=True, database=None, deadline=None)
    @given(
        base=st.sampled_from(INSTANCE_BASES),
        kind=st.sampled_from(
            ["radius", "obstacle", "bounds", "goal_tolerance", "goal", "start", "dt", "model"]
        ),
        robot=st.integers(0, 7),
        k=st.integers(0, 3),
        size=st.sampled_from([0.1, 0.5, 0.99]) | st.floats(1e-4, 0.5),
        sign=st.booleans(),
    )
    def one(base, kind, robot, k, size, sign):
        data = json.loads(json.dumps(BASE_DATA[base]))
        signed = -size if sign and kind in ("bounds", "goal", "start") else size
        _edit_instance(data, kind, robot, k, signed)
        try:
            plan = plan_from_dict(data)
            verdict = verify.verify_plan(plan, fcl=False, mujoco=False, against=meant[base])
        except VerifyError as e:
            stats["caught (refused)" if "\n" not in str(e) else "crashed"] += 1
            return
        except Exception:  # noqa: BLE001 - a crash is what this counts
            stats["crashed"] += 1
            return
        stats["missed" if verdict["instance.match"].passed else "caught"] += 1

    one()
    for base, ref in meant.items():  # unedited: every check of the instance passes
        check = verify.verify_plan(
            plan_from_dict(BASE_DATA[base]), fcl=False, mujoco=False, against=ref
        )["instance.match"]
        stats["false FAIL"] += not check.passed
    return stats


@pytest.mark.slow
def test_fuzz_an_edited_instance_fails_against_the_original():
    stats = fuzz_instance()
    print(f"\ninstance fuzz: {dict(stats)}")
    assert stats["caught"] + stats["caught (refused)"] == INSTANCE_EXAMPLES, dict(stats)
    assert stats["caught"] > INSTANCE_EXAMPLES // 2 and stats["false FAIL"] == 0
