"""Tile binning and shading: primitives -> tiles (conservative tests) -> masks -> composited pixels.

A scene is a list of shapes drawn in order; each shape is the union (OR of
masks) of primitives: convex polygons (edge rows, see halfplane), discs
(one row: centre and radius) or mask windows (path fills). Primitives are binned into T x T tiles with the
conservative tile test, so a tile no primitive reaches costs nothing and a
tile inside a primitive takes its full mask. Each tile is then shaded on its
own, its entries already in drawing order:

- source-over: per shape, coverage = popcount / N, composited in order;
- samples: per sample, front to back ("under"), so opaque samples stop
  further shading and a tile whose samples are all opaque culls every shape
  behind it; the pixel resolves to the mean of its samples at the end.

The renderers take their inputs as three records (Bins, Prims, halfplane.EdgeEval). Each entry is
rasterized by _raster_entry into a mask buffer or onto the canvas: the rasterizers it calls are compiled
once per destination, not inlined per call site and specialised per destination type at each (which took
7-43 s per kernel). Stats (int64 array, bits.STAT_NAMES order) count the work done and skipped.
"""

from typing import NamedTuple

import numpy as np

from ._jit import jit, jit_inline
from .bits import (
    ENTRIES,
    ENTRIES_FULL,
    ITEMS_CULLED,
    PIXELS_FULL,
    PRIMS_EMPTY,
    SAMPLES_SHADED,
    STAT_NAMES,
    TILES_VISITED,
    full_mask,
    popcount64,
)
from .composite import over_premul
from .halfplane import classify, classify_disc, raster_disc, raster_prim, write_pixel, write_span

__all__ = [
    "KIND_DISC",
    "KIND_MASK",
    "KIND_POLYGON",
    "STAT_NAMES",
    "Bins",
    "Prims",
    "bin_prims",
    "render_over",
    "render_samples",
    "render_union",
]

KIND_POLYGON, KIND_MASK, KIND_DISC = 0, 1, 2

# Numpy scalars, not literals, as arguments of the jitted helpers: numba compiles one copy of a function per
# literal argument value (``over`` alone is passed as a literal, on purpose: see halfplane.write_span).
_ORIGIN, _FORWARD, _BACKWARD = np.int64(0), np.int64(1), np.int64(-1)


class Bins(NamedTuple):
    """The tile lists bin_prims wrote: tile t's entries are [start[t], start[t + 1])."""

    start: np.ndarray  #: (tiles + 1,) int64
    prim: np.ndarray  #: (entries,) int64: the entry's primitive
    full: np.ndarray  #: (entries,) bool: the primitive covers the whole tile


class Prims(NamedTuple):
    """A scene's primitives (glyphmask.tiler.primitives.SceneBuilder.build) and its shapes' colours."""

    kind: np.ndarray  #: (P,) int64 KIND_*
    shape: np.ndarray  #: (P,) int64: the shape it belongs to
    e0: np.ndarray  #: (P,) int64: first edge row (a disc: its row)
    e1: np.ndarray  #: (P,) int64: end of its edge rows
    bbox: np.ndarray  #: (P, 4) int64: clipped pixel box (r0, r1, c0, c1)
    moff: np.ndarray  #: (P,) int64: a mask primitive's offset in masks
    win: np.ndarray  #: (P, 4) int64: a mask primitive's window (top, left, h, w)
    edges: np.ndarray  #: (rows, EDGE_FIELDS) float64 (halfplane)
    masks: np.ndarray  #: uint64: the mask primitives' rows of this band
    rgba: np.ndarray  #: (shapes, 4) float64 straight colours


