"""Benchmarks (results and commands: docs/benchmarks.md).

``mdoc bench`` / ``python -m mdoc.bench`` is the paper's multi-robot benchmark
(``sweep``, ``executors``, ``plots``); its CLI pair is :func:`add_arguments` /
:func:`run`. Other benchmarks run as ``python -m mdoc.bench.<name>``.
"""

from mdoc.bench.sweep import PLANNERS, PRESETS, add_arguments, run

__all__ = ["PLANNERS", "PRESETS", "add_arguments", "run"]
