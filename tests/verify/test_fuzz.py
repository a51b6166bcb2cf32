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


def test_fuzz_mutated_plans():
    stats: Counter = Counter()

    @settings(
        max_examples=EXAMPLES,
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
            assert str(e) and "\n" not in str(e), repr(e)
            stats["format errors"] += 1
            return
        stats["pass" if verdict.passed else "fail"] += 1
        if moved:
            assert not verdict.passed, verdict.table()
            assert not verdict["model.residual"].passed, verdict.table()
            stats["teleports caught"] += 1
        if not mutations and planted is None:
            assert verdict.passed, verdict.table()

    t0, cpu0 = time.perf_counter(), time.process_time()
    one()
    stats["seconds"] = round(time.perf_counter() - t0, 1)
    stats["cpu seconds"] = round(time.process_time() - cpu0, 1)
    print(f"\nfuzz: {dict(stats)}")
    assert stats["examples"] >= EXAMPLES
    assert stats["teleports caught"] >= EXAMPLES // 10
    assert stats["pass"] and stats["fail"] and stats["format errors"]
    assert stats["dynamic"] >= 5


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


def test_fuzz_duplicate_keys_and_deep_nesting(tmp_path):
    stats: Counter = Counter()
    path = tmp_path / "plan.json"

    @settings(
        max_examples=TEXT_EXAMPLES,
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
            assert str(e) and "\n" not in str(e), repr(e)
            if expected is not None:
                assert expected in str(e), (expected, str(e))
                stats[f"{kind} refused"] += 1
            else:
                stats[f"{kind} within the limit, format error"] += 1
            return
        assert expected is None, f"read despite {expected}: {verdict.table()}"
        stats[f"{kind} within the limit, {'pass' if verdict.passed else 'fail'}"] += 1

    one()
    print(f"\ntext fuzz: {dict(stats)}")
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