@jit
def bin_prims(W, H, T, prim_kind, prim_e0, prim_e1, bbox, edges, skip, tile_start, entry_prim, entry_full, fill, stats):
    """Count (fill=False: tile_start[t + 1] += entries) or write (fill=True) the tile entries.

    On the write pass tile_start holds each tile's first slot; entries are
    appended in primitive order, which is drawing order.
    """
    ntx = (W + T - 1) // T
    cursor = tile_start.copy()
    for p in range(len(prim_kind)):
        r0, r1, c0, c1 = bbox[p, 0], bbox[p, 1], bbox[p, 2], bbox[p, 3]
        if r0 >= r1 or c0 >= c1:
            if not fill:
                stats[PRIMS_EMPTY] += 1
            continue
        for ty in range(r0 // T, (r1 - 1) // T + 1):
            y0 = max(r0, ty * T)
            y1 = min(r1, ty * T + T)
            for tx in range(c0 // T, (c1 - 1) // T + 1):
                x0 = max(c0, tx * T)
                x1 = min(c1, tx * T + T)
                full = False
                if skip and prim_kind[p] == KIND_DISC:
                    c = classify_disc(edges, prim_e0[p], y0, y1, x0, x1)
                    if c < 0:
                        continue
                    full = c > 0
                elif skip and prim_kind[p] == KIND_POLYGON:
                    inside = 0
                    out = False
                    for e in range(prim_e0[p], prim_e1[p]):
                        c = classify(edges, e, y0, y1, x0, x1)
                        if c < 0:
                            out = True
                            break
                        inside += c
                    if out:
                        continue
                    full = inside == prim_e1[p] - prim_e0[p]
                t = ty * ntx + tx
                if fill:
                    k = cursor[t]
                    entry_prim[k] = p
                    entry_full[k] = full
                    cursor[t] = k + 1
                else:
                    tile_start[t + 1] += 1
                    stats[ENTRIES] += 1
                    if full:
                        stats[ENTRIES_FULL] += 1


@jit_inline
def _raster_entry(p, full, r0, r1, c0, c1, pr, ev, buf, oy0, ox0, canvas, paint, over, stats):
    """Primitive p over the pixel box [r0, r1) x [c0, c1) (``full``: it covers the box), ORed into the mask
    buffer ``buf`` at (oy0, ox0), or with ``over`` composited onto ``canvas`` in colour ``paint``
    (halfplane.write_pixel; ``over`` a literal). Inlined: as a call, its two records of arrays cost 4 %."""
    if full:
        fm = full_mask(len(ev.ox))
        for i in range(r0, r1):
            write_span(buf, oy0, ox0, canvas, paint, over, i, c0, c1, fm)
    elif pr.kind[p] == KIND_DISC:
        raster_disc(pr.edges, pr.e0[p], r0, r1, c0, c1, ev.ox, ev.oy, buf, oy0, ox0, canvas, paint, over, stats)
    elif pr.kind[p] == KIND_MASK:
        masks = pr.masks
        top, left, w = pr.win[p, 0], pr.win[p, 1], pr.win[p, 3]
        base = pr.moff[p]
        for i in range(r0, r1):
            o = base + (i - top) * w - left
            for j in range(c0, c1):
                m = np.uint64(masks[o + j])
                if m != np.uint64(0):
                    write_pixel(buf, oy0, ox0, canvas, paint, over, i, j, m)
    else:
        raster_prim(pr.edges, pr.e0[p], pr.e1[p], r0, r1, c0, c1, ev, buf, oy0, ox0, canvas, paint, over, stats)


@jit
def render_union(W, H, T, t0, t1, bins, pr, ev, out, stats):
    """out (H, W) uint64 |= the masks of every primitive binned to tiles [t0, t1)."""
    ntx = (W + T - 1) // T
    bbox = pr.bbox
    nowhere = np.zeros((1, 1, 4), np.float32)  # no canvas: every write goes to ``out``
    paint = np.zeros(5)
    for t in range(t0, t1):
        s0, s1 = bins.start[t], bins.start[t + 1]
        if s0 == s1:
            continue
        stats[TILES_VISITED] += 1
        ty0 = (t // ntx) * T
        tx0 = (t % ntx) * T
        for k in range(s0, s1):
            p = bins.prim[k]
            r0, r1 = max(bbox[p, 0], ty0), min(bbox[p, 1], ty0 + T)
            c0, c1 = max(bbox[p, 2], tx0), min(bbox[p, 3], tx0 + T)
            _raster_entry(p, bins.full[k], r0, r1, c0, c1, pr, ev, out, _ORIGIN, _ORIGIN, nowhere, paint, False, stats)


@jit
def _group(k, s1, step, entry_prim, prim_shape, bbox, ty0, tx0, T):
    """The run of entries from k (direction step) with k's shape; returns (end, r0, r1, c0, c1)."""
    s = prim_shape[entry_prim[k]]
    r0, r1, c0, c1 = ty0 + T, ty0, tx0 + T, tx0
    while k != s1 and prim_shape[entry_prim[k]] == s:
        p = entry_prim[k]
        r0 = min(r0, max(bbox[p, 0], ty0))
        r1 = max(r1, min(bbox[p, 1], ty0 + T))
        c0 = min(c0, max(bbox[p, 2], tx0))
        c1 = max(c1, min(bbox[p, 3], tx0 + T))
        k += step
    return k, r0, r1, c0, c1


@jit
def _group_union(k, k2, step, gr0, gr1, gc0, gc1, ty0, tx0, bins, pr, ev, buf, canvas, paint, stats):
    """buf over the group box (gr0, gr1, gc0, gc1) = the union of the masks of entries k..k2 (direction step)
    of one shape."""
    entry_prim, bbox = bins.prim, pr.bbox
    fm = np.uint64(0)
    kk = k
    while kk != k2:  # one primitive covering the group's box makes the union full
        p = entry_prim[kk]
        if bins.full[kk] and bbox[p, 0] <= gr0 and bbox[p, 1] >= gr1 and bbox[p, 2] <= gc0 and bbox[p, 3] >= gc1:
            fm = full_mask(len(ev.ox))
            break
        kk += step
    for i in range(gr0, gr1):
        for j in range(gc0, gc1):
            buf[i - ty0, j - tx0] = fm
    if fm != np.uint64(0):
        stats[PIXELS_FULL] += (gr1 - gr0) * (gc1 - gc0)
        return
    T = buf.shape[0]
    for kk in range(k, k2, step):
        p = entry_prim[kk]
        r0, r1 = max(bbox[p, 0], ty0), min(bbox[p, 1], ty0 + T)
        c0, c1 = max(bbox[p, 2], tx0), min(bbox[p, 3], tx0 + T)
        _raster_entry(p, bins.full[kk], r0, r1, c0, c1, pr, ev, buf, ty0, tx0, canvas, paint, False, stats)


@jit
def render_over(W, H, T, t0, t1, bins, pr, ev, canvas, stats):
    """Source-over: each shape's coverage times its colour, in drawing order, onto the premultiplied canvas
    (tiles [t0, t1)). Shapes before the last opaque one covering the whole tile are hidden: skipped."""
    n = len(ev.ox)
    ntx = (W + T - 1) // T
    entry_prim, prim_shape, bbox, shape_rgba = bins.prim, pr.shape, pr.bbox, pr.rgba
    buf = np.zeros((T, T), np.uint64)
    rgba = np.zeros(5)
    rgba[4] = 1.0 / n
    for t in range(t0, t1):
        s0, s1 = bins.start[t], bins.start[t + 1]
        if s0 == s1:
            continue
        stats[TILES_VISITED] += 1
        ty0 = (t // ntx) * T
        tx0 = (t % ntx) * T
        k = s0
        if ev.skip:  # the last opaque shape covering the whole tile hides everything before it
            ty1, tx1 = min(ty0 + T, H), min(tx0 + T, W)
            for kk in range(s1 - 1, s0 - 1, -1):
                p = entry_prim[kk]
                if (
                    bins.full[kk]
                    and shape_rgba[prim_shape[p], 3] >= 1.0
                    and bbox[p, 0] <= ty0
                    and bbox[p, 1] >= ty1
                    and bbox[p, 2] <= tx0
                    and bbox[p, 3] >= tx1
                ):
                    s = prim_shape[p]
                    while kk > s0 and prim_shape[entry_prim[kk - 1]] == s:
                        kk -= 1
                    while k < kk:  # count the hidden shapes
                        s = prim_shape[entry_prim[k]]
                        while k < kk and prim_shape[entry_prim[k]] == s:
                            k += 1
                        stats[ITEMS_CULLED] += 1
                    break
        while k < s1:
            s = prim_shape[entry_prim[k]]
            k2, gr0, gr1, gc0, gc1 = _group(k, s1, _FORWARD, entry_prim, prim_shape, bbox, ty0, tx0, T)
            a = shape_rgba[s, 3]
            rgba[0], rgba[1], rgba[2], rgba[3] = shape_rgba[s, 0] * a, shape_rgba[s, 1] * a, shape_rgba[s, 2] * a, a
            if a > 0.0 and k2 == k + 1:  # one primitive: composite as it is rasterized, no mask buffer
                p = entry_prim[k]
                r0, r1 = max(bbox[p, 0], ty0), min(bbox[p, 1], ty0 + T)
                c0, c1 = max(bbox[p, 2], tx0), min(bbox[p, 3], tx0 + T)
                _raster_entry(p, bins.full[k], r0, r1, c0, c1, pr, ev, buf, ty0, tx0, canvas, rgba, True, stats)
            elif a > 0.0:
                _group_union(k, k2, _FORWARD, gr0, gr1, gc0, gc1, ty0, tx0, bins, pr, ev, buf, canvas, rgba, stats)
                for i in range(gr0, gr1):  # the union's coverage, source-over
                    for j in range(gc0, gc1):
                        m = buf[i - ty0, j - tx0]
                        if m != np.uint64(0):
                            over_premul(canvas, i, j, popcount64(m) * rgba[4], rgba)
            k = k2


@jit
def render_samples(W, H, T, t0, t1, bins, pr, ev, canvas, stats):
    """Per-sample colours, front to back (tiles [t0, t1)); opaque samples are final and fully opaque tiles
    cull what is behind.

    The canvas holds the (premultiplied) background on entry; each touched
    pixel becomes the mean over its samples of (sample colour, then background
    under it).
    """
    n = len(ev.ox)
    full = full_mask(n)
    inv_n = 1.0 / n
    ntx = (W + T - 1) // T
    entry_prim, prim_shape, bbox, shape_rgba = bins.prim, pr.shape, pr.bbox, pr.rgba
    buf = np.zeros((T, T), np.uint64)
    done = np.zeros((T, T), np.uint64)
    acc = np.zeros((T, T, n, 4), np.float32)
    rgba = np.zeros(5)  # unused: masks go to buf
    for t in range(t0, t1):
        s0, s1 = bins.start[t], bins.start[t + 1]
        if s0 == s1:
            continue
        stats[TILES_VISITED] += 1
        ty0 = (t // ntx) * T
        tx0 = (t % ntx) * T
        ty1, tx1 = min(ty0 + T, H), min(tx0 + T, W)
        acc[:] = 0.0
        done[:] = 0
        left = (ty1 - ty0) * (tx1 - tx0)  # pixels not yet opaque in every sample
        k = s1 - 1
        while k >= s0:
            if left == 0:  # every sample is final: the rest of the tile's shapes are hidden
                s = -1
                while k >= s0:
                    if prim_shape[entry_prim[k]] != s:
                        s = prim_shape[entry_prim[k]]
                        stats[ITEMS_CULLED] += 1
                    k -= 1
                break
            s = prim_shape[entry_prim[k]]
            k2, gr0, gr1, gc0, gc1 = _group(k, s0 - 1, _BACKWARD, entry_prim, prim_shape, bbox, ty0, tx0, T)
            a = shape_rgba[s, 3]
            hidden = True
            for i in range(gr0, gr1):
                for j in range(gc0, gc1):
                    if done[i - ty0, j - tx0] != full:
                        hidden = False
            if hidden or a <= 0.0:
                if hidden:
                    stats[ITEMS_CULLED] += 1
                k = k2
                continue
            _group_union(k, k2, _BACKWARD, gr0, gr1, gc0, gc1, ty0, tx0, bins, pr, ev, buf, canvas, rgba, stats)
            pr_, pg, pb = shape_rgba[s, 0] * a, shape_rgba[s, 1] * a, shape_rgba[s, 2] * a
            opaque = a >= 1.0
            for i in range(gr0, gr1):
                for j in range(gc0, gc1):
                    d = done[i - ty0, j - tx0]
                    m = buf[i - ty0, j - tx0] & ~d
                    if m == np.uint64(0):
                        continue
                    cell = acc[i - ty0, j - tx0]
                    b = 0
                    mm = m
                    while mm != np.uint64(0):
                        if mm & np.uint64(1):
                            sa = cell[b]
                            f = 1.0 - sa[3]
                            sa[0] += f * pr_
                            sa[1] += f * pg
                            sa[2] += f * pb
                            sa[3] = 1.0 if opaque else sa[3] + f * a
                            stats[SAMPLES_SHADED] += 1
                        mm >>= np.uint64(1)
                        b += 1
                    if opaque:
                        d |= m
                        done[i - ty0, j - tx0] = d
                        if d == full:
                            left -= 1
            k = k2
        for i in range(ty0, ty1):
            row = canvas[i]
            for j in range(tx0, tx1):
                px = row[j]
                cell = acc[i - ty0, j - tx0]
                bg0, bg1, bg2, bg3 = px[0], px[1], px[2], px[3]
                s_0 = 0.0
                s_1 = 0.0
                s_2 = 0.0
                s_3 = 0.0
                for b in range(n):
                    f = 1.0 - cell[b, 3]
                    s_0 += cell[b, 0] + f * bg0
                    s_1 += cell[b, 1] + f * bg1
                    s_2 += cell[b, 2] + f * bg2
                    s_3 += cell[b, 3] + f * bg3
                px[0] = s_0 * inv_n
                px[1] = s_1 * inv_n
                px[2] = s_2 * inv_n
                px[3] = s_3 * inv_n
