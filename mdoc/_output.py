"""Output files written all at once or not at all.

Every file the ``mdoc`` command or :mod:`mdoc.pictures` writes goes to a
temporary file next to its destination and is renamed into place only when it
is complete, so a failure (bad input, an interrupted run, a full disk) never
leaves a partial file behind. :func:`check_writable` lets the command refuse
an unusable output path *before* it spends minutes planning, without creating
anything.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

from mdoc.errors import InvalidInputError

__all__ = ["atomic_output", "check_writable"]

_UMASK = os.umask(0)
os.umask(_UMASK)


def check_writable(path: str | os.PathLike) -> Path:
    """``path`` if a file can be created there; raises otherwise. Leaves nothing behind.

    Missing parent folders are created to probe them, then removed again
    (:func:`atomic_output` creates them when it writes).

    Raises:
      InvalidInputError: ``path`` is a directory, or its folder cannot be
        created or written to.
    """
    out = Path(path)
    if out.is_dir():
        raise InvalidInputError(f"output path {out} is a directory")
    missing = []  # innermost first
    folder = out.parent
    while not folder.exists() and folder != folder.parent:
        missing.append(folder)
        folder = folder.parent
    try:
        for f in reversed(missing):
            f.mkdir()
        with tempfile.NamedTemporaryFile(dir=out.parent, prefix=".mdoc-probe-"):
            pass
    except OSError as err:
        raise InvalidInputError(f"cannot write {out}: {err.strerror or err}") from None
    finally:
        for f in missing:
            with contextlib.suppress(OSError):
                f.rmdir()
    return out


@contextlib.contextmanager
def atomic_output(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path; on success rename it to ``path``, on error delete it.

    The temporary file has the suffix of ``path`` so that writers choosing a
    format by suffix (matplotlib, Pillow) see the right one.
    """
    out = check_writable(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=out.parent, prefix=f".{out.name}.", suffix=out.suffix)
    os.close(fd)
    try:
        os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600; give the file the usual mode
        yield Path(tmp)
        os.replace(tmp, out)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
