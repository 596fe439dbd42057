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
columns (the ordering makes the arithmetic identical) and never both claim a sample.

Ties are decided exactly, as the half-plane masks decide them. xi is rounded,
so for an edge with every coordinate within config.HALFPLANE_NEAR (and a slope
below MAX_SLOPE) a crossing whose xi - xoff lies within TIE_EPS of an integer
is re-decided by the edge function at the sample, E = dx (y - ya) - dy (x - xa)
with (dx, dy) = (xb - xa, yb - ya): the column is the first whose sample has
E <= 0. For vertices on the 2^-8 grid (scene snapping) E is exact (as in
kernels/halfplane.py), so the fill and the half-plane masks agree bit for bit;
for other edges it is the rounded E, the same for every path sharing the edge.
E decreases along a sample row, so that column is well defined; everywhere
else the rounded xi is within TIE_EPS / 8 of E's zero and gives it unchanged.
Farther edges keep the rounded crossing.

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

import numba
import numpy as np
from numba.extending import overload

from .. import config
from ..flatten import _walk
from ._jit import jit

__all__ = [
    "EXACT_RANGE",
    "IWORK_HEAD",
    "MAX_SLOPE",
    "TIE_EPS",
    "WIND_LIMIT",
    "fill_evenodd",
    "fill_nonzero",
    "fill_paths",
    "lane_offsets",
]

#: Slopes are clamped to this magnitude so (y - ya) * slope is never 0 * inf.
MAX_SLOPE = 1e300

#: Winding counters (int32) alive at once in fill_nonzero: bands of rows are sized to fit.
NONZERO_COUNTERS = config.NONZERO_COUNTERS

#: Edges with every coordinate within this (px) decide ties by the edge function (see above).
EXACT_RANGE = config.HALFPLANE_NEAR
#: How close (px) xi - xoff must be to an integer for its column to be re-decided by the edge function.
#: Within EXACT_RANGE (2^16) and MAX_CANVAS_SIDE (2^15) the rounded xi and the zero of the rounded E lie
#: within 12 u (|xa| + |dx| + W + 2) < 2^-33 px of the exact crossing (u = 2^-53): 8x under this.
TIE_EPS = 2.0**-30
_TIE_LIM = 0.5 - TIE_EPS


@jit
def _exact_edge(xa, ya, xb, yb, slope):
    """Whether the edge's ties are decided by its edge function: near enough for E (and TIE_EPS) to hold."""
    return max(max(abs(xa), abs(xb)), max(abs(ya), abs(yb))) <= EXACT_RANGE and abs(slope) < MAX_SLOPE


@jit
def _tie_col(p, xoff, sy, xa, ya, dx, dy, W):
    """The column, clamped to [0, W], of the first sample of row sy with E <= 0, walked from column p.

    E(q) = dx (sy - ya) - dy ((q + xoff) - xa) does not increase with q (dy > 0, rounding is monotone),
    so the walk ends there; from a column TIE_EPS decided it takes at most one step.
    """
    a = dx * (sy - ya)
    p = min(max(p, 0), W)
    while p < W and a - dy * ((p + xoff) - xa) > 0.0:
        p += 1
    while p > 0 and a - dy * ((p - 1 + xoff) - xa) <= 0.0:
        p -= 1
    return p


def lane_offsets(sub_xoff: np.ndarray) -> np.ndarray:
    """(2, N) float64: each sample row's x offset (the pattern's sub_xoff) and y offset (j + 0.5) / N."""
    n = len(sub_xoff)
    return np.stack([np.asarray(sub_xoff, np.float64), (np.arange(n) + 0.5) / n])


@jit
def _edge_rows(ya, yb, N, H):
    """First and one-past-last sample row (canvas-clamped) with ya <= (k + 0.5) / N < yb.

    Clamped in floating point before ceil converts to int64, so |y| up to 1e300 cannot overflow.
    """
    top = float(H * N)
    k0 = math.ceil(min(max(ya * N - 0.5, -1.0), top))
    k1 = math.ceil(min(max(yb * N - 0.5, -1.0), top))
    return max(k0, 0), max(k1, 0)


