"""On-disk cache of generated model code, keyed by the model hash.

The directory is ``$MDOC_CACHE_DIR`` if set, else ``~/.cache/mdoc/dynamics``.
A file is ``<name>-<hash prefix>.py``; the hash covers the translator version,
the metadata and the serialised CasADi graphs, so a changed model or
translator never reuses stale code. An unwritable directory only disables
the cache.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from types import ModuleType

from dynamics._meta import ModelMeta

_HASH_CHARS = 20


def cache_dir() -> Path:
    """Where generated code of user models is kept."""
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


def load_or_generate(meta: ModelMeta, render: Callable[[], str]) -> ModuleType:
    """The generated module of ``meta``: from the cache, else ``render()`` and store it."""
    path = cache_path(meta)
    module_name = f"dynamics._cached.{meta.name}_{meta.hash[:_HASH_CHARS]}"
    try:
        source = path.read_text(encoding="utf-8")
        module = module_from_source(source, module_name, str(path))
        if getattr(module, "HASH", None) == meta.hash:
            return module
    except (OSError, SyntaxError):
        pass  # missing or damaged: regenerate below
    source = render()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}-", suffix=".tmp")
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(source)
        os.replace(tmp, path)  # atomic: concurrent processes never see half a file
    except OSError:
        path = Path(f"<generated {meta.name}>")
    return module_from_source(source, module_name, str(path))
