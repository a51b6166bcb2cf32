"""Verify many plan files in one go and print one line per plan.

Run: ``python examples/batch_verify.py PLAN.json ...`` to check existing plans
(e.g. those of ``examples/plan_each_map.py``), or with no files to first make
``--count`` plans of random instances on the random map (different seeds) and
check those. Every plan is read back from disk, so this also exercises the plan
file format; the checker never imports the planner's geometry.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import verify
from mdoc.scenario import scenario_from_dict, solve_scenario, to_plan


def make_plans(args: argparse.Namespace) -> list[Path]:
    """``args.count`` plans of random instances (seeds 0, 1, ...) written to ``args.out``."""
    args.out.mkdir(parents=True, exist_ok=True)
    paths = []
    for seed in range(args.count):
        scenario = scenario_from_dict(
            {
                "map": "random",
                "setup": {"type": "random", "robots": args.robots, "seed": seed},
                "planner": {
                    "num_samples": args.samples,
                    "num_steps": args.steps,
                    "horizon": args.horizon,
                },
                "search": {"time_limit": args.time_limit},
                "seed": seed,
            },
            name=f"random_{seed}",
        )
        path = args.out / f"random_{seed}.json"
        verify.write_plan(to_plan(scenario, solve_scenario(scenario)), path)
        paths.append(path)
    return paths


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("plans", nargs="*", type=Path, help="plan files (default: make some)")
    parser.add_argument("--count", type=int, default=6)
    parser.add_argument("--robots", type=int, default=3)
    parser.add_argument("--samples", type=int, default=64)
    parser.add_argument("--steps", type=int, default=100)
    parser.add_argument("--horizon", type=int, default=64)
    parser.add_argument("--time-limit", type=float, default=30.0)
    parser.add_argument("--out", type=Path, default=Path("mdoc_out/batch"))
    args = parser.parse_args(argv)
    paths = args.plans or make_plans(args)

    passed = 0
    start = time.perf_counter()
    print(f"{'plan':<36} {'planner said':<13} verdict")
    for path in paths:
        plan = verify.read_plan(path)
        verdict = verify.verify_plan(plan)
        passed += verdict.passed
        failed = ", ".join(c.name for c in verdict.failures)
        said = plan.planner.get("status", "-")  # an unsolved search still writes its best plan
        print(f"{str(path):<36} {said:<13} {'PASS' if verdict.passed else 'FAIL'}  {failed}")
    elapsed = time.perf_counter() - start
    print(f"{passed} of {len(paths)} plans pass ({elapsed:.1f} s to verify them all)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