@jit
def _edge_band(x0, y0, x1, y1, N, H, b0, b1):
    """Segment (x0, y0) -> (x1, y1) ordered top to bottom, with the sample rows of pixel rows [b0, b1) it
    crosses: (xa, ya, xb, yb, d, k0, k1), d = +1 for a downward segment and -1 for an upward one; k0 >= k1
    when it crosses none there (a horizontal segment crosses none)."""
    if y0 < y1:
        xa, ya, xb, yb, d = x0, y0, x1, y1, 1
    else:
        xa, ya, xb, yb, d = x1, y1, x0, y0, -1
    if y0 == y1:
        return xa, ya, xb, yb, d, 0, 0
    k0, k1 = _edge_rows(ya, yb, N, H)
    return xa, ya, xb, yb, d, max(k0, b0 * N), min(k1, b1 * N)


@jit
def _crossings(xa, ya, xb, yb, k0, k1, W, sub_xoff, cols):
    """Flag columns of the edge's crossings with sample rows k0..k1-1 into ``cols`` (W where none).

    Edges inside [0, W - 1] in x (every glyph edge, thanks to the raster
    border) take the loop without clamps; the others clamp xi to [-1, W + 1].
    """
    N = sub_xoff.size
    inv_n = 1.0 / N
    dx, dy = xb - xa, yb - ya
    slope = min(max(dx / dy, -MAX_SLOPE), MAX_SLOPE)
    exact = _exact_edge(xa, ya, xb, yb, slope)
    j = k0 % N
    if min(xa, xb) >= 0.0 and max(xa, xb) <= W - 1.0:
        for t in range(k1 - k0):
            sy = (k0 + t + 0.5) * inv_n
            u = xa + (sy - ya) * slope - sub_xoff[j]
            c = np.ceil(u)  # a float: c - u stays in vector registers
            p = int(c)
            if exact and abs(c - u - 0.5) > _TIE_LIM:
                p = _tie_col(p, sub_xoff[j], sy, xa, ya, dx, dy, W)
            cols[t] = p
            j += 1
            if j == N:
                j = 0
    else:
        wf = float(W)
        for t in range(k1 - k0):
            sy = (k0 + t + 0.5) * inv_n
            xi = xa + (sy - ya) * slope
            xi = min(max(xi, -1.0), wf + 1.0)
            u = xi - sub_xoff[j]
            c = np.ceil(u)  # a float: c - u stays in vector registers
            p = int(c)
            if exact and abs(c - u - 0.5) > _TIE_LIM:
                p = _tie_col(p, sub_xoff[j], sy, xa, ya, dx, dy, W)
            cols[t] = W if p >= W else max(p, 0)
            j += 1
            if j == N:
                j = 0


@jit
def _span(xa, xb, W):
    """Columns [lo, hi] the edge's flags can land in (column 0 for crossings left of the canvas)."""
    lo = math.floor(min(max(min(xa, xb), 0.0), W - 1.0))
    hi = math.ceil(min(max(max(xa, xb), 0.0), W - 1.0))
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
            xa, ya, xb, yb, _, k0, k1 = _edge_band(segs[e, 0], segs[e, 1], segs[e, 2], segs[e, 3], N, H, 0, H)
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
                xa, ya, xb, yb, d, k0, k1 = _edge_band(segs[e, 0], segs[e, 1], segs[e, 2], segs[e, 3], N, H, b0, b1)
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


