"""``python -m verify PLAN``: check a plan file and print the verdict.

Exit status: 0 PASS, 1 FAIL, 2 bad input (a one-line error on stderr). A plan
whose instance differs from ``--against``'s is a FAIL (check ``instance.match``);
an unreadable ``--against`` is bad input.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from typing import Any

from verify.errors import VerifyError

__all__ = ["build_parser", "main"]


def build_parser(prog: str = "python -m verify") -> argparse.ArgumentParser:
    """The argument parser (``mdoc verify`` may reuse it)."""
    parser = argparse.ArgumentParser(
        prog=prog, description="Check a plan file independently of the planner."
    )
    parser.add_argument("plan", metavar="PLAN", help="plan file (JSON, docs/plan-format.md)")
    parser.add_argument(
        "--against",
        metavar="REFERENCE",
        help="FAIL unless the plan solves this instance (same map, robots, radii, starts,"
        " goals, tolerances and model): a plan file here; mdoc verify also takes a scenario,"
        " a dynobench instance or a map. Without it the instance in PLAN is trusted",
    )
    parser.add_argument("--json", action="store_true", help="print the verdict as JSON")
    parser.add_argument("--mjx", action="store_true", help="also replay with MJX (GPU fast path)")
    parser.add_argument("--no-dynamic", action="store_true", help="skip the MuJoCo dynamic replay")
    parser.add_argument(
        "--substeps",
        type=int,
        default=8,
        help="kinematic replay samples per plan step (default 8)",
    )
    parser.add_argument(
        "--plugin",
        metavar="FILE",
        action="append",
        default=[],
        help="Python file registering the plan's dynamics model, if not built in (repeatable)",
    )
    return parser


def _load_plugins(paths: Sequence[str]) -> None:
    """Register the models of plugin files; a failure is a one-line :class:`VerifyError`."""
    if not paths:
        return
    import dynamics

    for path in paths:
        try:
            dynamics.load_plugin(path)
        except dynamics.DynamicsError as e:
            raise VerifyError(str(e)) from None


def _plan_file_instance(args: argparse.Namespace):
    """``--against`` of ``python -m verify``: the instance written in a plan file, or None."""
    from verify.instance import reference

    return None if args.against is None else reference(args.against)


def main(
    argv: Sequence[str] | None = None,
    prog: str = "python -m verify",
    *,
    add_arguments: Callable[[argparse.ArgumentParser], None] | None = None,
    load_reference: Callable[[argparse.Namespace], Any] = _plan_file_instance,
) -> int:
    """Run the command line; returns the exit status (0 PASS, 1 FAIL, 2 bad input).

    ``mdoc verify`` adds its own arguments with ``add_arguments`` and reads
    ``--against`` with ``load_reference(args)`` (an :class:`~verify.instance.Instance`,
    or None without ``--against``), whose failures are one-line errors it reports itself.
    """
    parser = build_parser(prog)
    if add_arguments is not None:
        add_arguments(parser)
    args = parser.parse_args(argv)
    if args.substeps < 1:
        sys.stderr.write(f"{prog}: error: --substeps must be at least 1, got {args.substeps}\n")
        return 2
    from verify._verify import verify_plan

    try:
        _load_plugins(args.plugin)
        against = load_reference(args)
        verdict = verify_plan(
            args.plan,
            dynamic=not args.no_dynamic,
            mjx=args.mjx,
            substeps=args.substeps,
            against=against,
        )
    except VerifyError as e:
        sys.stderr.write(f"{prog}: error: {e}\n")
        return 2
    sys.stdout.write((verdict.to_json() if args.json else verdict.table()) + "\n")
    return 0 if verdict.passed else 1
