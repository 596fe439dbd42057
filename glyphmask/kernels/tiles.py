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

Stats (int64 array, STAT_NAMES order) count the work done and skipped.
"""

import numpy as np

from ._jit import jit, jit_inline
from .composite import over_premul
from .halfplane import classify, classify_disc, popcount64, raster_disc, raster_prim, write_pixel, write_span

__all__ = [
    "STAT_NAMES",
    "KIND_POLYGON",
    "KIND_MASK",
    "KIND_DISC",
    "bin_prims",
    "render_over",
    "render_samples",
    "render_union",
]

STAT_NAMES = (
    "tiles_total",
    "tiles_visited",
    "entries",
    "entries_full",
    "pixels_evaluated",
    "pixels_full",
    "items_culled",
    "prims_empty",
    "samples_shaded",
    "table_exact",
)
KIND_POLYGON, KIND_MASK, KIND_DISC = 0, 1, 2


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
                stats[7] += 1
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
                    stats[2] += 1
                    if full:
                        stats[3] += 1


@jit_inline
def _raster_entry(
    p,
    full,
    r0,
    r1,
    c0,
    c1,
    dst,
    oy0,
    ox0,
    prim_kind,
    prim_e0,
    prim_e1,
    prim_moff,
    prim_win,
    edges,
    masks,
    ox,
    oy,
    use_table,
    table,
    R,
    inv_dd,
    skip,
    kb,
    part,
    stats,
    paint,
):
    """Primitive p over the pixel box [r0, r1) x [c0, c1) (``full``: it covers the box), written to ``dst``: a
    mask buffer at (oy0, ox0), or the canvas in colour ``paint`` (halfplane.write_pixel)."""
    n = len(ox)
    if full:
        fm = np.uint64(0xFFFFFFFFFFFFFFFF) >> np.uint64(64 - n)
        for i in range(r0, r1):
            write_span(dst, oy0, ox0, paint, i, c0, c1, fm)
    elif prim_kind[p] == KIND_DISC:
        raster_disc(edges, prim_e0[p], r0, r1, c0, c1, dst, oy0, ox0, ox, oy, stats, paint)
    elif prim_kind[p] == KIND_MASK:
        top, left, w = prim_win[p, 0], prim_win[p, 1], prim_win[p, 3]
        base = prim_moff[p]
        for i in range(r0, r1):
            o = base + (i - top) * w - left
            for j in range(c0, c1):
                m = np.uint64(masks[o + j])
                if m != np.uint64(0):
                    write_pixel(dst, oy0, ox0, paint, i, j, m)
    else:
        raster_prim(
            edges,
            prim_e0[p],
            prim_e1[p],
            r0,
            r1,
            c0,
            c1,
            dst,
            oy0,
            ox0,
            ox,
            oy,
            use_table,
            table,
            R,
            inv_dd,
            skip,
            kb,
            part,
            stats,
            paint,
        )


@jit
def render_union(
    W,
    H,
    T,
    t0,
    t1,
    tile_start,
    entry_prim,
    entry_full,
    prim_kind,
    prim_e0,
    prim_e1,
    bbox,
    prim_moff,
    prim_win,
    edges,
    masks,
    ox,
    oy,
    use_table,
    table,
    R,
    inv_dd,
    skip,
    out,
    stats,
    kb,
    part,
):
    """out (H, W) uint64 |= the masks of every primitive binned to tiles [t0, t1)."""
    ntx = (W + T - 1) // T
    for t in range(t0, t1):
        s0, s1 = tile_start[t], tile_start[t + 1]
        if s0 == s1:
            continue
        stats[1] += 1
        ty0 = (t // ntx) * T
        tx0 = (t % ntx) * T
        for k in range(s0, s1):
            p = entry_prim[k]
            r0, r1 = max(bbox[p, 0], ty0), min(bbox[p, 1], ty0 + T)
            c0, c1 = max(bbox[p, 2], tx0), min(bbox[p, 3], tx0 + T)
            _raster_entry(
                p,
                entry_full[k],
                r0,
                r1,
                c0,
                c1,
                out,
                0,
                0,
                prim_kind,
                prim_e0,
                prim_e1,
                prim_moff,
                prim_win,
                edges,
                masks,
                ox,
                oy,
                use_table,
                table,
                R,
                inv_dd,
                skip,
                kb,
                part,
                stats,
                (),
            )


@jit_inline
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


@jit_inline
def _covering(k, k2, step, entry_prim, entry_full, bbox, r0, r1, c0, c1):
    """The first entry of the run k..k2 (direction step) whose primitive fully covers the box, or -1."""
    while k != k2:
        p = entry_prim[k]
        if entry_full[k] and bbox[p, 0] <= r0 and bbox[p, 1] >= r1 and bbox[p, 2] <= c0 and bbox[p, 3] >= c1:
            return k
        k += step
    return -1


@jit_inline
def _group_masks(
    k,
    k2,
    step,
    gbox,
    ty0,
    tx0,
    buf,
    full,
    entry_prim,
    entry_full,
    prim_kind,
    prim_e0,
    prim_e1,
    bbox,
    prim_moff,
    prim_win,
    edges,
    masks,
    ox,
    oy,
    use_table,
    table,
    R,
    inv_dd,
    skip,
    kb,
    part,
    stats,
):
    """buf over the group box gbox = (r0, r1, c0, c1) = the union of the masks of entries k..k2 (direction
    step) of one shape. (Under 30 arguments: CPython passes more as *args, which numba cannot inline.)"""
    gr0, gr1, gc0, gc1 = gbox
    fm = np.uint64(0) if _covering(k, k2, step, entry_prim, entry_full, bbox, gr0, gr1, gc0, gc1) < 0 else full
    for i in range(gr0, gr1):
        for j in range(gc0, gc1):
            buf[i - ty0, j - tx0] = fm
    if fm != np.uint64(0):  # one primitive covers the group's box: the union is full
        stats[5] += (gr1 - gr0) * (gc1 - gc0)
        return
    T = buf.shape[0]
    for kk in range(k, k2, step):
        p = entry_prim[kk]
        r0, r1 = max(bbox[p, 0], ty0), min(bbox[p, 1], ty0 + T)
        c0, c1 = max(bbox[p, 2], tx0), min(bbox[p, 3], tx0 + T)
        _raster_entry(
            p,
            entry_full[kk],
            r0,
            r1,
            c0,
            c1,
            buf,
            ty0,
            tx0,
            prim_kind,
            prim_e0,
            prim_e1,
            prim_moff,
            prim_win,
            edges,
            masks,
            ox,
            oy,
            use_table,
            table,
            R,
            inv_dd,
            skip,
            kb,
            part,
            stats,
            (),
        )


@jit_inline
def _composite_buf(buf, ty0, tx0, r0, r1, c0, c1, canvas, rgba):
    """Source-over of the masks in buf over a pixel box: coverage popcount / N times the colour."""
    for i in range(r0, r1):
        for j in range(c0, c1):
            m = buf[i - ty0, j - tx0]
            if m != np.uint64(0):
                over_premul(canvas, i, j, popcount64(m) * rgba[4], rgba)


@jit
def render_over(
    W,
    H,
    T,
    t0,
    t1,
    tile_start,
    entry_prim,
    entry_full,
    prim_shape,
    prim_kind,
    prim_e0,
    prim_e1,
    bbox,
    prim_moff,
    prim_win,
    edges,
    masks,
    shape_rgba,
    ox,
    oy,
    use_table,
    table,
    R,
    inv_dd,
    skip,
    canvas,
    stats,
    kb,
    part,
):
    """Source-over: each shape's coverage times its colour, in drawing order, onto the premultiplied canvas
    (tiles [t0, t1)). Shapes before the last opaque one covering the whole tile are hidden: skipped."""
    n = len(ox)
    full = np.uint64(0xFFFFFFFFFFFFFFFF) >> np.uint64(64 - n)
    ntx = (W + T - 1) // T
    buf = np.zeros((T, T), np.uint64)
    rgba = np.zeros(5)
    rgba[4] = 1.0 / n
    for t in range(t0, t1):
        s0, s1 = tile_start[t], tile_start[t + 1]
        if s0 == s1:
            continue
        stats[1] += 1
        ty0 = (t // ntx) * T
        tx0 = (t % ntx) * T
        k = s0
        if skip:  # the last opaque shape covering the whole tile hides everything before it
            ty1, tx1 = min(ty0 + T, H), min(tx0 + T, W)
            for kk in range(s1 - 1, s0 - 1, -1):
                p = entry_prim[kk]
                if (
                    entry_full[kk]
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
                        stats[6] += 1
                    break
        while k < s1:
            s = prim_shape[entry_prim[k]]
            k2, gr0, gr1, gc0, gc1 = _group(k, s1, 1, entry_prim, prim_shape, bbox, ty0, tx0, T)
            a = shape_rgba[s, 3]
            rgba[0], rgba[1], rgba[2], rgba[3] = shape_rgba[s, 0] * a, shape_rgba[s, 1] * a, shape_rgba[s, 2] * a, a
            if a > 0.0 and k2 == k + 1:  # one primitive: composite as it is rasterized, no mask buffer
                p = entry_prim[k]
                r0, r1 = max(bbox[p, 0], ty0), min(bbox[p, 1], ty0 + T)
                c0, c1 = max(bbox[p, 2], tx0), min(bbox[p, 3], tx0 + T)
                _raster_entry(
                    p,
                    entry_full[k],
                    r0,
                    r1,
                    c0,
                    c1,
                    canvas,
                    0,
                    0,
                    prim_kind,
                    prim_e0,
                    prim_e1,
                    prim_moff,
                    prim_win,
                    edges,
                    masks,
                    ox,
                    oy,
                    use_table,
                    table,
                    R,
                    inv_dd,
                    skip,
                    kb,
                    part,
                    stats,
                    rgba,
                )
            elif a > 0.0:
                _group_masks(
                    k,
                    k2,
                    1,
                    (gr0, gr1, gc0, gc1),
                    ty0,
                    tx0,
                    buf,
                    full,
                    entry_prim,
                    entry_full,
                    prim_kind,
                    prim_e0,
                    prim_e1,
                    bbox,
                    prim_moff,
                    prim_win,
                    edges,
                    masks,
                    ox,
                    oy,
                    use_table,
                    table,
                    R,
                    inv_dd,
                    skip,
                    kb,
                    part,
                    stats,
                )
                _composite_buf(buf, ty0, tx0, gr0, gr1, gc0, gc1, canvas, rgba)
            k = k2


@jit
def render_samples(
    W,
    H,
    T,
    t0,
    t1,
    tile_start,
    entry_prim,
    entry_full,
    prim_shape,
    prim_kind,
    prim_e0,
    prim_e1,
    bbox,
    prim_moff,
    prim_win,
    edges,
    masks,
    shape_rgba,
    ox,
    oy,
    use_table,
    table,
    R,
    inv_dd,
    skip,
    canvas,
    stats,
    kb,
    part,
):
    """Per-sample colours, front to back (tiles [t0, t1)); opaque samples are final and fully opaque tiles
    cull what is behind.

    The canvas holds the (premultiplied) background on entry; each touched
    pixel becomes the mean over its samples of (sample colour, then background
    under it).
    """
    n = len(ox)
    full = np.uint64(0xFFFFFFFFFFFFFFFF) >> np.uint64(64 - n)
    inv_n = 1.0 / n
    ntx = (W + T - 1) // T
    buf = np.zeros((T, T), np.uint64)
    done = np.zeros((T, T), np.uint64)
    acc = np.zeros((T, T, n, 4), np.float32)
    for t in range(t0, t1):
        s0, s1 = tile_start[t], tile_start[t + 1]
        if s0 == s1:
            continue
        stats[1] += 1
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
                        stats[6] += 1
                    k -= 1
                break
            s = prim_shape[entry_prim[k]]
            k2, gr0, gr1, gc0, gc1 = _group(k, s0 - 1, -1, entry_prim, prim_shape, bbox, ty0, tx0, T)
            a = shape_rgba[s, 3]
            hidden = True
            for i in range(gr0, gr1):
                for j in range(gc0, gc1):
                    if done[i - ty0, j - tx0] != full:
                        hidden = False
            if hidden or a <= 0.0:
                if hidden:
                    stats[6] += 1
                k = k2
                continue
            # The group's union written out here, not through _group_masks as render_over does: through the
            # helper this kernel measured 5-10% slower (ratio of minima 1.10 over 12 interleaved runs of 10k
            # triangles), written out 0.97 against the previous kernel.
            fm = np.uint64(0) if _covering(k, k2, -1, entry_prim, entry_full, bbox, gr0, gr1, gc0, gc1) < 0 else full
            for i in range(gr0, gr1):
                for j in range(gc0, gc1):
                    buf[i - ty0, j - tx0] = fm
            for kk in range(k, k2, -1):
                if fm != np.uint64(0):  # one primitive covers the group's box: the union is full
                    stats[5] += (gr1 - gr0) * (gc1 - gc0)
                    break
                p = entry_prim[kk]
                r0, r1 = max(bbox[p, 0], ty0), min(bbox[p, 1], ty0 + T)
                c0, c1 = max(bbox[p, 2], tx0), min(bbox[p, 3], tx0 + T)
                _raster_entry(
                    p,
                    entry_full[kk],
                    r0,
                    r1,
                    c0,
                    c1,
                    buf,
                    ty0,
                    tx0,
                    prim_kind,
                    prim_e0,
                    prim_e1,
                    prim_moff,
                    prim_win,
                    edges,
                    masks,
                    ox,
                    oy,
                    use_table,
                    table,
                    R,
                    inv_dd,
                    skip,
                    kb,
                    part,
                    stats,
                    (),
                )
            pr, pg, pb = shape_rgba[s, 0] * a, shape_rgba[s, 1] * a, shape_rgba[s, 2] * a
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
                            sa[0] += f * pr
                            sa[1] += f * pg
                            sa[2] += f * pb
                            sa[3] = 1.0 if opaque else sa[3] + f * a
                            stats[8] += 1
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
