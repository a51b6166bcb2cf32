"""``python -m mdoc.bench``: the ``mdoc bench`` command without the ``mdoc`` front end."""

import argparse
import sys

from dynamics.errors import DynamicsError
from mdoc._xla import apply_compile_cache, apply_cpu_flags, apply_gpu_memory
from mdoc.bench import add_arguments, run
from mdoc.errors import MdocError


def main(argv: list[str] | None = None) -> int:
    apply_cpu_flags()
    apply_compile_cache()
    apply_gpu_memory()
    parser = argparse.ArgumentParser(prog="python -m mdoc.bench", description=__doc__)
    add_arguments(parser)
    args = parser.parse_args(argv)
    try:
        return run(args)
    except (MdocError, DynamicsError) as exc:
        sys.stderr.write(f"mdoc bench: error: {exc}\n")
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
