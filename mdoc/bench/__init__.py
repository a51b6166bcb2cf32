"""Benchmarks: ``python -m mdoc.bench.<name>`` (see README, section Benchmarks)."""
