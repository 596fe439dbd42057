"""Edge-flag fill: line segments -> per-pixel sample masks (even-odd XOR fill, non-zero counters).

Sample rows ("sub-scanlines"): row k of the canvas lies at y = (k + 0.5) / N;
pixel row i holds k = i*N .. i*N + N - 1 and each has exactly one sample per
pixel (bit sub_bit[j], at x offset sub_xoff[j], j = k mod N).

An edge, ordered top (ya) to bottom (yb), crosses sample row y when
ya <= y < yb (half-open, so a vertex shared by two edges counts once and a
horizontal edge never). It crosses at

    xi = xa + (y - ya) * slope,   slope = (xb - xa) / (yb - ya)

and flags the first sample at or right of xi: column p = ceil(xi - xoff).
A sample exactly on an edge therefore counts the edge as lying to its left:
it belongs to the shape whose interior is on the +x side of the edge (and to
the shape below a horizontal edge). Two paths sharing an edge compute the same
xi (the ordering makes the arithmetic identical) and never both claim a sample.

Clipping: sample rows are clamped to the canvas before looping, xi is clamped
to [-1, W + 1] (a crossing left of the canvas flags column 0, where its winding
still counts; right of the canvas it flags nothing). The clamp also makes
ceil(xi - xoff) exact: for |xi| <= W + 1 < 2^16 the subtraction of two floats
whose exact difference is an integer is exact, so ties are decided exactly.

Many shapes are filled in one call ("batch"): shape g has its own segments
segs[seg_off[g]:seg_off[g+1]] and its own (heights[g], widths[g]) mask image
at out[mask_off[g]:], row-major.
"""

import math

import numpy as np

from .. import config
from ._jit import jit

__all__ = ["fill_evenodd", "fill_nonzero", "MAX_SLOPE"]

#: Slopes are clamped to this magnitude so (y - ya) * slope is never 0 * inf.
MAX_SLOPE = 1e300

#: Winding counters (int32) alive at once in fill_nonzero: bands of rows are sized to fit.
NONZERO_COUNTERS = config.NONZERO_COUNTERS


@jit
def _edge_rows(ya, yb, N, H):
    """First and one-past-last sample row (canvas-clamped) with ya <= (k + 0.5) / N < yb."""
    k0 = min(max(math.ceil(ya * N - 0.5), 0.0), float(H * N))
    k1 = min(max(math.ceil(yb * N - 0.5), 0.0), float(H * N))
    return int(k0), int(k1)


@jit
def _crossings(xa, ya, xb, yb, k0, k1, W, sub_xoff, cols):
    """Flag columns of the edge's crossings with sample rows k0..k1-1 into ``cols`` (W where none).

    Edges inside [0, W - 1] in x (every glyph edge, thanks to the raster
    border) take the loop without clamps; the others clamp xi to [-1, W + 1].
    """
    N = sub_xoff.size
    inv_n = 1.0 / N
    slope = min(max((xb - xa) / (yb - ya), -MAX_SLOPE), MAX_SLOPE)
    j = k0 % N
    if min(xa, xb) >= 0.0 and max(xa, xb) <= W - 1.0:
        for t in range(k1 - k0):
            xi = xa + ((k0 + t + 0.5) * inv_n - ya) * slope
            cols[t] = int(math.ceil(xi - sub_xoff[j]))
            j += 1
            if j == N:
                j = 0
    else:
        wf = float(W)
        for t in range(k1 - k0):
            xi = xa + ((k0 + t + 0.5) * inv_n - ya) * slope
            xi = min(max(xi, -1.0), wf + 1.0)
            p = int(math.ceil(xi - sub_xoff[j]))
            cols[t] = W if p >= W else max(p, 0)
            j += 1
            if j == N:
                j = 0


@jit
def _span(xa, xb, W):
    """Columns [lo, hi] the edge's flags can land in (column 0 for crossings left of the canvas)."""
    lo = min(max(math.floor(min(xa, xb)), 0.0), W - 1.0)
    hi = min(max(math.ceil(max(xa, xb)), 0.0), W - 1.0)
    return int(lo), int(hi)


@jit
def _scratch(heights, widths, segs, seg_off, N):
    hmax = wmax = kmax = 0
    for g in range(heights.size):
        hmax = max(hmax, heights[g])
        wmax = max(wmax, widths[g])
    for e in range(segs.shape[0]):
        kmax = max(kmax, int(min(abs(segs[e, 3] - segs[e, 1]) * N + 2.0, float(hmax * N + 2))))
    return hmax, wmax, np.empty(kmax + 1, np.int64)


