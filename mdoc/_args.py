"""Command-line argument types shared by ``mdoc`` subcommands."""

from __future__ import annotations

import argparse


def key_value(text: str) -> tuple[str, float | int | str]:
    """``k=v`` from the command line; v becomes an int, a float or stays a word."""
    key, sep, raw = text.partition("=")
    if not sep or not key:
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE, got {text!r}")
    for kind in (int, float):
        try:
            return key, kind(raw)
        except ValueError:
            continue
    return key, raw
