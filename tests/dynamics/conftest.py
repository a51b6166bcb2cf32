"""Shared fixtures of the dynamics tests: a private cache directory."""

import pytest


@pytest.fixture(autouse=True, scope="session")
def _private_cache(tmp_path_factory):
    """Generated code of test models goes to a temporary cache, not ~/.cache."""
    mp = pytest.MonkeyPatch()
    mp.setenv("MDOC_CACHE_DIR", str(tmp_path_factory.mktemp("dynamics-cache")))
    yield
    mp.undo()
