"""Test-wide set-up: the XLA CPU flags of the ``mdoc`` entry points.

Set before any test starts JAX's backend, so that the suite compiles the
planner exactly as ``mdoc plan`` / ``mdoc bench`` and their worker processes
do (``mdoc._xla``); the flags also make the suite faster.
"""

from mdoc._xla import apply_cpu_flags

apply_cpu_flags()
