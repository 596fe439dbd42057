"""The one LRU class: bounds by bytes and entries, counters, registry, thread safety."""

import threading

import numpy as np
import pytest

from glyphmask.lru import LRUCache, all_caches, estimate_bytes


def test_bytes_bound_evicts_oldest():
    c = LRUCache("t-bytes", max_bytes=1000, sizeof=len)
    for k in range(10):
        c.put(k, b"x" * 300)
    assert len(c) == 3 and c.bytes == 900
    assert c.get(0) is None and c.get(9) is not None
    s = c.stats()
    assert (s.hits, s.misses, s.evictions) == (1, 1, 7)


def test_entries_bound_and_recency():
    c = LRUCache("t-entries", max_entries=2)
    c.put("a", 1)
    c.put("b", 2)
    assert c.get("a") == 1  # a is now the most recent
    c.put("c", 3)
    assert "b" not in c and "a" in c and "c" in c


def test_oversized_entry_not_stored_and_replacing_updates_bytes():
    c = LRUCache("t-big", max_bytes=100, sizeof=len)
    assert c.put("k", b"1" * 50)
    assert not c.put("huge", b"2" * 101)
    assert "huge" not in c and c.bytes == 50
    c.put("k", b"3" * 10)
    assert c.bytes == 10 and c.get("k") == b"3" * 10


def test_falsy_values_are_hits():
    c = LRUCache("t-falsy", max_entries=4)
    c.put("zero", 0)
    assert c.get("zero", default="missing") == 0 and c.stats().hits == 1


def test_resize_and_bad_bounds():
    c = LRUCache("t-resize", max_bytes=1000, sizeof=len)
    for k in range(5):
        c.put(k, b"x" * 100)
    c.resize(max_bytes=250)
    assert len(c) == 2 and c.bytes == 200
    with pytest.raises(ValueError, match=r"max_bytes: got -1, expected an integer >= 0 or None"):
        LRUCache("t-bad", max_bytes=-1)


def test_estimate_bytes_counts_arrays():
    a = np.zeros((100, 100), np.uint16)
    assert estimate_bytes(a) >= a.nbytes
    assert estimate_bytes((a, a, "name")) >= 2 * a.nbytes


def test_registry_lists_live_caches():
    c = LRUCache("t-registry", max_entries=1)
    assert c in all_caches()


def test_thread_safety_keeps_byte_count_exact():
    c = LRUCache("t-threads", max_bytes=5000, sizeof=len)

    def work(t):
        for i in range(2000):
            c.put((t, i % 50), b"x" * (1 + (i * 7 + t) % 90))
            c.get((t, (i * 3) % 50))

    ts = [threading.Thread(target=work, args=(t,)) for t in range(4)]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    assert c.bytes == sum(len(c.peek(k)) for k in list(c._d)) <= 5000