@jit
def fill_evenodd(segs, seg_off, heights, widths, mask_off, out, sub_bit, sub_xoff):
    """Even-odd fill: XOR one flag bit per crossing, then a running XOR along each row.

    The running XOR over whole masks fills all N sample rows of a pixel row in
    one sweep (the Amiga blitter fill, bit-parallel). Only the columns between
    a row's first and last possible flag are swept; past them the accumulator
    is constant (0 unless an edge lies right of the canvas).
    """
    N = sub_bit.size
    zero = sub_bit[0] ^ sub_bit[0]
    hmax, wmax, cols = _scratch(heights, widths, segs, seg_off, N)
    rmin = np.empty(hmax, np.int64)
    rmax = np.empty(hmax, np.int64)
    for g in range(heights.size):
        H, W = heights[g], widths[g]
        base = mask_off[g]
        rmin[:H] = W
        rmax[:H] = -1
        for e in range(seg_off[g], seg_off[g + 1]):
            x0, y0, x1, y1 = segs[e, 0], segs[e, 1], segs[e, 2], segs[e, 3]
            if y0 == y1:
                continue
            if y0 < y1:
                xa, ya, xb, yb = x0, y0, x1, y1
            else:
                xa, ya, xb, yb = x1, y1, x0, y0
            k0, k1 = _edge_rows(ya, yb, N, H)
            if k0 >= k1:
                continue
            _crossings(xa, ya, xb, yb, k0, k1, W, sub_xoff, cols)
            lo, hi = _span(xa, xb, W)
            for row in range(k0 // N, (k1 - 1) // N + 1):
                rmin[row] = min(rmin[row], lo)
                rmax[row] = max(rmax[row], hi)
            j = k0 % N
            rb = base + (k0 // N) * W
            for t in range(k1 - k0):
                p = cols[t]
                if p < W:
                    out[rb + p] ^= sub_bit[j]
                j += 1
                if j == N:
                    j = 0
                    rb += W
        for row in range(H):
            if rmax[row] < 0:
                continue
            acc = zero
            r0 = base + row * W
            for p in range(r0 + rmin[row], r0 + rmax[row] + 1):
                acc ^= out[p]
                out[p] = acc
            if acc != zero:
                for p in range(r0 + rmax[row] + 1, r0 + W):
                    out[p] = acc


@jit
def fill_nonzero(segs, seg_off, heights, widths, mask_off, out, sub_bit, sub_xoff):
    """Non-zero fill: signed per-sample winding counters, summed along each row.

    Counters live for a band of pixel rows at a time (the whole shape when
    band x width x N counters fit config's budget, as for any glyph), so each
    edge is visited once per band. The sweep touches a column's counters only
    where that column has a flag (``dirty`` holds which sample rows changed);
    elsewhere the previous mask is copied, so interior spans are whole masks.
    """
    N = sub_bit.size
    zero = sub_bit[0] ^ sub_bit[0]
    hmax, wmax, cols = _scratch(heights, widths, segs, seg_off, N)
    band = max(1, min(hmax, NONZERO_COUNTERS // max(1, wmax * N)))
    counts = np.zeros(band * wmax * N, np.int32)
    dirty = np.zeros(band * wmax, sub_bit.dtype)
    rmin = np.empty(band, np.int64)
    rmax = np.empty(band, np.int64)
    wind = np.zeros(N, np.int32)
    for g in range(heights.size):
        H, W = heights[g], widths[g]
        base = mask_off[g]
        for b0 in range(0, H, band):
            b1 = min(H, b0 + band)
            rmin[:] = W
            rmax[:] = -1
            for e in range(seg_off[g], seg_off[g + 1]):
                x0, y0, x1, y1 = segs[e, 0], segs[e, 1], segs[e, 2], segs[e, 3]
                if y0 == y1:
                    continue
                if y0 < y1:
                    xa, ya, xb, yb, d = x0, y0, x1, y1, 1
                else:
                    xa, ya, xb, yb, d = x1, y1, x0, y0, -1
                k0, k1 = _edge_rows(ya, yb, N, H)
                k0, k1 = max(k0, b0 * N), min(k1, b1 * N)
                if k0 >= k1:
                    continue
                _crossings(xa, ya, xb, yb, k0, k1, W, sub_xoff, cols)
                lo, hi = _span(xa, xb, W)
                for row in range(k0 // N - b0, (k1 - 1) // N - b0 + 1):
                    rmin[row] = min(rmin[row], lo)
                    rmax[row] = max(rmax[row], hi)
                j = k0 % N
                rb = (k0 // N - b0) * W
                for t in range(k1 - k0):
                    p = cols[t]
                    if p < W:
                        counts[(rb + p) * N + j] += d
                        dirty[rb + p] |= sub_bit[j]
                    j += 1
                    if j == N:
                        j = 0
                        rb += W
            for row in range(b1 - b0):
                if rmax[row] < 0:
                    continue
                wind[:] = 0
                acc = zero
                r0 = base + (b0 + row) * W
                rb = row * W
                for p in range(rmin[row], rmax[row] + 1):
                    dm = dirty[rb + p]
                    if dm != zero:
                        c0 = (rb + p) * N
                        for jj in range(N):
                            bit = sub_bit[jj]
                            if dm & bit:
                                wind[jj] += counts[c0 + jj]
                                counts[c0 + jj] = 0
                                if wind[jj] != 0:
                                    acc |= bit
                                else:
                                    acc &= ~bit
                        dirty[rb + p] = zero
                    out[r0 + p] = acc
                if acc != zero:
                    for p in range(r0 + rmax[row] + 1, r0 + W):
                        out[p] = acc
