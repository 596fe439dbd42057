"""Subpixel glyph cache: one mask raster per (font, glyph, size, location, samples, stroke), LRU by bytes.

A glyph is rasterized once with its pen on an integer pixel, into a mask image
with a one-pixel zero border, and then drawn at any 1/N px offset in x and y
by the window kernel (kernels/window.py). No raster per subpixel phase.

A miss batch is one outline gather and one fill call: the Font keeps every
outline it has read packed (per font and location, read once by
glyphmask.outline), placements are computed on arrays, and
raster.fill_packed flattens and fills all the missing glyphs at once.

A stroked glyph (outline text, stroke width quantised to 1/64 px) is an
entry of its own: its fill OR its outline swept by a disc
(glyphmask.glyphstroke), in a mask image grown by the stroke on every side,
so it too serves every subpixel offset through the same window kernel.
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass
from typing import NamedTuple, Sequence

import numpy as np

from . import config
from .glyphstroke import STROKE_STEPS, stroke_grow, sweep_packed
from .lru import LRUCache
from .raster import fill_packed
from .samples import check_samples

__all__ = ["GlyphKey", "CachedGlyph", "GlyphCache", "CacheStats", "default_cache", "glyph_placement"]


class GlyphKey(NamedTuple):
    """What one raster depends on (small, frozen, hashable)."""

    font: tuple  # Font.identity
    gid: int
    size: float
    location: tuple  # Font.location (normalized variation coordinates)
    samples: int
    stroke: int = 0  # stroke width in 1/64 px (glyphstroke.stroke_units); 0: the plain fill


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


def _placements(bounds: np.ndarray, scale: float) -> np.ndarray:
    """glyph_placement for many font-unit bounds (n, 4) (NaN rows: empty glyphs): int64 (n, 4)."""
    with np.errstate(invalid="ignore"):
        left = np.floor(bounds[:, 0] * scale) - 1
        top = np.floor(-bounds[:, 3] * scale) - 1
        right = np.ceil(bounds[:, 2] * scale) + 1
        bottom = np.ceil(-bounds[:, 1] * scale) + 1
    out = np.stack([left, top, np.maximum(2, right - left), np.maximum(2, bottom - top)], axis=1)
    out[np.isnan(bounds[:, 0])] = (0, 0, 2, 2)
    return out.astype(np.int64)


class GlyphCache:
    """Thread-safe LRU of glyph rasters bounded by bytes (default ``config.GLYPH_CACHE_BYTES``).

    Entries live in one :class:`glyphmask.lru.LRUCache` (``name`` registers it for
    ``lru.all_caches()``; the process-wide cache is "glyphs").

    >>> from glyphmask.font import default_font
    >>> cache = GlyphCache(max_bytes=1 << 20)
    >>> f = default_font()
    >>> g = cache.get_many(f, [f.glyph_id("A")], 16.0, 16)[0]
    >>> g.masks.dtype, cache.stats().misses
    (dtype('uint16'), 1)
    """

    def __init__(self, max_bytes: int | None = None, *, name: str | None = None):
        max_bytes = config.GLYPH_CACHE_BYTES if max_bytes is None else max_bytes
        if isinstance(max_bytes, bool) or not isinstance(max_bytes, int) or max_bytes < 0:
            raise ValueError(f"max_bytes: got {max_bytes!r}, expected an integer >= 0")
        self.max_bytes = max_bytes
        self._lru = LRUCache(name or f"glyphs@{id(self):x}", max_bytes=max_bytes, sizeof=_entry_bytes)

    @property
    def lru(self) -> LRUCache:
        """The registered LRUCache holding the entries: its name, counters and bound as every cache reports them."""
        return self._lru

    def stats(self) -> CacheStats:
        st = self._lru.stats()
        return CacheStats(st.hits, st.misses, st.entries, st.bytes, st.evictions, self.max_bytes)

    def clear(self) -> None:
        self._lru.clear()

    def __len__(self) -> int:
        return len(self._lru)

    def get_many(self, font, gids: Sequence[int], size: float, samples: int = 16, stroke: int = 0) -> list[CachedGlyph]:
        """Rasters for ``gids`` of ``font`` at ``size`` px per em; all misses rasterized in one kernel call.

        ``stroke`` > 0: the glyphs grown by stroke / 64 px (glyphstroke.stroke_units), round joins.
        """
        samples = check_samples(samples)
        ident, loc, size, stroke = font.identity, font.location, float(size), int(stroke)
        keys = [GlyphKey(ident, int(g), size, loc, samples, stroke) for g in gids]
        found: dict[GlyphKey, CachedGlyph] = {}
        missing = []
        get = self._lru.get
        for k in keys:
            if k in found:
                continue
            e = get(k)
            if e is None:
                found[k] = None
                missing.append(k)
            else:
                found[k] = e
        if missing:
            for k, e in zip(missing, self._rasterize(font, missing, size, samples, stroke)):
                found[k] = e
                self._lru.put(k, e)
        return [found[k] for k in keys]

    def _rasterize(self, font, keys, size, samples, stroke=0) -> list[CachedGlyph]:
        s = size / font.units_per_em
        pk = font.glyph_outlines([k.gid for k in keys])
        place = _placements(pk.bounds, s)
        if stroke:  # the ink grows by the stroke on every side (empty glyphs stay empty)
            g = stroke_grow(stroke)
            ink = ~np.isnan(pk.bounds[:, 0])
            place[ink, :2] -= g
            place[ink, 2:] += 2 * g
        mats = np.zeros((len(keys), 6))
        mats[:, 0] = s
        mats[:, 3] = -s
        mats[:, 4:6] = -place[:, :2]  # font units (y up) -> mask image (y down)
        masks = fill_packed(pk.verbs, pk.verb_off, pk.points, pk.point_off, place[:, 2:], mats, samples=samples)
        if stroke:
            swept = sweep_packed(
                pk.verbs, pk.verb_off, pk.points, pk.point_off, place[:, 2:], mats, stroke / STROKE_STEPS, samples
            )
            masks = [np.bitwise_or(m, w, out=m) for m, w in zip(masks, swept)]
        out = []
        for m, (left, top, w, h) in zip(masks, place.tolist()):
            m.setflags(write=False)
            out.append(CachedGlyph(m, left, top, w, h))
        return out


def _entry_bytes(entry: CachedGlyph) -> int:
    return entry.nbytes


_default: GlyphCache | None = None
_default_lock = threading.Lock()


def default_cache() -> GlyphCache:
    """The process-wide cache render_text uses unless given another."""
    global _default
    with _default_lock:
        if _default is None:
            _default = GlyphCache(name="glyphs")
        return _default