# -- row kernels ---------------------------------------------------------------------------------------
#
# The same crossings and flags as above, deposited a pixel row at a time. Per edge and pixel row, the
# columns of all N lanes (sample rows) are computed in one fixed-length, branch-free loop, each from
# the very expression ``_crossings`` uses, so ties are decided identically; lanes the edge does not
# cross are computed too and masked off by the row's lane mask. Columns are not monotone along an
# edge (each sample row has its own x offset) but each is ceil(xi) or one less, and ceil(xi) is
# monotone, so the two end crossings bound the row's columns. With 16 samples, when they fit in four
# columns, the flags are gathered into one 64-bit word (four columns of 16 bits) and applied once per
# pixel instead of one read-modify-write of the same pixel per crossing; with 64 samples each
# column's mask is gathered by one more branch-free pass; wider rows (shallow edges) walk their
# crossings in runs of equal column. A vertical edge flags the same columns on every row: its two
# masks are computed once, and each row costs O(1).
#
# Non-zero keeps winding deltas modulo 16 bit-sliced: four planes per pixel (plane b holds bit b of
# every sample's 4-bit counter), added with ripple-carry logic. That is exact while no sample row
# meets more than 15 edges (|winding| <= 15, so 0 mod 16 means 0); ``_wind_bound_ok`` checks it per
# shape and the caller sends a shape above it to ``fill_nonzero``.
#
# These kernels are compiled without numba's reference counting (NRT): nothing in them allocates,
# the caller passes every scratch array, and array views cost no atomic increments in the loops.

# _nrt (a numba option) and jit_options["cache"] below: numba takes them, its stubs omit them.
jit_nofree = numba.njit(nogil=True, cache=True, _nrt=False, error_model="numpy")  # type: ignore[call-overload]

#: Columns one gather handles (a 64-bit word holds four 16-sample columns); wider rows walk runs.
SPAN_WORDS = 4
#: Non-zero counters are 4 bits: exact up to this many edges on one sample row.
WIND_LIMIT = 15


def _lanes(sub_bit):
    """The sample count N of a pattern, as a compile-time constant (so lane loops have fixed length)."""
    return sub_bit.size


@overload(_lanes, jit_options={"cache": True})  # type: ignore[typeddict-unknown-key]
def _lanes_const(sub_bit):
    n = sub_bit.dtype.bitwidth
    return lambda sub_bit: n


@jit_nofree
def _put(out, delta, idx, m, d, evenodd):
    """Apply one column's flag mask: XOR (even-odd) or add d = +-1 to its samples' counters mod 16."""
    if evenodd:
        out[idx] ^= m
        return
    q = 4 * idx
    c = m
    if d > 0:  # increment: carry ripples up the planes
        for b in range(3):
            t = delta[q + b] & c
            delta[q + b] ^= c
            c = t
        delta[q + 3] ^= c
    else:  # decrement: borrow ripples up
        for b in range(3):
            t = ~delta[q + b] & c
            delta[q + b] ^= c
            c = t
        delta[q + 3] ^= c


@jit_nofree
def _runs(out, delta, cols, j0, j1, rb, W, sub_bit, d, evenodd):
    """Deposit lanes j0..j1-1 of a row whose columns spread wide: one mask per run of equal column."""
    prev = cols[j0]
    m = sub_bit[0] ^ sub_bit[0]
    for j in range(j0, j1):
        p = cols[j]
        if p != prev:
            if prev < W:
                _put(out, delta, rb + prev, m, d, evenodd)
            m ^= m
            prev = p
        m |= sub_bit[j]
    if prev < W:
        _put(out, delta, rb + prev, m, d, evenodd)


@jit_nofree
def _ties(cols, j0, j1, y0, inv_n, xa, ya, dx, dy, sub_xoff, W):
    """Lanes j0..j1-1 (sample rows (y0 + j) / N) re-decided by the edge function; their (min, max) column."""
    lo = W + 2
    hi = -1
    for j in range(j0, j1):
        p = _tie_col(cols[j], sub_xoff[j], (y0 + j) * inv_n, xa, ya, dx, dy, W)
        cols[j] = p
        lo = min(lo, p)
        hi = max(hi, p)
    return lo, hi


