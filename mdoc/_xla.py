"""XLA settings that the ``mdoc`` entry points apply before JAX starts.

CPU cores. :func:`pin_cores` restricts the process (and the threads JAX
starts later) to a set of cores. MDOC's rollout is a long chain of tiny XLA
kernels that XLA's CPU runtime hands between its threads; on a 2-core machine,
pinning a plan's process to one core makes it faster and steadier, for single
plans and for batches. The entry points pin only when asked (``--cpus``);
benchmark worker processes are pinned one per core.

XLA's newer CPU fusion emitters compile MDOC's rollout (many small
elementwise kernels over a few dozen barriers per step) into slower code, and
slower to compile, than the classic emitters
(``--xla_cpu_use_fusion_emitters=false``). XLA's YNNPACK fusions
(``--xla_cpu_experimental_ynn_fusion_type``, on by default in jaxlib 0.10) turn
the small reductions of the per-step costs and weights into library calls
with a high fixed cost; an empty fusion-type list turns them off. Figures for
all three: docs/benchmarks.md, "XLA and kernel choices".

XLA aborts on flags it does not know, so the flags are only added for jaxlib
versions on which it was checked, never when the user set ``XLA_FLAGS``
themselves, and not when ``MDOC_XLA_DEFAULTS=0``. Library users who want the
same speed set ``XLA_FLAGS`` before importing JAX.
"""

from __future__ import annotations

import importlib.metadata
import os

from mdoc.errors import InvalidInputError

CPU_FLAGS = ("--xla_cpu_use_fusion_emitters=false", "--xla_cpu_experimental_ynn_fusion_type=")
_CHECKED_JAXLIB = ("0.10.",)


def apply_cpu_flags() -> bool:
    """Add :data:`CPU_FLAGS` to ``XLA_FLAGS`` for this process and its children.

    Call before the first JAX computation (flags are read when the backend
    starts). Returns whether the flags were added.
    """
    if os.environ.get("MDOC_XLA_DEFAULTS", "1") == "0" or "XLA_FLAGS" in os.environ:
        return False
    try:
        version = importlib.metadata.version("jaxlib")
    except importlib.metadata.PackageNotFoundError:
        return False
    if not version.startswith(_CHECKED_JAXLIB):
        return False
    os.environ["XLA_FLAGS"] = " ".join(CPU_FLAGS)
    return True


def pin_cores(cores) -> None:
    """Run this process (and the threads it starts later) on ``cores`` only.

    Call before the first JAX computation so that XLA's threads inherit it.
    Raises :class:`~mdoc.errors.InvalidInputError` for cores that do not exist
    here or on systems without CPU affinity.
    """
    cores = set(cores)
    if not hasattr(os, "sched_setaffinity"):
        raise InvalidInputError("pinning to CPU cores is not supported on this system")
    try:
        os.sched_setaffinity(0, cores)
    except (OSError, ValueError) as exc:
        allowed = sorted(os.sched_getaffinity(0))
        raise InvalidInputError(
            f"cannot pin to CPU cores {sorted(cores)} (available: {allowed}): {exc}"
        ) from None
