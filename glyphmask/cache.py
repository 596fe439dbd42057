"""Subpixel glyph cache: one mask raster per (font, glyph, size, location, samples), LRU by bytes.

A glyph is rasterized once with its pen on an integer pixel, into a mask image
with a one-pixel zero border, and then drawn at any 1/N px offset in x and y
by the window kernel (kernels/window.py). No raster per subpixel phase.
"""

from __future__ import annotations

import math
import threading
from collections import OrderedDict
from dataclasses import dataclass
from typing import NamedTuple, Sequence

import numpy as np

from . import config
from .raster import fill_batch
from .samples import check_samples

__all__ = ["GlyphKey", "CachedGlyph", "GlyphCache", "CacheStats", "default_cache", "glyph_placement"]


class GlyphKey(NamedTuple):
    """What one raster depends on (small, frozen, hashable)."""

    font: tuple  # Font.identity
    gid: int
    size: float
    location: tuple  # Font.location (normalized variation coordinates)
    samples: int


@dataclass(frozen=True, eq=False)
class CachedGlyph:
    """A glyph's masks (read-only, zero border) and its placement relative to the integer pen.

    Texel (r, c) covers [left + c, left + c + 1) x [top + r, top + r + 1) in pixels,
    pen at the origin, y down.
    """

    masks: np.ndarray
    left: int
    top: int
    width: int
    height: int

    @property
    def nbytes(self) -> int:
        return int(self.masks.nbytes) + 64


class CacheStats(NamedTuple):
    hits: int
    misses: int
    entries: int
    bytes: int
    evictions: int
    max_bytes: int


def glyph_placement(bounds, scale: float) -> tuple[int, int, int, int]:
    """(left, top, width, height) of the mask image for font-unit ``bounds`` at ``scale`` px per unit.

    The image covers the scaled ink box plus a one-pixel zero border on every
    side, so the window kernel never reads outside it.
    """
    if bounds is None:
        return 0, 0, 2, 2
    xmin, ymin, xmax, ymax = bounds
    left = math.floor(xmin * scale) - 1
    top = math.floor(-ymax * scale) - 1
    right = math.ceil(xmax * scale) + 1
    bottom = math.ceil(-ymin * scale) + 1
    return left, top, max(2, right - left), max(2, bottom - top)


class GlyphCache:
    """Thread-safe LRU of glyph rasters bounded by bytes (default ``config.GLYPH_CACHE_BYTES``).

    >>> from glyphmask.font import default_font
    >>> cache = GlyphCache(max_bytes=1 << 20)
    >>> f = default_font()
    >>> g = cache.get_many(f, [f.glyph_id("A")], 16.0, 16)[0]
    >>> g.masks.dtype, cache.stats().misses
    (dtype('uint16'), 1)
    """

    def __init__(self, max_bytes: int | None = None):
        max_bytes = config.GLYPH_CACHE_BYTES if max_bytes is None else max_bytes
        if isinstance(max_bytes, bool) or not isinstance(max_bytes, int) or max_bytes < 0:
            raise ValueError(f"max_bytes: got {max_bytes!r}, expected an integer >= 0")
        self.max_bytes = max_bytes
        self._lock = threading.Lock()
        self._entries: OrderedDict[GlyphKey, CachedGlyph] = OrderedDict()
        self._bytes = 0
        self._hits = self._misses = self._evictions = 0

    def stats(self) -> CacheStats:
        with self._lock:
            return CacheStats(self._hits, self._misses, len(self._entries), self._bytes, self._evictions,
                              self.max_bytes)

    def clear(self) -> None:
        with self._lock:
            self._entries.clear()
            self._bytes = 0

    def __len__(self) -> int:
        return len(self._entries)

    def get_many(self, font, gids: Sequence[int], size: float, samples: int = 16) -> list[CachedGlyph]:
        """Rasters for ``gids`` of ``font`` at ``size`` px per em; all misses rasterized in one kernel call."""
        samples = check_samples(samples)
        keys = [GlyphKey(font.identity, int(g), float(size), font.location, samples) for g in gids]
        found: dict[GlyphKey, CachedGlyph] = {}
        with self._lock:
            for k in keys:
                if k in found:
                    continue
                e = self._entries.get(k)
                if e is not None:
                    self._entries.move_to_end(k)
                    found[k] = e
                    self._hits += 1
        missing = [k for k in dict.fromkeys(keys) if k not in found]
        if missing:
            found.update(zip(missing, self._rasterize(font, missing, size, samples)))
            with self._lock:
                self._misses += len(missing)
                for k in missing:
                    self._insert(k, found[k])
        return [found[k] for k in keys]

    def _rasterize(self, font, keys, size, samples) -> list[CachedGlyph]:
        s = size / font.units_per_em
        paths, sizes, mats, places = [], [], [], []
        for k in keys:
            left, top, w, h = glyph_placement(font.glyph_bounds(k.gid), s)
            paths.append(font.glyph_path(k.gid))
            sizes.append((w, h))
            mats.append((s, 0.0, 0.0, -s, -left, -top))  # font units (y up) -> mask image (y down)
            places.append((left, top, w, h))
        masks = fill_batch(paths, sizes, transforms=mats, quality="mask16" if samples == 16 else "mask64")
        out = []
        for m, (left, top, w, h) in zip(masks, places):
            m.setflags(write=False)
            out.append(CachedGlyph(m, left, top, w, h))
        return out

    def _insert(self, key: GlyphKey, entry: CachedGlyph) -> None:
        if key in self._entries:
            return
        self._entries[key] = entry
        self._bytes += entry.nbytes
        while self._bytes > self.max_bytes and self._entries:
            _, old = self._entries.popitem(last=False)
            self._bytes -= old.nbytes
            self._evictions += 1


_default: GlyphCache | None = None
_default_lock = threading.Lock()


def default_cache() -> GlyphCache:
    """The process-wide cache render_text uses unless given another."""
    global _default
    with _default_lock:
        if _default is None:
            _default = GlyphCache()
        return _default