@jit_nofree
def _wind_bound_ok(segs, n_seg, H, N, rowcount):
    """True when no sample row of the canvas meets more than WIND_LIMIT edges (a difference array).

    First a bound in one pass over the segments: a connected run of segments that all go down (or all up;
    horizontal ones between them cross nothing) meets a sample row at most once, as the rows an edge
    crosses are half-open. A shape of at most WIND_LIMIT such runs (an 'o' has 4) needs no counting.
    """
    if n_seg <= WIND_LIMIT:
        return True
    runs = 0
    sign = 0
    px, py = math.nan, math.nan  # the previous segment's end (NaN: none)
    for e in range(n_seg):
        x0, y0, x1, y1 = segs[e, 0], segs[e, 1], segs[e, 2], segs[e, 3]
        if x0 != px or y0 != py:  # a new contour: a new run
            sign = 0
        s = 1 if y1 > y0 else (-1 if y1 < y0 else sign)
        runs += s != sign
        sign = s
        px, py = x1, y1
    if runs <= WIND_LIMIT:
        return True
    rowcount[: H * N + 1] = 0
    for e in range(n_seg):
        y0, y1 = segs[e, 1], segs[e, 3]
        if y0 == y1:
            continue
        k0, k1 = _edge_rows(min(y0, y1), max(y0, y1), N, H)
        if k0 < k1:
            rowcount[k0] += 1
            rowcount[k1] -= 1
    run = 0
    for k in range(H * N):
        run += rowcount[k]
        if run > WIND_LIMIT:
            return False
    return True


