"""Subpixel glyph cache: one mask raster per (font, glyph, size, location, samples, stroke), LRU by bytes.

A glyph is rasterized once with its pen on an integer pixel, into a mask image
with a one-pixel zero border, and then drawn at any 1/N px offset in x and y
by the window kernel (kernels/window.py). No raster per subpixel phase.

Storage is per strike, one (font, location, size, samples, stroke): the
masks of all its glyphs end to end in one array, five int64 rows (offset,
width, height, left, top) per slot and a glyph id -> slot table, so a batch
of glyphs is found with one array look-up and a miss batch is one outline
gather (the Font keeps outlines packed, read once by glyphmask.outline),
placements on arrays and one fused kernel call (raster.fill_packed_into)
writing straight into the strike's storage. Nothing is made per glyph: the
text path reads :class:`GlyphRasters` (arrays), and only callers of
:meth:`GlyphCache.get_many` get a :class:`CachedGlyph` per glyph (views into
the strike, made on the call). Strikes are the LRU's entries, bounded by bytes
(a strike that would outgrow the bound starts over).

A stroked glyph (outline text, stroke width quantised to 1/64 px) is an
entry of its own: its fill OR its outline swept by a disc
(glyphmask.glyphstroke), in a mask image grown by the stroke on every side,
so it too serves every subpixel offset through the same window kernel.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple, cast

import numpy as np
from numpy.typing import DTypeLike

from . import check, config
from .glyphstroke import STROKE_STEPS, stroke_grow, sweep_packed
from .kernels.strike import find_glyphs, place_glyphs
from .lru import LRUCache
from .raster import fill_packed_into
from .samples import check_samples, pattern

if TYPE_CHECKING:
    from .font import Font
    from .outline import Packed

__all__ = [
    "CacheStats",
    "CachedGlyph",
    "GlyphCache",
    "GlyphKey",
    "GlyphRasters",
    "default_cache",
    "glyph_placement",
]


class GlyphKey(NamedTuple):
    """What one raster depends on (small, frozen, hashable); the cache itself keys strikes, not glyphs."""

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


class GlyphRasters(NamedTuple):
    """Rasters of a sequence of glyphs as arrays (no object per glyph).

    Glyph k's masks are ``data[off[k] : off[k] + width[k] * height[k]]`` as (height[k], width[k]),
    placed as CachedGlyph describes (left[k], top[k]); ``data`` is the strike's read-only storage.
    """

    data: np.ndarray
    off: np.ndarray
    width: np.ndarray
    height: np.ndarray
    left: np.ndarray
    top: np.ndarray

    def glyph(self, k: int) -> CachedGlyph:
        o, w, h = int(self.off[k]), int(self.width[k]), int(self.height[k])
        return CachedGlyph(self.data[o : o + w * h].reshape(h, w), int(self.left[k]), int(self.top[k]), w, h)


class CacheStats(NamedTuple):
    """Glyph counts (hits and misses per glyph looked up, entries: rasters held); bytes of all strikes."""

    hits: int
    misses: int
    entries: int
    bytes: int
    evictions: int
    max_bytes: int


def glyph_placement(bounds: Sequence[float], scale: float) -> tuple[int, int, int, int]:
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


class _Strike:
    """The rasters of one (font, location, size, samples, stroke), append-only.

    ``meta`` rows: offset into ``data``, width, height, left, top per slot; ``slot``: int32 per glyph id
    (-1: not here); ``view``: ``data`` read-only, what readers get. Arrays are replaced (grown by copy,
    never rewritten where a slot is) as slots are added and the table is written last, so a reader that
    saw a slot sees it complete in any array read afterwards.
    """

    __slots__ = ("slot", "meta", "data", "view", "n", "used", "lock", "nbytes")

    def __init__(self, num_glyphs: int, dtype: DTypeLike):
        self.slot = np.full(num_glyphs, -1, np.int32)
        self.meta = np.zeros((5, 16), np.int64)
        self._set_data(np.zeros(256, dtype))
        self.n = self.used = 0
        self.lock = threading.Lock()
        self.nbytes = self._count(self.meta, self.data)

    def _set_data(self, data: np.ndarray) -> None:
        view = data.view()
        view.setflags(write=False)
        self.data, self.view = data, view

    def _count(self, meta: np.ndarray, data: np.ndarray) -> int:
        return int(self.slot.nbytes + meta.nbytes + data.nbytes) + 256

    def grown_bytes(self, k: int, px: int) -> int:
        """nbytes once ``k`` more slots of ``px`` words in all are added."""
        cap, size = self.meta.shape[1], self.data.size
        meta = 40 * max(2 * cap, self.n + k + 1) if self.n + k + 1 > cap else self.meta.nbytes
        data = self.data.itemsize * max(2 * size, self.used + px) if self.used + px > size else self.data.nbytes
        return int(self.slot.nbytes + meta + data) + 256

    def place(self, pk: Packed, size: float, units_per_em: int, stroke: int) -> tuple:
        """Placements of ``pk``'s glyphs in the slots after the last one (lock held): (meta, matrices, words).

        ``meta`` is this strike's, or a grown copy with room for them, not yet published."""
        n0, k = self.n, len(pk.bounds)
        meta = self.meta
        if n0 + k + 1 > meta.shape[1]:
            meta = np.zeros((5, max(2 * meta.shape[1], n0 + k + 1)), np.int64)
            meta[:, :n0] = self.meta[:, :n0]
        mats = np.empty((k, 6))
        total = place_glyphs(pk.bounds, size / units_per_em, stroke_grow(stroke), self.used, meta, n0, mats)
        for field, row in (("width", 1), ("height", 2)):  # before anything is allocated for them
            if k and int(meta[row, n0 : n0 + k].max()) > config.MAX_CANVAS_SIDE:
                check.integer(int(meta[row, n0 : n0 + k].max()), field, 1, config.MAX_CANVAS_SIDE)  # raises
        return meta, mats, int(total)

    def append(
        self, need: np.ndarray, pk: Packed, meta: np.ndarray, mats: np.ndarray, total: int, samples: int, stroke: int
    ) -> None:
        """Rasterize glyphs ``need`` (distinct, not here; outlines ``pk``, placed by :meth:`place`) into new slots."""
        n0, used = self.n, self.used
        n1 = n0 + need.size
        data = self.data
        if used + total > data.size:
            data = np.zeros(max(2 * data.size, used + total), data.dtype)
            data[:used] = self.data[:used]
        w, h, out_off = meta[1, n0:n1], meta[2, n0:n1], meta[0, n0 : n1 + 1]
        try:
            fill_packed_into(pk.verbs, pk.verb_off, pk.points, pk.point_off, w, h, mats, out_off, data, samples)
            if stroke:
                swept = sweep_packed(
                    pk.verbs, pk.verb_off, pk.points, pk.point_off, np.stack([w, h], axis=1), mats,
                    stroke / STROKE_STEPS, samples,
                )  # fmt: skip
                for a, b, m in zip(out_off[:-1].tolist(), out_off[1:].tolist(), swept):
                    np.bitwise_or(data[a:b], m.reshape(-1), out=data[a:b])
        except BaseException:
            data[used : used + total] = 0  # the free space holds zeros again
            raise
        if data is not self.data:
            self._set_data(data)
        self.meta = meta  # meta and data before n, n before the table: what find_glyphs' readers rely on
        self.used = used + total
        self.n = n1
        self.slot[need] = np.arange(n0, n1, dtype=np.int32)  # last: readers see complete slots only
        self.nbytes = self._count(meta, data)


