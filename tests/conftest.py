"""Suite-wide collection order: the empty-cache server test first (tests/test_warmup.py), so that on a fresh
machine its parallel compile of every kernel, on every core, is the suite's compile and the other tests load
the kernels from the cache instead of compiling them one by one."""

FIRST = ("test_warmup.py::test_first_request_of_each_kind_on_an_empty_cache",)


def pytest_collection_modifyitems(session, config, items):
    first = [item for item in items if item.nodeid.endswith(FIRST)]
    if first:
        items[:] = first + [item for item in items if item not in first]
