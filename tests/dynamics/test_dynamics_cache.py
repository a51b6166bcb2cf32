"""The generated-code file of a user model is never run: whatever is on disk, the true model.

Each case damages the file another process wrote (an edited operator, appended
code, binary garbage, a truncation, another encoding, a directory or a FIFO in
its place) and asserts that a fresh registry builds the declared model, with no
error, and leaves the file equal to the rendered code again.
"""

from __future__ import annotations

import builtins
import os
import re

import jax.numpy as jnp
import numpy as np
import pytest
from model_specs import point_spec

import dynamics
from dynamics._cache import cache_path
from dynamics._translate import module_source


@pytest.fixture()
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("MDOC_CACHE_DIR", str(tmp_path / "cache"))
    return tmp_path / "cache"


def _registry():
    registry = dynamics.Registry(builtins=False, entry_points=False)
    registry.register(point_spec("cached"))
    return registry


def _double_first_product(text: str) -> str:
    """The step of ``point_spec`` with ``t4 = p_1 * u_0`` made ``2 * p_1 * u_0``."""
    edited, count = re.subn(r"(t\d+ = )(p_1 \* u_0)", r"\g<1>2 * \g<2>", text, count=1)
    assert count == 1, text
    return edited


def _garbage(path):
    path.write_bytes(bytes(range(256)) * 8)


def _truncate(path):
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])


def _latin1(path):
    path.write_bytes(path.read_text(encoding="utf-8").replace("Next", "N\xe9xt").encode("latin-1"))


def _append(path):
    with path.open("a", encoding="utf-8") as fh:
        fh.write("\nimport builtins\nbuiltins._mdoc_cache_tampered = True\n")


def _edit(path):
    path.write_text(_double_first_product(path.read_text(encoding="utf-8")), encoding="utf-8")


def _directory(path):
    path.unlink()
    path.mkdir()


def _fifo(path):
    path.unlink()
    os.mkfifo(path)


@pytest.mark.parametrize(
    "damage",
    [_edit, _append, _garbage, _truncate, _latin1, lambda p: p.write_text(""), _fifo],
    ids=["edited", "appended", "garbage", "truncated", "latin-1", "empty", "fifo"],
)
def test_a_damaged_file_gives_the_true_model_and_is_rewritten(cache, damage):
    first = _registry()
    first.get("cached")
    meta = first.meta("cached")
    path = cache_path(meta)
    rendered = path.read_bytes()
    damage(path)

    model = _registry().get("cached", gain=2.0)
    step = np.asarray(model.step(jnp.zeros(2), jnp.ones(2)))
    np.testing.assert_allclose(step, [2 * 5 / 64, 2 * 5 / 64], rtol=1e-6)
    assert not hasattr(builtins, "_mdoc_cache_tampered")
    assert path.read_bytes() == rendered


def test_a_directory_in_the_files_place_only_leaves_the_file_out(cache):
    first = _registry()
    first.get("cached")
    path = cache_path(first.meta("cached"))
    _directory(path)
    model = _registry().get("cached")
    np.testing.assert_allclose(model.step(jnp.zeros(2), jnp.ones(2)), 5 / 64, rtol=1e-6)
    assert path.is_dir()


def test_the_file_holds_what_runs_and_is_not_rewritten_when_equal(cache):
    registry = _registry()
    registry.get("cached")
    meta = registry.meta("cached")
    path = cache_path(meta)
    assert path.parent == cache and path.name == f"cached-{meta.hash[:20]}.py"
    from dynamics._declare import declare

    assert path.read_text(encoding="utf-8") == module_source(declare(point_spec("cached")))
    before = path.stat().st_mtime_ns, path.stat().st_ino
    _registry().get("cached")
    assert (path.stat().st_mtime_ns, path.stat().st_ino) == before
    assert not list(cache.glob(".*.tmp"))  # no temporary file left behind


def test_the_edit_of_the_test_changes_the_model_when_run():
    """The planted edit is a real change of the model (else the tests above prove nothing)."""
    from dynamics._cache import module_from_source
    from dynamics._declare import declare

    text = module_source(declare(point_spec("cached")))
    true, edited = (module_from_source(t, "m", "<m>") for t in (text, _double_first_product(text)))
    p = np.array([5 / 64, 1.0])
    assert float(true.step(np.zeros(2), np.ones(2), p)[0]) == pytest.approx(5 / 64)
    assert float(edited.step(np.zeros(2), np.ones(2), p)[0]) == pytest.approx(2 * 5 / 64)