def _gids(font: Font, gids: Sequence[int] | np.ndarray) -> np.ndarray:
    if isinstance(gids, np.ndarray) and gids.dtype == np.int64 and gids.ndim == 1:
        return gids
    return font._check_gids(gids)  # raises naming a bad id (find_glyphs checks the range of an int64 array)


class GlyphCache:
    """Thread-safe cache of glyph rasters, LRU by strike and bounded by bytes (default ``config.GLYPH_CACHE_BYTES``).

    Strikes live in one :class:`glyphmask.lru.LRUCache` (``name`` registers it for
    ``lru.all_caches()``; the process-wide cache is "glyphs"); its hits and misses count glyphs.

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
        self._lru = LRUCache(name or f"glyphs@{id(self):x}", max_bytes=max_bytes, sizeof=_strike_bytes)
        self._lock = threading.Lock()

    @property
    def max_bytes(self) -> int:
        return cast(int, self._lru.max_bytes)  # made with an int bound, resized with ints

    @property
    def lru(self) -> LRUCache:
        """The registered LRUCache holding the strikes: its name, counters and bound as every cache reports them."""
        return self._lru

    def stats(self) -> CacheStats:
        st = self._lru.stats()
        return CacheStats(st.hits, st.misses, len(self), st.bytes, st.evictions, self.max_bytes)

    def clear(self) -> None:
        self._lru.clear()

    def __len__(self) -> int:
        """Glyph rasters held."""
        return sum(s.n for s in self._lru.values())

    def get_many(
        self, font: Font, gids: Sequence[int], size: float, samples: int = 16, stroke: int = 0
    ) -> list[CachedGlyph]:
        """Rasters for ``gids`` of ``font`` at ``size`` px per em, one CachedGlyph each (see :meth:`lookup`).

        ``stroke`` > 0: the glyphs grown by stroke / 64 px (glyphstroke.stroke_units), round joins.
        """
        r = self.lookup(font, gids, size, samples, stroke)
        return [r.glyph(k) for k in range(r.off.size)]

    def lookup(
        self, font: Font, gids: Sequence[int] | np.ndarray, size: float, samples: int = 16, stroke: int = 0
    ) -> GlyphRasters:
        """Rasters for ``gids`` of ``font`` at ``size`` px per em as arrays; all misses rasterized in one kernel call.

        >>> from glyphmask.font import default_font
        >>> f = default_font()
        >>> r = GlyphCache().lookup(f, [f.glyph_id("A"), f.glyph_id(" ")], 16.0)
        >>> r.width.tolist(), r.height.tolist()
        ([13, 2], [14, 2])
        """
        samples = check_samples(samples)
        size, stroke = float(size), int(stroke)
        g = _gids(font, gids)
        key = (font.key, size, samples, stroke)
        lru = self._lru
        st = lru.get(key, count=False)
        if st is None:
            with self._lock:
                st = lru.peek(key)
                if st is None:
                    st = _Strike(font.num_glyphs, pattern(samples).dtype)
                    lru.put(key, st)
        out = np.empty((5, g.size), np.int64)
        need = np.empty(g.size, np.int64)
        n = st.n  # before meta and view: what they hold (see find_glyphs)
        meta, view = st.meta, st.view
        m = find_glyphs(st.slot, n, meta, g, out, need)
        if m < 0:
            font._check_gids(g)  # raises naming the bad id
            raise AssertionError("find_glyphs found a glyph id outside the font that Font._check_gids accepts")
        hits = g.size - m
        if m:
            with st.lock:
                n = st.n
                m = find_glyphs(st.slot, n, st.meta, g, out, need)
                if m:
                    st = self._fill(key, st, font, g, need[:m].copy(), size, samples, stroke)
                    find_glyphs(st.slot, st.n, st.meta, g, out, need)
                view = st.view
        lru.tally(hits, m)
        return GlyphRasters(view, out[0], out[1], out[2], out[3], out[4])

    def _fill(
        self,
        key: tuple,
        st: _Strike,
        font: Font,
        g: np.ndarray,
        need: np.ndarray,
        size: float,
        samples: int,
        stroke: int,
    ) -> _Strike:
        """Rasterize ``need`` into ``st`` (its lock held) and store it again; the strike that holds every glyph of
        ``g``: a new one, for ``key``, when ``st`` would outgrow the bound (it starts over, so the bound holds)."""
        old = st
        pk = font.glyph_outlines(need)
        meta, mats, total = st.place(pk, size, font.units_per_em, stroke)
        if st.n and st.grown_bytes(need.size, total) > self.max_bytes:
            st = _Strike(font.num_glyphs, st.data.dtype)
            every = np.unique(g)
            if every.size != need.size:
                need, pk = every, font.glyph_outlines(every)
            meta, mats, total = st.place(pk, size, font.units_per_em, stroke)
        st.append(need, pk, meta, mats, total, samples, stroke)
        with self._lock:  # stored again: the byte bound sees its new size (a strike that replaced it stays)
            cur = self._lru.peek(key)
            if cur is None or cur is old or cur is st:
                self._lru.put(key, st)
        return st


def _strike_bytes(st: _Strike) -> int:
    return st.nbytes


_default: GlyphCache | None = None
_default_lock = threading.Lock()


def default_cache() -> GlyphCache:
    """The process-wide cache render_text uses unless given another."""
    global _default
    with _default_lock:
        if _default is None:
            _default = GlyphCache(name="glyphs")
        return _default
