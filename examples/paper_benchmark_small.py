"""Reproduce a small corner of the paper's Table: MDOC-CBS on EmptyCircle with 3 and 4 robots.

Run: ``python examples/paper_benchmark_small.py`` (about two minutes on 2 CPU
cores). For each team size it plans ``--trials`` seeds with the paper's
settings (M = 64, K = 100, H = 64 on the 2×2 empty map), counts success as
SPEC section 7 defines it (solved, no contact under the continuous check,
every goal within R), and prints success rate, median time, path length P and
smoothness G ×1e4 next to the authors' numbers from
``reference_results.csv`` (their hardware; times are not comparable across
machines). The full benchmark is ``mdoc bench``.
"""

from __future__ import annotations

import argparse
import csv
import statistics
from pathlib import Path

from mdoc.cbs import check_solution
from mdoc.metrics import trajectory_metrics
from mdoc.pictures import plan_positions
from mdoc.scenario import scenario_from_dict, solve_scenario, to_plan

REFERENCE = Path(__file__).resolve().parents[1] / "../shared/reference/reference_results.csv"


def reference_rows(path: Path) -> dict[int, dict[str, str]]:
    """The authors' MDOC-CBS EmptyCircle rows by team size ({} if the file is absent)."""
    if not path.is_file():
        return {}
    with path.open() as f:
        rows = csv.DictReader(f)
        return {
            int(r["robots"]): r
            for r in rows
            if r["instance"] == "EmptyCircle" and r["method"] == "MDOC-CBS"
        }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", type=int, nargs="+", default=[3, 4])
    parser.add_argument("--trials", type=int, default=2)
    parser.add_argument("--samples", type=int, default=64)
    parser.add_argument("--steps", type=int, default=100)
    parser.add_argument("--horizon", type=int, default=64)
    parser.add_argument("--time-limit", type=float, default=60.0)
    parser.add_argument("--reference", type=Path, default=REFERENCE)
    args = parser.parse_args(argv)
    paper = reference_rows(args.reference)

    print(f"{'robots':>6}  {'success':>9}  {'median s':>9}  {'P [m]':>7}  {'G x1e4':>7}   paper")
    for n in args.robots:
        ok, times, lengths, smooth = 0, [], [], []
        for trial in range(args.trials):
            scenario = scenario_from_dict(
                {
                    "map": "empty",
                    "setup": {"type": "circle", "robots": n},
                    "planner": {
                        "num_samples": args.samples,
                        "num_steps": args.steps,
                        "horizon": args.horizon,
                    },
                    "search": {"time_limit": args.time_limit},
                    "seed": trial,
                }
            )
            result = solve_scenario(scenario)
            check = check_solution(scenario.model, scenario.map, result, scenario.goals)
            if check.success:
                ok += 1
                times.append(result.wall_time)
                positions = plan_positions(to_plan(scenario, result))
                metrics = trajectory_metrics(positions, scenario.model.dt)
                lengths.append(metrics["path_length"])
                smooth.append(metrics["smoothness"] * 1e4)
        rate = ok / args.trials
        mean = lambda xs: f"{statistics.mean(xs):.3f}" if xs else "-"
        median = f"{statistics.median(times):.1f}" if times else "-"
        ref = paper.get(n)
        ref_text = (
            f"success {ref['success_rate']}, median {ref['median_time_s']} s,"
            f" P {ref['mean_path_length']}, G {ref['mean_geo_1e4']}"
            if ref
            else "-"
        )
        print(
            f"{n:>6}  {rate:>9.2f}  {median:>9}  {mean(lengths):>7}  {mean(smooth):>7}   {ref_text}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
