"""verify: independent safety checks for multi-robot plans.

``import verify`` is cheap: it imports NumPy and the plan-file module only.
MuJoCo, MJX and python-fcl are imported by the submodules that use them, the
first time a check needs them.
"""

from __future__ import annotations

from verify.errors import PlanFormatError, VerifyError
from verify.planfile import Plan, read_plan, write_dynobench_result, write_plan

__all__ = [
    "Plan",
    "PlanFormatError",
    "VerifyError",
    "read_plan",
    "write_plan",
    "write_dynobench_result",
]
