"""The files every benchmark command writes: one CSV of its rows and its Markdown table."""

from __future__ import annotations

import csv
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path

__all__ = ["write_table"]


def write_table(
    folder: Path, name: str, fields: Sequence[str], rows: Iterable[Mapping], markdown: str
) -> None:
    """Write ``folder/name.csv`` (``fields`` as columns, one line per row) and ``name.md``."""
    folder.mkdir(parents=True, exist_ok=True)
    with open(folder / f"{name}.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(fields))
        writer.writeheader()
        writer.writerows(rows)
    (folder / f"{name}.md").write_text(markdown)
