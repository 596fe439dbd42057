"""Exact area coverage: signed-area accumulation, the reference every error figure is measured against.

Each line segment adds, to every cell it crosses, the signed area between
itself and the cell's right edge ("area") and, to the next cell, the rest of
its height ("cover"); a running sum along each row then gives every pixel the
winding-weighted area of the path inside it (the font-rs / libart method).

Exactness: the running sum is the integral of the winding number over the
pixel. |sum| is therefore the exact covered area wherever the winding number
inside a pixel only takes the values 0 and one other value of magnitude 1
(contours that do not overlap: every font glyph drawn in its design, every
simple polygon, holes of opposite orientation). Where contours overlap inside
a pixel the result is clamped (non-zero) or folded (even-odd) and is then an
approximation. Arithmetic is float64; results are exact up to rounding.

Clipping: each segment is split where it crosses x = 0 and x = W. The part
left of the canvas becomes a vertical segment on x = 0 (its cover still counts
for the pixels to its right), the part right of it contributes nothing
visible; rows outside [0, H) are never visited.
"""

import math

import numpy as np

from ._jit import jit

__all__ = ["area_coverage"]


@jit
def _row_piece(acc, r0, xs, xe, dy):
    """Accumulate a piece lying within one pixel row: x from xs to xe, signed height dy."""
    xl, xr = min(xs, xe), max(xs, xe)
    c = int(math.floor(xl))
    if xr <= c + 1.0:  # within one cell
        xm = 0.5 * (xl + xr) - c
        acc[r0 + c] += dy * (1.0 - xm)
        acc[r0 + c + 1] += dy * xm
        return
    # Spans several cells: split at integer x; each part's height is
    # proportional to its width.
    k = dy / (xr - xl)
    x = xl
    while x < xr:
        nx = min(float(c + 1), xr)
        part = (nx - x) * k
        xm = 0.5 * (x + nx) - c
        acc[r0 + c] += part * (1.0 - xm)
        acc[r0 + c + 1] += part * xm
        x = nx
        c += 1


@jit
def _line(acc, stride, H, x0, y0, x1, y1):
    """One clipped-in-x line segment into the accumulation buffer (rows of ``stride`` cells)."""
    if y0 == y1:
        return
    d = 1.0
    if y0 > y1:
        x0, y0, x1, y1 = x1, y1, x0, y0
        d = -1.0
    ya, yb = max(y0, 0.0), min(y1, float(H))
    if ya >= yb:
        return
    slope = (x1 - x0) / (y1 - y0)
    r = int(math.floor(ya))
    while r < H:
        top = max(ya, float(r))
        bot = min(yb, r + 1.0)
        if bot <= top:
            break
        xs = x0 + (top - y0) * slope
        xe = x0 + (bot - y0) * slope
        # Rounding can put an endpoint a hair outside the clipped x range.
        xs = min(max(xs, 0.0), stride - 2.0)
        xe = min(max(xe, 0.0), stride - 2.0)
        _row_piece(acc, r * stride, xs, xe, d * (bot - top))
        r += 1


@jit
def _segment(acc, stride, W, H, x0, y0, x1, y1):
    """Split at x = 0 and x = W; clamp each part's x into [0, W]."""
    wf = float(W)
    if 0.0 <= min(x0, x1) and max(x0, x1) <= wf:  # inside in x: the common case
        _line(acc, stride, H, x0, y0, x1, y1)
        return
    # Parameters of the crossings with x = 0 and x = W, in order along the segment.
    ta = tb = 2.0
    if x0 != x1:
        ta = -x0 / (x1 - x0)
        tb = (wf - x0) / (x1 - x0)
        ta = ta if 0.0 < ta < 1.0 else 2.0
        tb = tb if 0.0 < tb < 1.0 else 2.0
        if tb < ta:
            ta, tb = tb, ta
    px, py = x0, y0
    for t in (ta, tb, 1.0):
        if t > 1.0:
            continue
        if t == 1.0:
            qx, qy = x1, y1
        else:
            qx, qy = x0 + (x1 - x0) * t, y0 + (y1 - y0) * t
        if 0.5 * (px + qx) < wf:  # parts right of the canvas are invisible
            _line(acc, stride, H, min(max(px, 0.0), wf), py, min(max(qx, 0.0), wf), qy)
        px, py = qx, qy


@jit
def area_coverage(segs, seg_off, heights, widths, out_off, out, evenodd):
    """Exact area coverage of each shape into float32 ``out`` (flat, shape g at out_off[g], row-major)."""
    hmax = wmax = 0
    for g in range(heights.size):
        hmax = max(hmax, heights[g])
        wmax = max(wmax, widths[g])
    acc = np.zeros(hmax * (wmax + 2), np.float64)
    for g in range(heights.size):
        H, W = heights[g], widths[g]
        stride = W + 2
        ylo, yhi = H, 0
        for e in range(seg_off[g], seg_off[g + 1]):
            x0, y0, x1, y1 = segs[e, 0], segs[e, 1], segs[e, 2], segs[e, 3]
            if y0 == y1 or max(y0, y1) <= 0.0 or min(y0, y1) >= H:
                continue
            # Clamped before floor/ceil convert to int64 (|y| up to 1e300 would overflow it).
            ylo = min(ylo, int(math.floor(max(min(y0, y1), 0.0))))
            yhi = max(yhi, int(math.ceil(min(max(y0, y1), float(H)))))
            _segment(acc, stride, W, H, x0, y0, x1, y1)
        base = out_off[g]
        for r in range(ylo, yhi):
            s = 0.0
            for c in range(W):
                s += acc[r * stride + c]
                acc[r * stride + c] = 0.0
                a = abs(s)
                if a < 1e-12:  # rounding residue of cancelling contributions: no ink
                    a = 0.0
                if evenodd:
                    a = a % 2.0
                    if a > 1.0:
                        a = 2.0 - a
                elif a > 1.0:
                    a = 1.0
                out[base + r * W + c] = a
            acc[r * stride + W] = 0.0
            acc[r * stride + W + 1] = 0.0
