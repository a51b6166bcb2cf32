"""verify: independent safety checks for multi-robot plans.

``import verify`` is cheap: it imports NumPy and the plan-file module only.
JAX, MuJoCo, MJX and python-fcl are imported by the submodules that use them,
the first time a check needs them. ``verify`` never imports ``mdoc``.

Public API::

    verdict = verify.verify_plan(plan_or_path)  # Verdict: .passed, .checks, .table(), .to_json()
    verdict = verify.verify_plan(plan, against=reference)  # + instance.match: the instance meant
    status = verify.main(["plan.json", "--json"])  # command line: 0 PASS, 1 FAIL, 2 bad input
"""

from __future__ import annotations

from verify._verify import verify_plan
from verify.cli import main
from verify.errors import PlanFormatError, VerifyError
from verify.instance import Instance, instance_of
from verify.planfile import Plan, read_plan, write_dynobench_result, write_plan
from verify.verdict import Check, Verdict

__all__ = [
    "Check",
    "Instance",
    "Plan",
    "PlanFormatError",
    "Verdict",
    "VerifyError",
    "instance_of",
    "main",
    "read_plan",
    "verify_plan",
    "write_plan",
    "write_dynobench_result",
]
