"""The entry points' XLA CPU flags: added only when safe, never over the user's own."""

from __future__ import annotations

import importlib.metadata

from mdoc import _xla


def test_flags_are_added_for_a_checked_jaxlib(monkeypatch):
    monkeypatch.delenv("XLA_FLAGS", raising=False)
    monkeypatch.delenv("MDOC_XLA_DEFAULTS", raising=False)
    monkeypatch.setattr(importlib.metadata, "version", lambda name: "0.10.2")
    assert _xla.apply_cpu_flags()
    import os

    assert os.environ["XLA_FLAGS"] == " ".join(_xla.CPU_FLAGS)


def test_user_flags_opt_out_and_unchecked_versions_are_left_alone(monkeypatch):
    import os

    monkeypatch.setenv("XLA_FLAGS", "--xla_dump_to=/tmp/x")
    assert not _xla.apply_cpu_flags()
    assert os.environ["XLA_FLAGS"] == "--xla_dump_to=/tmp/x"
    monkeypatch.delenv("XLA_FLAGS")
    monkeypatch.setenv("MDOC_XLA_DEFAULTS", "0")
    assert not _xla.apply_cpu_flags()
    assert "XLA_FLAGS" not in os.environ
    monkeypatch.delenv("MDOC_XLA_DEFAULTS")
    monkeypatch.setattr(importlib.metadata, "version", lambda name: "0.11.2")
    assert not _xla.apply_cpu_flags()
    assert "XLA_FLAGS" not in os.environ


def test_pin_cores_pins_and_names_bad_cores():
    import os

    import pytest

    from mdoc.errors import InvalidInputError

    before = os.sched_getaffinity(0)
    try:
        _xla.pin_cores([min(before)])
        assert os.sched_getaffinity(0) == {min(before)}
    finally:
        os.sched_setaffinity(0, before)
    with pytest.raises(InvalidInputError, match=r"cannot pin to CPU cores \[4096\]"):
        _xla.pin_cores([4096])
    assert os.sched_getaffinity(0) == before
