"""Fingerprints of a fixed set of plans at the default options, to show that a change of the
code leaves the plans bit for bit as they were.

    python tests/golden_plans.py record   # write tests/golden_plans.json
    python tests/golden_plans.py check    # exit 1 naming every plan that differs

Every built-in model plans each map's own start and goal (empty, wall, cup); MDOC-CBS
(N = 4), prioritized planning (N = 4) and PBS (N = 3) solve circle setups on the empty map.
A fingerprint is the SHA-256 of the states, controls and status codes. The figures hold for
one machine and jaxlib version (XLA may round differently elsewhere), so this is a tool for
refactoring, not a test of the suite.
"""

from __future__ import annotations

import hashlib
import json
import sys
import time
from pathlib import Path

from mdoc._xla import apply_compile_cache, apply_cpu_flags

apply_cpu_flags()
apply_compile_cache()  # $MDOC_COMPILE_CACHE, as the CLI: a rerun loads the same programs

import jax  # noqa: E402
import numpy as np  # noqa: E402

import dynamics  # noqa: E402
import mdoc  # noqa: E402
from mdoc.cbs import pbs, prioritized  # noqa: E402

FILE = Path(__file__).with_suffix(".json")
MODELS = ("single_integrator", "double_integrator", "unicycle")
MAPS = ("empty", "wall", "cup")


def _digest(*arrays) -> str:
    h = hashlib.sha256()
    for a in arrays:
        a = np.ascontiguousarray(np.asarray(a))
        h.update(str((a.dtype, a.shape)).encode())
        h.update(a.tobytes())
    return h.hexdigest()[:16]


def fingerprints() -> dict[str, str]:
    out: dict[str, str] = {}
    config = mdoc.MDOCConfig.create()
    for name in MODELS:
        model = dynamics.get(name)
        for map_name in MAPS:
            env = mdoc.load_map(map_name)
            start, goal = (0.0, 0.0), (0.7, 0.0)
            if env.default_start is not None:
                start, goal = env.default_start, env.default_goal
            problem = mdoc.Problem.create(model, env, start, goal)
            t = time.perf_counter()
            result = mdoc.plan(model, env, [problem], config, key=jax.random.key(0))
            out[f"plan/{name}/{map_name}"] = _digest(result.states, result.controls, result.status)
            print(f"plan/{name}/{map_name} {time.perf_counter() - t:.1f} s", flush=True)
    model, env = dynamics.get("single_integrator"), mdoc.load_map("empty")
    options = mdoc.SearchOptions.create(time_limit=600)
    for label, solve, n in (
        ("cbs", mdoc.cbs.solve, 4),
        ("prioritized", prioritized.solve, 4),
        ("pbs", pbs.solve, 3),
    ):
        starts, goals = mdoc.make_setup(env, "circle", n)
        problems = mdoc.cbs.make_problems(model, env, starts, goals)
        t = time.perf_counter()
        found = solve(model, env, problems, config, key=jax.random.key(1), options=options)
        summary = np.array([found.expansions, found.low_level_calls, found.nodes])
        out[f"{label}/{n}"] = _digest(
            found.states, found.controls, found.robot_status, summary, np.array([found.solved])
        )
        print(f"{label}/{n} {found.status} {time.perf_counter() - t:.1f} s", flush=True)
    return out


def main(argv: list[str]) -> int:
    if argv[1:] not in (["record"], ["check"]):
        print("usage: golden_plans.py record|check", file=sys.stderr)
        return 2
    now = fingerprints()
    if argv[1] == "record":
        FILE.write_text(json.dumps(now, indent=1, sort_keys=True) + "\n")
        print(f"wrote {len(now)} fingerprints to {FILE}")
        return 0
    kept = json.loads(FILE.read_text())
    differ = sorted(k for k in kept.keys() | now.keys() if kept.get(k) != now.get(k))
    for k in differ:
        print(f"differs: {k} {kept.get(k)} -> {now.get(k)}")
    print(f"{len(kept) - len(differ)}/{len(kept)} fingerprints identical")
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
