"""Print the counts of the mutation fuzz of ``verify`` as a Markdown table.

Runs every fuzz family of ``test_fuzz.py`` with the examples CI runs (derandomized:
the same mutants on every run) and prints one row per family: mutants, caught,
missed, crashed. docs/benchmarks.md ("Reliability") quotes its output. Run from the
repository root::

    python tests/verify/fuzz_report.py

A family of mutants is a function of ``test_fuzz.py`` returning its counts; add
one to :data:`FAMILIES` (with its row) to report it here.
"""

from __future__ import annotations

import platform
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

import test_fuzz  # noqa: E402 - the fuzz families live beside their tests


def _plan_files(stats):
    judged = stats["teleports caught"] + stats["teleports missed"]
    yield (
        "teleport > 1 mm planted after up to 3 hostile values (readable plans)",
        judged,
        stats["teleports caught"],
        stats["teleports missed"],
        "-",
    )
    yield (
        "hostile values in any key or number: refused (one line) / FAIL / PASS",
        stats["examples"],
        f"{stats['format errors']} / {stats['fail']} / {stats['pass']}",
        "-",
        stats["crashed"],
    )
    yield ("unmutated plans (must PASS)", stats["unmutated"], "-", stats["false FAIL"], "-")


def _heading(stats):
    caught = stats["caught at registration"] + stats["caught by model.residual"]
    yield (
        "heading_index on a position coordinate, 2 pi k m jump planted",
        sum(stats[k] for k in ("caught at registration", "caught by model.residual", "missed"))
        + stats["crashed"],
        caught,
        stats["missed"],
        stats["crashed"],
    )


def _instance(stats):
    caught = stats["caught"] + stats["caught (refused)"]
    yield (
        "instance edited, checked --against the original (radius, obstacle, bounds,"
        " goal_tolerance, goal, start, dt, model)",
        caught + stats["missed"] + stats["crashed"],
        f"{caught} ({stats['caught (refused)']} refused)",
        stats["missed"],
        stats["crashed"],
    )


def _text(stats):
    within = sum(v for k, v in stats.items() if k.startswith("nest within"))
    yield (
        "a key written twice in any mapping; any value nested 1 to 100,000 levels"
        f" deep (past 64: refused; {within} within the limit not counted)",
        stats["caught"] + stats["missed"] + stats["crashed"],
        f"{stats['caught']} ({stats['duplicate refused']} duplicates)",
        stats["missed"],
        stats["crashed"],
    )


def _cuts(stats):
    yield (
        "inter-sample cut > 1 mm at dt 0.5 or 1 s (a parabola or an arc past a circle or"
        " a robot; the chord clear)",
        stats["cuts"],
        stats["caught"],
        stats["missed"],
        stats["crashed"],
    )
    yield (
        "the same plans clear by > 1 mm (must PASS)",
        stats["clear"],
        "-",
        stats["false FAIL"],
        "-",
    )


FAMILIES = (
    (test_fuzz.fuzz_plan_files, _plan_files),
    (test_fuzz.fuzz_text, _text),
    (test_fuzz.fuzz_heading, _heading),
    (test_fuzz.fuzz_instance, _instance),
    (test_fuzz.fuzz_inter_sample_cuts, _cuts),
)
"""(run the family -> its counts, the table rows of those counts)."""


def main() -> None:
    rows, t0 = [], time.perf_counter()
    for run, describe in FAMILIES:
        rows.extend(describe(run()))
    lines = ["| mutants | count | caught | missed | crashed |", "|---|---|---|---|---|"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    machine = (
        f"{platform.machine()}, {platform.python_implementation()} {platform.python_version()}"
    )
    lines.append(f"\n{time.perf_counter() - t0:.0f} s on {machine}")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
