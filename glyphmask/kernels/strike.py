"""The glyph cache's strike kernels: find a batch of glyphs, place a batch of misses (one call each).

A strike (cache._Strike) holds per slot five int64 rows (offset, width, height, left, top) and a glyph
id -> slot table. In numpy, finding 30 glyphs (gather, test, unique) and placing 30 misses took a dozen
small array operations each, 2-4 us per glyph in all; here each is one loop. cache.glyph_placement is
the one-glyph reference of the placement.
"""

import math

from ._jit import jit

__all__ = ["find_glyphs", "place_glyphs"]


@jit
def place_glyphs(bounds, scale, grow, base, meta, n0, mats):
    """Place glyph k (font-unit ink box bounds[k], NaN row: empty) at slot n0 + k of ``meta``; the words they need.

    Writes meta[0, n0 + k] the offset of its masks (from ``base``, end to end; meta[0, n0 + n] the end),
    meta[1..4, n0 + k] width, height, left, top of its mask image (cache.glyph_placement at ``scale`` px per
    unit, grown by ``grow`` px on every side when it has ink) and mats[k] the matrix from font units (y up)
    to that image (y down). ``meta`` needs n0 + n + 1 columns.
    """
    n = bounds.shape[0]
    off = base
    for k in range(n):
        s = n0 + k
        xmin = bounds[k, 0]
        if xmin != xmin:
            left, top, w, h = 0, 0, 2, 2
        else:
            left = int(math.floor(xmin * scale)) - 1
            top = int(math.floor(-bounds[k, 3] * scale)) - 1
            right = int(math.ceil(bounds[k, 2] * scale)) + 1
            bottom = int(math.ceil(-bounds[k, 1] * scale)) + 1
            w = max(2, right - left) + 2 * grow
            h = max(2, bottom - top) + 2 * grow
            left -= grow
            top -= grow
        meta[0, s] = off
        meta[1, s] = w
        meta[2, s] = h
        meta[3, s] = left
        meta[4, s] = top
        mats[k, 0] = scale
        mats[k, 1] = 0.0
        mats[k, 2] = 0.0
        mats[k, 3] = -scale
        mats[k, 4] = -left
        mats[k, 5] = -top
        off += w * h
    meta[0, n0 + n] = off
    return off - base


@jit
def find_glyphs(slot, n, meta, gids, out, need):
    """out[:, k] = meta[:, slot[gids[k]]] for the glyphs in the first ``n`` slots; the others, distinct and sorted,
    into need[:m]. Returns m, or -1 when a glyph id is outside the table (nothing else is then valid).

    Slots at or past ``n`` count as missing: a reader passes the slot count it read before ``meta``, so a slot
    another thread publishes meanwhile (perhaps in a grown copy of ``meta``) is never read half-made.
    """
    size = slot.size
    m = 0
    for k in range(gids.size):
        g = gids[k]
        if g < 0 or g >= size:
            return -1
        s = slot[g]
        if 0 <= s < n:
            for r in range(5):
                out[r, k] = meta[r, s]
        else:
            need[m] = g
            m += 1
    if m > 1:
        need[:m].sort()
        u = 1
        for k in range(1, m):
            if need[k] != need[u - 1]:
                need[u] = need[k]
                u += 1
        m = u
    return m
