"""The ``mdoc`` command.

Each subcommand is a pair of functions in :data:`COMMANDS`: one adding its
arguments to an ``argparse`` sub-parser, one running it and returning the exit
status. Bad input (any ``MdocError`` or ``DynamicsError``) prints a one-line
``mdoc: error: ...`` and exits with status 2, as argparse does for bad usage.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence

from dynamics.errors import DynamicsError
from mdoc.errors import MdocError


def _add_dynamics(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--plugin",
        metavar="FILE",
        action="append",
        default=[],
        help="Python file registering extra models (repeatable)",
    )


def _run_dynamics(args: argparse.Namespace) -> int:
    import dynamics

    for path in args.plugin:
        dynamics.load_plugin(path)
    rows = dynamics.describe()
    columns = list(rows[0]) if rows else []
    cells = [[_cell(row[c]) for c in columns] for row in rows]
    widths = [max([len(c)] + [len(r[i]) for r in cells]) for i, c in enumerate(columns)]

    def line(values: Sequence[str]) -> str:
        return "  ".join(v.ljust(w) for v, w in zip(values, widths, strict=True)).rstrip()

    out = [line(columns), line(["-" * w for w in widths])] + [line(r) for r in cells]
    sys.stdout.write("\n".join(out) + "\n")
    return 0


def _cell(value: object) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


COMMANDS: dict[
    str, tuple[str, Callable[[argparse.ArgumentParser], None], Callable[[argparse.Namespace], int]]
] = {
    "dynamics": ("list the registered dynamics models", _add_dynamics, _run_dynamics),
}
"""name -> (help, add_arguments, run) of every subcommand."""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="mdoc", description="Model-Based Diffusion Optimal Control for multi-robot planning."
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name, (help_text, add_arguments, run) in COMMANDS.items():
        command = sub.add_parser(name, help=help_text, description=help_text)
        add_arguments(command)
        command.set_defaults(run=run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``mdoc`` console script; returns the exit status."""
    args = build_parser().parse_args(argv)
    try:
        return args.run(args)
    except (MdocError, DynamicsError) as exc:
        sys.stderr.write(f"mdoc: error: {exc}\n")
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
