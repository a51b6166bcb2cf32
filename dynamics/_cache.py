"""Generated model code of user models: rendered in memory, run from that text, kept on disk.

The code a process runs is always the text :func:`dynamics._translate.module_source`
renders from the model's declaration, which every process holds (registering a
model declares it), so nothing read from disk is ever executed: not by the
planner, not by ``verify``. Rendering costs a fraction of declaring the model
(docs/design.md, "Dynamics models", gives the figures).

The text is also kept in a file, ``<name>-<hash prefix>.py`` in ``$MDOC_CACHE_DIR``
(else ``~/.cache/mdoc/dynamics``), so that tracebacks and JAX's source
locations show real lines and a user can read the translation. The hash covers the
translator version, the metadata and the serialised CasADi graphs. A file whose
bytes differ from the rendered text in any way (an edited operator, appended
code, garbage, a truncation, another encoding) is rewritten atomically; an
unwritable directory only leaves the file out.
"""

from __future__ import annotations

import os
import stat
import tempfile
from collections.abc import Callable
from pathlib import Path
from types import ModuleType

from dynamics._meta import ModelMeta

_HASH_CHARS = 20


def cache_dir() -> Path:
    """Where the generated code of user models is kept."""
    env = os.environ.get("MDOC_CACHE_DIR")
    return Path(env) if env else Path.home() / ".cache" / "mdoc" / "dynamics"


def cache_path(meta: ModelMeta) -> Path:
    return cache_dir() / f"{meta.name}-{meta.hash[:_HASH_CHARS]}.py"


def module_from_source(source: str, module_name: str, filename: str) -> ModuleType:
    """Execute generated source as a fresh module (not added to ``sys.modules``)."""
    module = ModuleType(module_name)
    module.__file__ = filename
    exec(compile(source, filename, "exec"), module.__dict__)
    return module


def _holds(path: Path, data: bytes) -> bool:
    """True if ``path`` is a regular file of exactly the bytes ``data`` (never blocks on a FIFO)."""
    try:
        info = path.lstat()
        if not stat.S_ISREG(info.st_mode) or info.st_size != len(data):
            return False
        return path.read_bytes() == data
    except OSError:
        return False


def _store(path: Path, data: bytes) -> bool:
    """Write ``data`` to ``path`` atomically (concurrent readers never see half a file)."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}-", suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as fh:
                fh.write(data)
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
    except OSError:
        return False
    return True


def generated_module(meta: ModelMeta, render: Callable[[], str]) -> ModuleType:
    """The generated module of ``meta``, run from ``render()``; the file on disk is kept equal."""
    source = render()
    path = cache_path(meta)
    data = source.encode("utf-8")
    kept = _holds(path, data) or _store(path, data)
    filename = str(path) if kept else f"<generated {meta.name}>"
    return module_from_source(
        source, f"dynamics._cached.{meta.name}_{meta.hash[:_HASH_CHARS]}", filename
    )
