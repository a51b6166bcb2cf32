"""Plan the same small circle instance with every built-in dynamics model, and verify it.

Run: ``python examples/plan_each_dynamics.py`` (well under two minutes on 2 CPU
cores). The built-in models are the single integrator (velocity control), the
double integrator (acceleration control) and the unicycle (speed and turn
rate); ``--plugin FILE`` adds models registered by a plugin file, e.g.
``examples/custom_bicycle.py``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import dynamics
import verify
from mdoc.metrics import path_length
from mdoc.pictures import plan_positions, save_png
from mdoc.scenario import scenario_from_dict, solve_scenario, to_plan

BUILTIN = ("single_integrator", "double_integrator", "unicycle")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--models", nargs="+", default=list(BUILTIN))
    parser.add_argument("--plugin", action="append", default=[], metavar="FILE")
    parser.add_argument("--robots", type=int, default=3)
    parser.add_argument("--samples", type=int, default=64)
    parser.add_argument("--steps", type=int, default=100)
    parser.add_argument("--horizon", type=int, default=64)
    parser.add_argument("--out", type=Path, default=Path("mdoc_out/dynamics"))
    args = parser.parse_args(argv)
    for path in args.plugin:
        dynamics.load_plugin(path)
    args.out.mkdir(parents=True, exist_ok=True)

    print(f"{'model':<20}{'search':<14}{'mean path [m]':>14}{'time [s]':>10}  verdict")
    for name in args.models:
        scenario = scenario_from_dict(
            {
                "map": "empty",
                "setup": {"type": "circle", "robots": args.robots},
                "dynamics": name,
                "planner": {
                    "num_samples": args.samples,
                    "num_steps": args.steps,
                    "horizon": args.horizon,
                },
            },
            name=name,
        )
        result = solve_scenario(scenario)
        plan = to_plan(scenario, result)
        verify.write_plan(plan, args.out / f"{name}.json")
        save_png(plan, args.out / f"{name}.png")
        verdict = verify.verify_plan(plan)
        length = float(path_length(plan_positions(plan)).mean())
        word = "PASS" if verdict.passed else "FAIL: " + ", ".join(c.name for c in verdict.failures)
        print(f"{name:<20}{result.status:<14}{length:>14.3f}{result.wall_time:>10.1f}  {word}")
    print(f"plans and pictures written to {args.out}/")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
