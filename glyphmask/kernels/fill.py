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

from ._jit import jit

__all__ = ["fill_evenodd", "fill_nonzero", "MAX_SLOPE"]

#: Slopes are clamped to this magnitude so (y - ya) * slope is never 0 * inf.
MAX_SLOPE = 1e300


@jit
def _edge_rows(ya, yb, N, H):
    """First and one-past-last sample row (canvas-clamped) with ya <= (k + 0.5) / N < yb."""
    k0 = min(max(math.ceil(ya * N - 0.5), 0.0), float(H * N))
    k1 = min(max(math.ceil(yb * N - 0.5), 0.0), float(H * N))
    return int(k0), int(k1)


@jit
def fill_evenodd(segs, seg_off, heights, widths, mask_off, out, sub_bit, sub_xoff):
    """Even-odd fill: XOR one flag bit per crossing, then a running XOR along each row.

    The running XOR over whole masks fills all N sample rows of a pixel row in
    one sweep (the Amiga blitter fill, bit-parallel). Only the columns between
    a row's first and last flag are swept; past the last flag the accumulator
    is constant (0 unless an edge lies right of the canvas).
    """
    N = sub_bit.size
    inv_n = 1.0 / N
    zero = sub_bit[0] ^ sub_bit[0]
    hmax = 0
    for g in range(heights.size):
        hmax = max(hmax, heights[g])
    rmin = np.empty(hmax, np.int64)
    rmax = np.empty(hmax, np.int64)
    for g in range(heights.size):
        H, W = heights[g], widths[g]
        base = mask_off[g]
        wf = float(W)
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
            slope = min(max((xb - xa) / (yb - ya), -MAX_SLOPE), MAX_SLOPE)
            row = k0 // N
            j = k0 - row * N
            for k in range(k0, k1):
                xi = xa + ((k + 0.5) * inv_n - ya) * slope
                xi = min(max(xi, -1.0), wf + 1.0)
                p = int(math.ceil(xi - sub_xoff[j]))
                if p < W:
                    if p < 0:
                        p = 0
                    out[base + row * W + p] ^= sub_bit[j]
                    if p < rmin[row]:
                        rmin[row] = p
                    if p > rmax[row]:
                        rmax[row] = p
                j += 1
                if j == N:
                    j = 0
                    row += 1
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

    Crossings are bucketed by pixel row first (counting pass, then a filling
    pass), so only one row of counters (W x N int32) is alive at a time. The
    sweep touches a column's counters only where that column has a flag
    (``dirty`` holds which sample rows changed); elsewhere the previous mask is
    copied, so interior spans are whole masks.
    """
    N = sub_bit.size
    inv_n = 1.0 / N
    zero = sub_bit[0] ^ sub_bit[0]
    hmax = wmax = 0
    for g in range(heights.size):
        hmax = max(hmax, heights[g])
        wmax = max(wmax, widths[g])
    counts = np.zeros(wmax * N, np.int32)
    dirty = np.zeros(wmax, sub_bit.dtype)
    wind = np.zeros(N, np.int32)
    row_start = np.zeros(hmax + 1, np.int64)
    for g in range(heights.size):
        H, W = heights[g], widths[g]
        base = mask_off[g]
        wf = float(W)
        # Pass 1: crossings per pixel row.
        row_start[:H + 1] = 0
        for e in range(seg_off[g], seg_off[g + 1]):
            y0, y1 = segs[e, 1], segs[e, 3]
            if y0 == y1:
                continue
            k0, k1 = _edge_rows(min(y0, y1), max(y0, y1), N, H)
            if k0 >= k1:
                continue
            for row in range(k0 // N, (k1 - 1) // N + 1):
                row_start[row + 1] += min(k1, (row + 1) * N) - max(k0, row * N)
        for row in range(H):
            row_start[row + 1] += row_start[row]
        total = row_start[H]
        cols = np.empty(total, np.int32)
        subs = np.empty(total, np.int8)
        dirs = np.empty(total, np.int8)
        fill_at = row_start[:H].copy()
        # Pass 2: each crossing's column, sample row and direction.
        for e in range(seg_off[g], seg_off[g + 1]):
            x0, y0, x1, y1 = segs[e, 0], segs[e, 1], segs[e, 2], segs[e, 3]
            if y0 == y1:
                continue
            if y0 < y1:
                xa, ya, xb, yb, d = x0, y0, x1, y1, 1
            else:
                xa, ya, xb, yb, d = x1, y1, x0, y0, -1
            k0, k1 = _edge_rows(ya, yb, N, H)
            if k0 >= k1:
                continue
            slope = min(max((xb - xa) / (yb - ya), -MAX_SLOPE), MAX_SLOPE)
            row = k0 // N
            j = k0 - row * N
            for k in range(k0, k1):
                xi = xa + ((k + 0.5) * inv_n - ya) * slope
                xi = min(max(xi, -1.0), wf + 1.0)
                p = int(math.ceil(xi - sub_xoff[j]))
                t = fill_at[row]
                cols[t] = max(p, 0)
                subs[t] = j
                dirs[t] = d
                fill_at[row] = t + 1
                j += 1
                if j == N:
                    j = 0
                    row += 1
        # Pass 3: per row, accumulate counters, then sweep left to right.
        for row in range(H):
            t0, t1 = row_start[row], row_start[row + 1]
            if t0 == t1:
                continue
            lo, hi = W, -1
            for t in range(t0, t1):
                p = cols[t]
                if p >= W:
                    continue
                counts[p * N + subs[t]] += dirs[t]
                dirty[p] |= sub_bit[subs[t]]
                lo = min(lo, p)
                hi = max(hi, p)
            if hi < 0:
                continue
            wind[:] = 0
            acc = zero
            r0 = base + row * W
            for p in range(lo, hi + 1):
                dm = dirty[p]
                if dm != zero:
                    for jj in range(N):
                        bit = sub_bit[jj]
                        if dm & bit:
                            wind[jj] += counts[p * N + jj]
                            counts[p * N + jj] = 0
                            if wind[jj] != 0:
                                acc |= bit
                            else:
                                acc &= ~bit
                    dirty[p] = zero
                out[r0 + p] = acc
            if acc != zero:
                for p in range(r0 + hi + 1, r0 + W):
                    out[p] = acc
