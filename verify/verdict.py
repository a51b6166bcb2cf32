"""Check results and the PASS/FAIL verdict: plain frozen data, rendered as a table or JSON."""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass, field
from typing import Any

__all__ = ["Check", "Verdict", "fmt_time"]


def fmt_time(t: float, h0: int | None = None, h1: int | None = None) -> str:
    """``"t=1.41 s (between steps 18 and 19)"`` or ``"t=0.90 s (step 18)"``."""
    text = f"t={t:.3f} s"
    if h0 is not None and h1 is not None and h0 != h1:
        return f"{text} (between steps {h0} and {h1})"
    if h0 is not None:
        return f"{text} (step {h0})"
    return text


def _num(v: float | None) -> str:
    if v is None:
        return "-"
    if v == 0:
        return "0"
    return f"{v:.4g}"


@dataclass(frozen=True)
class Check:
    """One check's outcome.

    Attributes:
        name: dotted check name, e.g. ``"fcl.robot_clearance"``.
        passed: whether the check passed.
        value: the measured number (``None`` when nothing was measured, e.g. no pair
            came within the broad-phase margin).
        limit: the threshold the value is compared with.
        unit: unit of ``value`` and ``limit``.
        relation: how value must relate to limit to pass: ``"<="`` or ``">="``.
        reason: why it failed (robots, times, numbers); empty when passed.
        info: optional context, e.g. where the worst value occurred.
    """

    name: str
    passed: bool
    value: float | None
    limit: float | None
    unit: str
    relation: str = "<="
    reason: str = ""
    info: str = ""

    def failed_with(self, note: str) -> Check:
        """A failed copy whose reason ends with ``note`` (why the check cannot pass)."""
        reason = f"{self.reason}; {note}" if self.reason else note
        return dataclasses.replace(self, passed=False, reason=reason)

    def to_dict(self) -> dict[str, Any]:
        def clean(v: float | None) -> float | None:
            return None if v is None or not math.isfinite(v) else float(v)

        return {
            "name": self.name,
            "passed": self.passed,
            "value": clean(self.value),
            "limit": clean(self.limit),
            "unit": self.unit,
            "relation": self.relation,
            "reason": self.reason,
            "info": self.info,
        }


@dataclass(frozen=True)
class Verdict:
    """All checks of one plan. ``passed`` only if every check passed."""

    checks: tuple[Check, ...]
    plan_summary: dict[str, Any] = field(default_factory=dict)
    timings_s: dict[str, float] = field(default_factory=dict)

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)

    @property
    def failures(self) -> tuple[Check, ...]:
        return tuple(c for c in self.checks if not c.passed)

    def __getitem__(self, name: str) -> Check:
        for c in self.checks:
            if c.name == name:
                return c
        raise KeyError(f"no check named {name!r}; checks: {', '.join(self.names())}")

    def names(self) -> tuple[str, ...]:
        return tuple(c.name for c in self.checks)

    def to_dict(self) -> dict[str, Any]:
        return {
            "verdict": "PASS" if self.passed else "FAIL",
            "plan": dict(self.plan_summary),
            "checks": [c.to_dict() for c in self.checks],
            "timings_s": {k: round(v, 6) for k, v in self.timings_s.items()},
        }

    def to_json(self, indent: int | None = 2) -> str:
        return json.dumps(self.to_dict(), indent=indent, allow_nan=False)

    def table(self) -> str:
        """A plain-text table: one row per check, then the verdict line."""
        head = ("check", "result", "value", "limit", "unit", "reason / info")
        rows = [
            (
                c.name,
                "PASS" if c.passed else "FAIL",
                _num(c.value),
                ("" if c.limit is None else f"{c.relation} {_num(c.limit)}"),
                c.unit,
                c.reason or c.info,
            )
            for c in self.checks
        ]
        widths = [max(len(r[k]) for r in (head, *rows)) for k in range(5)]
        lines = []
        for r in (head, *rows):
            cells = [r[k].ljust(widths[k]) for k in range(5)]
            lines.append("  ".join(cells) + "  " + r[5])
            if r is head:
                lines.append("  ".join("-" * w for w in widths) + "  " + "-" * 13)
        n_fail = len(self.failures)
        summary = ", ".join(f"{k}={v}" for k, v in self.plan_summary.items())
        word = "PASS" if self.passed else f"FAIL ({n_fail} of {len(self.checks)} checks failed)"
        lines.append("")
        lines.append(f"verdict: {word}" + (f"   [{summary}]" if summary else ""))
        return "\n".join(line.rstrip() for line in lines)
