"""Suite-wide collection order: the empty-cache server test first (tests/test_warmup.py), so that on a fresh
machine its parallel compile of every kernel, on every core, is the suite's compile and the other tests load
the kernels from the cache instead of compiling them one by one.

Whether the suite's cache folder is empty is decided here, as pytest loads this file and before it collects
the test modules: collecting them already compiles a few kernels (module-level renders)."""

from pathlib import Path

import pytest

from glyphmask.warmup import cache_dir

FIRST = ("test_warmup.py::test_first_request_of_each_kind_on_an_empty_cache",)

_SUITE_CACHE = Path(cache_dir()) if cache_dir() else None
_EMPTY_AT_START = _SUITE_CACHE is not None and not (_SUITE_CACHE.is_dir() and any(_SUITE_CACHE.rglob("*.nbi")))


@pytest.fixture(scope="session")
def empty_suite_cache() -> Path | None:
    """The suite's numba cache folder if it was empty when this session started (a fresh machine), else None."""
    return _SUITE_CACHE if _EMPTY_AT_START else None


def pytest_collection_modifyitems(session, config, items):
    first = [item for item in items if item.nodeid.endswith(FIRST)]
    if first:
        items[:] = first + [item for item in items if item not in first]


@pytest.fixture
def four_cores(monkeypatch):
    """glyphmask.parallel as on a 4-core machine (helper tokens for 3) with every batch big enough to split:
    the thread fan-outs run their split paths whatever machine runs the suite."""
    from glyphmask import config, parallel

    monkeypatch.setattr(parallel, "cores", lambda: 4)
    monkeypatch.setattr(parallel, "_spare", 3)
    monkeypatch.setattr(parallel, "_pool", None)  # made again with 3 helpers
    monkeypatch.setattr(config, "PARALLEL_FILL_WORK", 1)
    monkeypatch.setattr(config, "PARALLEL_SCENE_WORK", 1, raising=False)
    return parallel
