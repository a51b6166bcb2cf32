"""Regenerate the shipped JAX code of the built-in models.

``python -m dynamics.generate`` writes ``dynamics/generated/<name>.py`` for
every built-in; ``--check`` only compares and exits 1 if any file differs.
Needs CasADi.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

GENERATED_DIR = Path(__file__).resolve().parent / "generated"


def render(name: str) -> str:
    """Generated module source of the built-in model ``name``."""
    from dynamics._declare import declare
    from dynamics._translate import module_source
    from dynamics.builtin import BUILTINS

    decl = declare(BUILTINS[name]())
    return module_source(decl.meta, decl.functions)


def main(argv: list[str] | None = None) -> int:
    from dynamics.builtin import BUILTINS

    parser = argparse.ArgumentParser(prog="python -m dynamics.generate", description=__doc__)
    parser.add_argument("--out", type=Path, default=GENERATED_DIR, help="output directory")
    parser.add_argument("--check", action="store_true", help="compare only; exit 1 on change")
    args = parser.parse_args(argv)
    stale = []
    for name in BUILTINS:
        path = args.out / f"{name}.py"
        source = render(name)
        if args.check:
            if not path.is_file() or path.read_text(encoding="utf-8") != source:
                stale.append(name)
        else:
            args.out.mkdir(parents=True, exist_ok=True)
            path.write_text(source, encoding="utf-8")
            sys.stdout.write(f"wrote {path}\n")
    if stale:
        sys.stdout.write(f"out of date: {', '.join(stale)}\n")
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
