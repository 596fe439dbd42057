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
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

__all__ = ["FontTable", "by_font"]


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


def by_font(
    fonts: Sequence[Any], font_index: np.ndarray, gids: np.ndarray, *tables: Callable[[Any], np.ndarray]
) -> list[np.ndarray]:
    """For each per-font table (``table(font)``: an array by glyph id, a FontTable say), its rows
    table(fonts[font_index[k]])[gids[k]] for every k, gathered into one array (``font_index`` and
    ``gids``: intp arrays).

    Kernels read these rather than tuples of the tables: numba types a tuple by its length and elements,
    so a kernel taking one compiled again for every length of font chain (1.3 s on the path of a first
    emoji request). The cost is bounded by the glyphs asked for and the fonts they use, not by the
    tables' sizes or the chain's length."""
    if not np.count_nonzero(font_index):  # every glyph from the first font (the common case): one take each
        return [t(fonts[0]).take(gids, axis=0) for t in tables]
    sels = [(f, font_index == f) for f in np.flatnonzero(np.bincount(font_index)).tolist()]
    out = []
    for table in tables:
        parts = [(sel, table(fonts[f])) for f, sel in sels]
        rows = np.empty((gids.size, *parts[0][1].shape[1:]), parts[0][1].dtype)
        for sel, t in parts:
            rows[sel] = t.take(gids[sel], axis=0)
        out.append(rows)
    return out
