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


@pytest.mark.slow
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
