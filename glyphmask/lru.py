"""Caches: the one LRU class every cache of the package and the service uses.

Bounded by bytes (each entry's size estimated once, when it is stored) and/or by
entries, thread-safe, with hit/miss/eviction counters. Every instance registers
itself by name, so the service can report all of them (and their total against
one memory budget) without knowing where they live.
"""

from __future__ import annotations

import sys
import threading
import weakref
from collections import OrderedDict
from collections.abc import Callable, Hashable
from typing import Any, NamedTuple

import numpy as np

__all__ = ["CacheStats", "LRUCache", "all_caches", "estimate_bytes"]

_MISSING: Any = object()  # Any: an entry (a tuple) or this sentinel


class CacheStats(NamedTuple):
    name: str
    hits: int
    misses: int
    evictions: int
    entries: int
    bytes: int
    max_bytes: int | None
    max_entries: int | None


def estimate_bytes(obj: Any, _depth: int = 0) -> int:
    """A cheap upper-ish estimate of the memory an entry holds.

    numpy arrays and bytes count their buffers; objects with ``nbytes`` report
    themselves; containers and dataclass-like objects are summed a few levels
    deep (enough for tuples of arrays and small records). Anything else counts
    ``sys.getsizeof``.
    """
    if isinstance(obj, np.ndarray):
        return int(obj.nbytes) + 112
    if isinstance(obj, (bytes, bytearray, memoryview, str)):
        return len(obj) + 48
    nb = getattr(obj, "nbytes", None)
    if isinstance(nb, int) and not isinstance(nb, bool):
        return nb + 64
    if _depth >= 4:
        return sys.getsizeof(obj)
    if isinstance(obj, (tuple, list, set, frozenset)):
        return 56 + 8 * len(obj) + sum(estimate_bytes(v, _depth + 1) for v in obj)
    if isinstance(obj, dict):
        return 64 + sum(estimate_bytes(k, _depth + 1) + estimate_bytes(v, _depth + 1) for k, v in obj.items())
    slots = getattr(type(obj), "__slots__", None)
    d = getattr(obj, "__dict__", None)
    if d is not None:
        return 64 + sum(estimate_bytes(v, _depth + 1) for v in d.values())
    if slots:
        return 64 + sum(estimate_bytes(getattr(obj, s, None), _depth + 1) for s in slots)
    return sys.getsizeof(obj)


_REGISTRY: weakref.WeakValueDictionary[str, LRUCache] = weakref.WeakValueDictionary()
_REGISTRY_LOCK = threading.Lock()


def all_caches() -> list[LRUCache]:
    """Every live named cache, by name."""
    with _REGISTRY_LOCK:
        return [c for _, c in sorted(_REGISTRY.items())]


class LRUCache:
    """Thread-safe least-recently-used cache bounded by bytes and/or entries.

    >>> c = LRUCache("doc", max_bytes=200, sizeof=len)
    >>> for k, v in (("a", b"x" * 120), ("b", b"y" * 60), ("c", b"z" * 60)):
    ...     _ = c.put(k, v)
    >>> c.get("a") is None, c.get("b") == b"y" * 60, c.stats().bytes
    (True, True, 120)

    ``sizeof`` (default :func:`estimate_bytes`) is called once per stored value.
    An entry larger than ``max_bytes`` is not stored at all (it would evict
    everything and then itself). ``name`` registers the cache for
    :func:`all_caches`; a later cache with the same name replaces it there.
    """

    def __init__(
        self,
        name: str,
        *,
        max_bytes: int | None = None,
        max_entries: int | None = None,
        sizeof: Callable[[Any], int] = estimate_bytes,
    ):
        for field, v in (("max_bytes", max_bytes), ("max_entries", max_entries)):
            if v is not None and (isinstance(v, bool) or not isinstance(v, int) or v < 0):
                raise ValueError(f"{field}: got {v!r}, expected an integer >= 0 or None")
        self.name = name
        self.max_bytes = max_bytes
        self.max_entries = max_entries
        self._sizeof = sizeof
        self._d: OrderedDict[Hashable, tuple[Any, int]] = OrderedDict()
        self._bytes = 0
        self._lock = threading.Lock()
        self.hits = self.misses = self.evictions = 0
        with _REGISTRY_LOCK:
            _REGISTRY[name] = self

    def get(self, key: Hashable, default: Any = None, *, count: bool = True) -> Any:
        """The value for ``key`` (now most recently used), or ``default``; counts a hit or a miss unless
        ``count`` is false (a cache of parts counts them itself, with :meth:`tally`)."""
        with self._lock:
            e = self._d.get(key, _MISSING)
            if e is _MISSING:
                if count:
                    self.misses += 1
                return default
            self._d.move_to_end(key)
            if count:
                self.hits += 1
            return e[0]

    def tally(self, hits: int = 0, misses: int = 0) -> None:
        """Count hits and misses of the parts of entries (the glyph cache: glyphs of a strike)."""
        with self._lock:
            self.hits += int(hits)
            self.misses += int(misses)

    def values(self) -> list:
        """The values held, least recently used first (a snapshot)."""
        with self._lock:
            return [v for v, _ in self._d.values()]

    def peek(self, key: Hashable, default: Any = None) -> Any:
        """Like :meth:`get` but counts nothing and leaves the order alone."""
        with self._lock:
            e = self._d.get(key, _MISSING)
            return default if e is _MISSING else e[0]

    def put(self, key: Hashable, value: Any) -> bool:
        """Store ``value``; evict least recently used entries past the bounds. False if too big to keep."""
        n = int(self._sizeof(value))
        with self._lock:
            old = self._d.pop(key, None)
            if old is not None:
                self._bytes -= old[1]
            if self.max_bytes is not None and n > self.max_bytes:
                return False
            self._d[key] = (value, n)
            self._bytes += n
            while self._d and (
                (self.max_bytes is not None and self._bytes > self.max_bytes)
                or (self.max_entries is not None and len(self._d) > self.max_entries)
            ):
                _, (_, m) = self._d.popitem(last=False)
                self._bytes -= m
                self.evictions += 1
            return key in self._d

    def resize(self, *, max_bytes: int | None = None, max_entries: int | None = None) -> None:
        """Change the bounds (evicting at once where the cache is now over them)."""
        with self._lock:
            self.max_bytes, self.max_entries = max_bytes, max_entries
            while self._d and (
                (max_bytes is not None and self._bytes > max_bytes)
                or (max_entries is not None and len(self._d) > max_entries)
            ):
                _, (_, m) = self._d.popitem(last=False)
                self._bytes -= m
                self.evictions += 1

    def clear(self) -> None:
        with self._lock:
            self._d.clear()
            self._bytes = 0

    def __len__(self) -> int:
        return len(self._d)

    def __contains__(self, key: Hashable) -> bool:
        return key in self._d

    @property
    def bytes(self) -> int:
        return self._bytes

    def stats(self) -> CacheStats:
        with self._lock:
            return CacheStats(
                self.name,
                self.hits,
                self.misses,
                self.evictions,
                len(self._d),
                self._bytes,
                self.max_bytes,
                self.max_entries,
            )
