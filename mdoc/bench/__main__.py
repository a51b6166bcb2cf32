"""``python -m mdoc.bench``: the ``mdoc bench`` command without the ``mdoc`` front end."""

import argparse
import sys

from dynamics.errors import DynamicsError
from mdoc._signals import exit_status, stop_on_signals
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
    with stop_on_signals():
        try:
            return run(args)
        except (MdocError, DynamicsError) as exc:
            sys.stderr.write(f"mdoc bench: error: {exc}\n")
            return 2
        except KeyboardInterrupt as exc:  # Ctrl-C, SIGTERM: the workers are gone
            status, what = exit_status(exc)
            sys.stderr.write(f"mdoc bench: {what}\n")
            return status


if __name__ == "__main__":
    raise SystemExit(main())