@jit_nofree
def _fill_one(segs, n_seg, H, W, out, base, sub_bit, sub_xoff, sub_y, prefix, evenodd, delta, rmin, rmax, cols):
    """Fill one shape (segments segs[:n_seg]) into out[base:base + H * W]; ``out`` there must be zero.

    sub_y[j] = (j + 0.5) / N: a table, so the lane loops convert no lane index to a float.

    Non-zero shapes are processed in bands of rows whose deltas fit ``delta`` (4 words per pixel).
    """
    N = _lanes(sub_bit)
    n_lanes = sub_bit.size  # N for the helpers: the literal would compile a copy of each per sample count
    zero = sub_bit[0] ^ sub_bit[0]
    inv_n = 1.0 / N
    wf = float(W)
    band = H if evenodd else max(1, min(H, delta.size // (4 * W)))
    for b0 in range(0, H, band):
        b1 = min(H, b0 + band)
        rmin[: b1 - b0] = W
        rmax[: b1 - b0] = -1
        for e in range(n_seg):
            xa, ya, xb, yb, d, k0, k1 = _edge_band(segs[e, 0], segs[e, 1], segs[e, 2], segs[e, 3], n_lanes, H, b0, b1)
            if k0 >= k1:
                continue
            dx, dy = xb - xa, yb - ya
            slope = min(max(dx / dy, -MAX_SLOPE), MAX_SLOPE)
            exact = _exact_edge(xa, ya, xb, yb, slope)
            vertical = xa == xb
            vlo = 0
            vm_lo = zero
            if vertical:  # the same column per sample row on every pixel row
                xi = min(max(xa, -1.0), wf + 1.0)
                tie = 0
                for j in range(N):
                    u = xi - sub_xoff[j]
                    c = np.ceil(u)  # a float: c - u stays in vector registers
                    cols[j] = max(int(c), 0)
                    tie |= abs(c - u - 0.5) > _TIE_LIM
                if tie and exact:  # E = -dy (x - xa) does not depend on the row
                    _ties(cols, np.int64(0), n_lanes, 0.5, inv_n, xa, ya, dx, dy, sub_xoff, W)
                vlo = cols[0]
                for j in range(N):
                    vlo = min(vlo, cols[j])
                for j in range(N):
                    vm_lo |= sub_bit[j] if cols[j] == vlo else zero
            for r in range(k0 // N, (k1 - 1) // N + 1):
                j0 = max(k0 - r * N, 0)
                j1 = min(k1 - r * N, N)
                rowm = prefix[j1] & ~prefix[j0]  # this edge's sample rows within pixel row r
                rb = base + r * W if evenodd else (r - b0) * W
                rr = r - b0
                if vertical:
                    mlo = rowm & vm_lo
                    mhi = rowm & ~vm_lo
                    if mlo != zero and vlo < W:
                        _put(out, delta, rb + vlo, mlo, d, evenodd)
                    if mhi != zero and vlo + 1 < W:
                        _put(out, delta, rb + vlo + 1, mhi, d, evenodd)
                    rmin[rr] = min(rmin[rr], min(vlo, W - 1))
                    rmax[rr] = max(rmax[rr], min(vlo + 1, W - 1))
                    continue
                # All N lanes, branch-free (it vectorises); lanes outside [j0, j1) are computed too,
                # kept out of the column range, and masked off by rowm. Clamping xi to [-1, W + 1]
                # changes no lane of an edge inside the canvas (and is the clamp for the others).
                yr = float(r * N) + 0.5
                rf = float(r)  # rf + sub_y[j] == (yr + j) * inv_n: both exact
                if N == 16:
                    tie = 0
                    for j in range(sub_bit.size):
                        xi = xa + ((rf + sub_y[j]) - ya) * slope
                        xi = min(max(xi, -1.0), wf + 1.0)
                        u = xi - sub_xoff[j]
                        c = np.ceil(u)  # a float: c - u stays in vector registers
                        cols[j] = max(int(c), 0)
                        tie |= abs(c - u - 0.5) > _TIE_LIM
                    if tie and exact:  # a crossing near a sample: its row's lanes by the edge function
                        plo, phi = _ties(cols, j0, j1, yr, inv_n, xa, ya, dx, dy, sub_xoff, W)
                    else:
                        # ceil(xi) is monotone along the edge and each column is ceil(xi) or one less,
                        # so the end crossings bound every crossing of the row to within one column.
                        pa, pb = cols[j0], cols[j1 - 1]
                        plo = max(min(pa, pb) - 1, 0)
                        phi = max(pa, pb) + 1
                    top = min(phi, W - 1)
                    if phi - plo < SPAN_WORDS:  # one 64-bit word: four columns of 16 flag bits
                        word = np.uint64(0)
                        for j in range(sub_bit.size):  # a run-time trip count: LLVM vectorises it
                            # Lanes off the edge may lie outside the window: the unsigned clamp keeps
                            # their shift in range, and rowm masks their bits off below.
                            sh = min(np.uint64(cols[j] - plo), np.uint64(3)) << np.uint64(4)
                            word |= np.uint64(sub_bit[j]) << sh
                        word &= np.uint64(rowm) * np.uint64(0x0001000100010001)
                        for c in range(top - plo + 1):
                            m = (word >> np.uint64(16 * c)) & np.uint64(0xFFFF)
                            if m != 0:
                                _put(out, delta, rb + plo + c, m, d, evenodd)
                    else:
                        _runs(out, delta, cols, j0, j1, rb, W, sub_bit, d, evenodd)
                else:
                    plo = W + 2
                    phi = -1
                    tie = 0
                    for j in range(N):
                        xi = xa + ((rf + sub_y[j]) - ya) * slope
                        xi = min(max(xi, -1.0), wf + 1.0)
                        u = xi - sub_xoff[j]
                        c = np.ceil(u)  # a float: c - u stays in vector registers
                        p = max(int(c), 0)
                        cols[j] = p
                        live = j0 <= j and j < j1
                        plo = min(plo, p if live else W + 2)
                        phi = max(phi, p if live else -1)
                        tie |= abs(c - u - 0.5) > _TIE_LIM
                    if tie and exact:
                        plo, phi = _ties(cols, j0, j1, yr, inv_n, xa, ya, dx, dy, sub_xoff, W)
                    top = min(phi, W - 1)
                    if phi - plo < SPAN_WORDS:
                        for c in range(plo, top + 1):
                            m = zero
                            for j in range(N):
                                m |= sub_bit[j] if cols[j] == c else zero
                            m &= rowm
                            if m != zero:
                                _put(out, delta, rb + c, m, d, evenodd)
                    else:  # a shallow edge: walk its crossings in runs of equal column
                        _runs(out, delta, cols, j0, j1, rb, W, sub_bit, d, evenodd)
                rmin[rr] = min(rmin[rr], plo)
                rmax[rr] = max(rmax[rr], top)
        for rr in range(b1 - b0):
            if rmax[rr] < 0:
                continue
            r0 = base + (b0 + rr) * W
            if evenodd:
                acc = zero
                for p in range(r0 + rmin[rr], r0 + rmax[rr] + 1):
                    acc ^= out[p]
                    out[p] = acc
            else:
                a0 = a1 = a2 = a3 = zero
                q = rr * W
                for p in range(rmin[rr], rmax[rr] + 1):
                    i = 4 * (q + p)
                    d0, d1, d2, d3 = delta[i], delta[i + 1], delta[i + 2], delta[i + 3]
                    delta[i] = delta[i + 1] = delta[i + 2] = delta[i + 3] = zero
                    c = a0 & d0
                    a0 ^= d0
                    t = a1 ^ d1
                    n1 = t ^ c
                    c = (a1 & d1) | (c & t)
                    a1 = n1
                    t = a2 ^ d2
                    n2 = t ^ c
                    c = (a2 & d2) | (c & t)
                    a2 = n2
                    a3 ^= d3 ^ c
                    out[r0 + p] = a0 | a1 | a2 | a3
                acc = a0 | a1 | a2 | a3
            if acc != zero:
                for p in range(r0 + rmax[rr] + 1, r0 + W):
                    out[p] = acc
    return True


#: iwork's head: info (status, path, segments needed, rows), then the lanes' columns (64).
IWORK_HEAD = 68


@jit_nofree
def fill_paths(
    verbs,
    points,
    geo,
    mats,
    out,
    sub_bit,
    sub_off,
    sub_prefix,
    evenodd,
    tol,
    max_seg,
    max_coord,
    g_start,
    segs,
    delta,
    iwork,
):
    """Validate, transform, flatten and fill paths g_start.. in one call; masks into ``out`` (zeroed).

    ``geo`` is int64 (5, n + 1): rows verb_off, point_off and mask_off (path g's verbs, points and mask
    start at column g), widths and heights (columns 0..n-1). ``iwork`` is the int64 scratch: IWORK_HEAD
    (info, its [3] the row count R; 64 lane columns), rmin and rmax (R each), then the per-sample-row
    counts. Bundled so because numba's dispatch costs about 35 ns an array (tuples of arrays cost more).

    Each path's points are checked (finite, within +-max_coord after its matrix), flattened into
    ``segs`` and filled there. Stops early, with info = (status, path): 1 a bad point (the caller
    names it), 2 ``segs`` too small (info[2] = segments needed), 3 a non-zero shape over WIND_LIMIT
    (the caller fills it with ``fill_nonzero`` and resumes after it), 4 a non-finite matrix.
    info[0] = 0: all done. ``sub_off`` is (2, N): the pattern's sub_xoff and lane_offsets(N).
    """
    verb_off, point_off, mask_off, widths, heights = geo[0], geo[1], geo[2], geo[3], geo[4]
    r = iwork[3]
    info, cols = iwork[:3], iwork[4:IWORK_HEAD]
    rmin, rmax, rowcount = (
        iwork[IWORK_HEAD : IWORK_HEAD + r],
        iwork[IWORK_HEAD + r : IWORK_HEAD + 2 * r],
        iwork[IWORK_HEAD + 2 * r :],
    )
    N = sub_bit.size
    for g in range(g_start, geo.shape[1] - 1):
        info[1] = g
        a, b, c, d, e, f = mats[g, 0], mats[g, 1], mats[g, 2], mats[g, 3], mats[g, 4], mats[g, 5]
        if not (abs(a) + abs(b) + abs(c) + abs(d) + abs(e) + abs(f) < math.inf):
            info[0] = 4
            return
        for i in range(point_off[g], point_off[g + 1]):
            x, y = points[i, 0], points[i, 1]
            tx, ty = a * x + c * y + e, b * x + d * y + f
            if not (abs(tx) <= max_coord and abs(ty) <= max_coord):
                info[0] = 1
                return
        n = _walk(
            verbs[verb_off[g] : verb_off[g + 1]], points[point_off[g] : point_off[g + 1]], mats[g], tol, max_seg, segs
        )
        if n > segs.shape[0]:
            info[0] = 2
            info[2] = n
            return
        H, W = heights[g], widths[g]
        if not evenodd and not _wind_bound_ok(segs, n, H, N, rowcount):
            info[0] = 3
            return
        _fill_one(
            segs,
            n,
            H,
            W,
            out,
            mask_off[g],
            sub_bit,
            sub_off[0],
            sub_off[1],
            sub_prefix,
            evenodd,
            delta,
            rmin,
            rmax,
            cols,
        )
    info[0] = 0
