"""Warm starts of the reverse process (mdoc.planner.warm_start, mdoc.diffusion.WarmStart)."""

from __future__ import annotations

import jax
import numpy as np
import pytest

import dynamics
from mdoc import planner
from mdoc.config import MDOCConfig
from mdoc.errors import InvalidInputError
from mdoc.maps import load_map
from mdoc.problem import Problem

SI = dynamics.get("single_integrator")
ENV = load_map("empty")
CONFIG = MDOCConfig.create(num_samples=16, num_steps=20, horizon=32)
PROBLEMS = [
    Problem.create(SI, ENV, (-0.8, 0.0), (0.8, 0.0)),
    Problem.create(SI, ENV, (0.0, -0.8), (0.1, 0.7)),
]
KEY = jax.random.key(1)
# Detours the cold plans would not take, inside the control box and far from the walls:
# 0.5 m/s towards the goal, 0.2 m/s sideways for 15 steps, then back for 15.
DETOUR = np.zeros((2, CONFIG.horizon - 1, 2), np.float32)
DETOUR[0, :, 0] = DETOUR[1, :, 1] = 0.5
DETOUR[0, :15, 1] = DETOUR[1, :15, 0] = 0.2
DETOUR[0, 15:30, 1] = DETOUR[1, 15:30, 0] = -0.2


def _leaves_equal(a, b) -> None:
    for x, y in zip(jax.tree.leaves(a), jax.tree.leaves(b), strict=True):
        np.testing.assert_array_equal(np.asarray(x), np.asarray(y))


@pytest.fixture(scope="module")
def cold():
    return planner.plan(SI, ENV, PROBLEMS, CONFIG, key=KEY, return_candidates=True)


def test_problems_without_initial_controls_plan_bit_identically(cold):
    warm = planner.warm_start(DETOUR, 5, [False, False])
    off = planner.plan(SI, ENV, PROBLEMS, CONFIG, key=KEY, return_candidates=True, warm=warm)
    _leaves_equal(cold, off)
    # one warm problem in the batch leaves the other's plan as it was
    mixed = planner.plan(
        SI, ENV, PROBLEMS, CONFIG, key=KEY, warm=planner.warm_start(DETOUR, 5, [True, False])
    )
    np.testing.assert_array_equal(np.asarray(mixed.states[1]), np.asarray(cold.states[1]))
    assert not np.array_equal(np.asarray(mixed.states[0]), np.asarray(cold.states[0]))


def test_zero_steps_plan_is_the_rollout_of_the_given_controls(cold):
    config = CONFIG.replace(refine_steps=0)
    warm = planner.warm_start(DETOUR, 0, [True, True])
    out = planner.plan(SI, ENV, PROBLEMS, config, key=KEY, warm=warm)
    # F leaves controls inside the box and away from every barrier unchanged
    np.testing.assert_allclose(np.asarray(out.controls), DETOUR, atol=1e-6)
    dt = dict(SI.params)["dt"]
    expected = PROBLEMS[0].start + np.cumsum(DETOUR[0] * dt, axis=0)
    np.testing.assert_allclose(np.asarray(out.states[0, 1:]), expected, atol=1e-5)
    assert np.abs(np.asarray(cold.controls) - DETOUR).max() > 0.2


def test_a_few_steps_stay_near_the_given_controls_and_repair_them(cold):
    warm = planner.warm_start(DETOUR, 5, [True, True])
    out = planner.plan(SI, ENV, PROBLEMS, CONFIG, key=KEY, warm=warm)
    near = np.abs(np.asarray(out.controls) - DETOUR).mean()
    far = np.abs(np.asarray(cold.controls) - DETOUR).mean()
    assert near < 0.75 * far  # measured 0.14 against 0.26 m/s
    # the detours end about 0.4 m short of the goals; five steps and refinement reach them
    assert np.all(np.asarray(out.feasible))


def test_warm_starts_share_one_program_whatever_their_values():
    warm = planner.warm_start(DETOUR, 5, [True, False])
    planner.plan(SI, ENV, PROBLEMS, CONFIG, key=KEY, warm=warm)
    compiled = planner.compiled_programs()
    for steps, given in ((0, [False, True]), (20, [True, True]), (np.int64(3), [False, False])):
        warm = planner.warm_start(DETOUR * 0.5, steps, np.array(given))
        planner.plan(SI, ENV, PROBLEMS, CONFIG, key=jax.random.key(2), warm=warm)
    assert planner.compiled_programs() == compiled


@pytest.mark.parametrize(
    ("controls", "steps", "given", "match"),
    [
        (DETOUR[0], 5, True, r"\(B, H-1, nu\)"),
        (DETOUR[:, :10], 5, True, r"must be \(2, 31, 2\)"),
        (np.full_like(DETOUR, np.nan), 5, True, "non-finite"),
        (DETOUR, -1, True, "integers >= 0"),
        (DETOUR, 2.5, True, "integers >= 0"),
        (DETOUR, 21, True, "at most num_steps = 20"),
        (DETOUR, 5, 1, "True or False"),
    ],
)
def test_bad_warm_starts_are_one_line_errors(controls, steps, given, match):
    with pytest.raises(InvalidInputError, match=match) as info:
        warm = planner.warm_start(controls, steps, given)
        planner.plan(SI, ENV, PROBLEMS, CONFIG, key=KEY, warm=warm)
    assert "\n" not in str(info.value)


def test_a_warm_start_must_be_made_by_warm_start():
    with pytest.raises(InvalidInputError, match="mdoc.planner.warm_start") as info:
        planner.plan(SI, ENV, PROBLEMS, CONFIG, key=KEY, warm=(DETOUR, 5, True))
    assert "\n" not in str(info.value)
