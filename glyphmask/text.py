"""Text rendering: layout -> cached glyph masks -> windowed coverage -> colour over background."""

from __future__ import annotations

import math

import numpy as np

from .cache import GlyphCache, default_cache
from .image import Canvas, Image
from .kernels.window import draw_windows16, draw_windows64, window_tables16
from .samples import check_samples, pattern

__all__ = ["render_text", "text_coverage", "glyphs_coverage"]

_TABLE16 = None


def _table16() -> np.ndarray:
    global _TABLE16
    if _TABLE16 is None:
        p = pattern(16)
        _TABLE16 = window_tables16(p.ht, p.vt)
    return _TABLE16


def _split(coord: float, n: int) -> tuple[int, int]:
    """Pen coordinate -> (integer pixel, offset in 1/n px), rounding half up and carrying at n."""
    i = math.floor(coord)
    k = math.floor((coord - i) * n + 0.5)
    if k == n:
        i, k = i + 1, 0
    return i, k


def glyphs_coverage(glyphs, size: float, width: int, height: int, *, samples: int = 16,
                    cache: GlyphCache | None = None, dx: float = 0.0, dy: float = 0.0) -> np.ndarray:
    """Coverage (height, width) float32 of positioned glyphs, drawn through the subpixel glyph cache.

    ``glyphs`` is a sequence of (font, glyph id, x, y): the pen position in
    pixels (y down), shifted by (dx, dy). Rasters missing from the cache are
    rasterized together in one kernel call per font; each instance is then
    drawn with the shift-table window, so one raster serves every 1/N px
    offset. Overlapping glyphs combine as source-over of their coverages.
    """
    samples = check_samples(samples)
    cache = default_cache() if cache is None else cache
    cov = np.zeros((height, width), np.float32)
    if not glyphs:
        return cov
    by_font: dict = {}
    for k, (font, gid, _, _) in enumerate(glyphs):
        by_font.setdefault(font, []).append(k)
    entries = [None] * len(glyphs)
    for font, idx in by_font.items():
        for k, e in zip(idx, cache.get_many(font, [glyphs[k][1] for k in idx], size, samples)):
            entries[k] = e
    # One mask buffer for this draw: the distinct rasters, concatenated.
    slot: dict[int, int] = {}
    rasters = []
    inst = np.empty((len(glyphs), 5), np.int64)
    for k, ((_, _, x, y), e) in enumerate(zip(glyphs, entries)):
        s = slot.setdefault(id(e), len(rasters))
        if s == len(rasters):
            rasters.append(e)
        n, h = _split(x + dx, samples)
        m, v = _split(y + dy, samples)
        inst[k] = (s, n + e.left, m + e.top, h, v)
    mw = np.array([e.width for e in rasters], np.int64)
    mh = np.array([e.height for e in rasters], np.int64)
    off = np.zeros(len(rasters), np.int64)
    off[1:] = np.cumsum(mw * mh)[:-1]
    masks = np.concatenate([e.masks.reshape(-1) for e in rasters])
    if samples == 16:
        draw_windows16(masks, off, mw, mh, inst, _table16(), cov)
    else:
        p = pattern(64)
        draw_windows64(masks, off, mw, mh, inst, p.ht, p.vt, cov)
    return cov
