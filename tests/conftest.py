"""Test-wide set-up: the XLA CPU flags of the ``mdoc`` entry points.

Set before any test starts JAX's backend, so that the suite compiles the
planner exactly as ``mdoc plan`` / ``mdoc bench`` and their worker processes
do (``mdoc._xla``); the flags also make the suite faster.
"""

from mdoc._xla import apply_cpu_flags

apply_cpu_flags()

import os  # noqa: E402

# The suite leaves the user's compilation cache alone (tests that need one pass their own).
os.environ.setdefault("MDOC_COMPILE_CACHE", "none")
