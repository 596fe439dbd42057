"""Side tables per Font object (HarfBuzz handle, ink boxes, atlas slots), found by object identity.

Font hashes its (identity, location) key, a nested tuple: hashing it several
times per text call cost more than the look-ups themselves. A FontTable is a
dict by id(font) whose entries die with their font (a weakref callback), so
an id is never reused for another font's data. Two equal Font objects get
two entries; that only repeats work, never mixes results.
"""

from __future__ import annotations

import threading
import weakref
from collections.abc import Callable
from typing import Any

__all__ = ["FontTable"]


class FontTable:
    """font -> make(font), made once per Font object and dropped when the font is collected."""

    def __init__(self, make: Callable[[Any], Any]):
        self._make = make
        self._d: dict[int, tuple] = {}
        self._lock = threading.Lock()

    def __call__(self, font) -> Any:
        e = self._d.get(id(font))
        if e is not None and e[0]() is font:
            return e[1]
        with self._lock:
            e = self._d.get(id(font))
            if e is None or e[0]() is not font:
                k, d = id(font), self._d
                e = (weakref.ref(font, lambda _r: d.pop(k, None)), self._make(font))
                self._d[k] = e
        return e[1]

    def values(self) -> list:
        return [v for _, v in list(self._d.values())]

    def __len__(self) -> int:
        return len(self._d)
