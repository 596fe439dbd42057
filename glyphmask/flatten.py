"""Flattening: curves -> line segments, with segment counts derived from each curve's deviation.

A uniform subdivision of a Bezier into n pieces stays within
|B''|max / (8 n^2) of the curve. For a quadratic |B''| = 2 |p0 - 2 p1 + p2|,
for a cubic |B''| <= 6 max(|p0 - 2 p1 + p2|, |p1 - 2 p2 + p3|), which gives
n = ceil(sqrt(|d| / (4 tol))) and n = ceil(sqrt(3 |d| / (4 tol))). Curves are
flattened after the transform, so the tolerance is in output pixels.
"""

from __future__ import annotations

import math

import numpy as np

from . import config
from .kernels._jit import jit

__all__ = ["flatten", "flatten_batch", "segment_count"]


@jit
def _quad_count(x0, y0, x1, y1, x2, y2, tol, max_seg):
    d = math.hypot(x0 - 2.0 * x1 + x2, y0 - 2.0 * y1 + y2)
    return max(1, int(math.ceil(min(math.sqrt(d / (4.0 * tol)), float(max_seg)))))


@jit
def _cubic_count(x0, y0, x1, y1, x2, y2, x3, y3, tol, max_seg):
    d = max(math.hypot(x0 - 2.0 * x1 + x2, y0 - 2.0 * y1 + y2), math.hypot(x1 - 2.0 * x2 + x3, y1 - 2.0 * y2 + y3))
    return max(1, int(math.ceil(min(math.sqrt(3.0 * d / (4.0 * tol)), float(max_seg)))))


@jit
def _walk(verbs, points, m, tol, max_seg, out):
    """Walk one path, writing its segments into ``out`` as far as they fit. Returns the count (all of them)."""
    a, b, c, d, e, f = m[0], m[1], m[2], m[3], m[4], m[5]
    cap = out.shape[0]
    n_out = 0
    ip = 0
    cx = cy = sx = sy = 0.0
    have = False
    for v in verbs:
        if v == 0 or v == 4:  # MOVE or CLOSE: close the open contour back to its start
            if have and (cx != sx or cy != sy):
                if n_out < cap:
                    out[n_out, 0], out[n_out, 1], out[n_out, 2], out[n_out, 3] = cx, cy, sx, sy
                n_out += 1
            if v == 0:
                px, py = points[ip, 0], points[ip, 1]
                ip += 1
                sx = cx = a * px + c * py + e
                sy = cy = b * px + d * py + f
                have = True
            else:
                cx, cy = sx, sy
        elif v == 1:
            px, py = points[ip, 0], points[ip, 1]
            ip += 1
            nx, ny = a * px + c * py + e, b * px + d * py + f
            if n_out < cap:
                out[n_out, 0], out[n_out, 1], out[n_out, 2], out[n_out, 3] = cx, cy, nx, ny
            n_out += 1
            cx, cy = nx, ny
        elif v == 2 or v == 3:
            x1 = a * points[ip, 0] + c * points[ip, 1] + e
            y1 = b * points[ip, 0] + d * points[ip, 1] + f
            x2 = a * points[ip + 1, 0] + c * points[ip + 1, 1] + e
            y2 = b * points[ip + 1, 0] + d * points[ip + 1, 1] + f
            if v == 2:
                n = _quad_count(cx, cy, x1, y1, x2, y2, tol, max_seg)
                # The same curve as a cubic (degree elevation), so one loop evaluates both kinds.
                x3, y3 = x2, y2
                x2, y2 = x3 + (2.0 / 3.0) * (x1 - x3), y3 + (2.0 / 3.0) * (y1 - y3)
                x1, y1 = cx + (2.0 / 3.0) * (x1 - cx), cy + (2.0 / 3.0) * (y1 - cy)
                ip += 2
            else:
                x3 = a * points[ip + 2, 0] + c * points[ip + 2, 1] + e
                y3 = b * points[ip + 2, 0] + d * points[ip + 2, 1] + f
                n = _cubic_count(cx, cy, x1, y1, x2, y2, x3, y3, tol, max_seg)
                ip += 3
            if n_out + n <= cap:
                px, py = cx, cy
                for k in range(1, n):
                    t = k / n
                    u = 1.0 - t
                    w0, w1, w2, w3 = u * u * u, 3.0 * u * u * t, 3.0 * u * t * t, t * t * t
                    qx = w0 * cx + w1 * x1 + w2 * x2 + w3 * x3
                    qy = w0 * cy + w1 * y1 + w2 * y2 + w3 * y3
                    out[n_out + k - 1, 0], out[n_out + k - 1, 1] = px, py
                    out[n_out + k - 1, 2], out[n_out + k - 1, 3] = qx, qy
                    px, py = qx, qy
                out[n_out + n - 1, 0], out[n_out + n - 1, 1] = px, py
                out[n_out + n - 1, 2], out[n_out + n - 1, 3] = x3, y3  # the exact end point
            n_out += n
            cx, cy = x3, y3
    if have and (cx != sx or cy != sy):
        if n_out < cap:
            out[n_out, 0], out[n_out, 1], out[n_out, 2], out[n_out, 3] = cx, cy, sx, sy
        n_out += 1
    return n_out


@jit
def _flatten_batch(verbs, verb_off, points, point_off, mats, tol, max_seg):
    g_count = verb_off.size - 1
    seg_off = np.zeros(g_count + 1, np.int64)
    dummy = np.zeros((0, 4), np.float64)
    for g in range(g_count):
        n = _walk(
            verbs[verb_off[g] : verb_off[g + 1]], points[point_off[g] : point_off[g + 1]], mats[g], tol, max_seg, dummy
        )
        seg_off[g + 1] = seg_off[g] + n
    segs = np.empty((seg_off[g_count], 4), np.float64)
    for g in range(g_count):
        _walk(
            verbs[verb_off[g] : verb_off[g + 1]],
            points[point_off[g] : point_off[g + 1]],
            mats[g],
            tol,
            max_seg,
            segs[seg_off[g] : seg_off[g + 1]],
        )
    return segs, seg_off


@jit
def _count(verbs, points, m, tol, max_seg):
    return _walk(verbs, points, m, tol, max_seg, np.zeros((0, 4), np.float64))


def segment_count(path, tolerance=None) -> int:
    """How many segments ``flatten(path, tolerance=tolerance)`` returns, found without producing them (a cost
    bound checked before flattening: at most config.MAX_CURVE_SEGMENTS per curve).

    >>> from glyphmask.path import Path
    >>> segment_count(Path.from_svg("M0 0 L4 0 L0 4 Z"))
    3
    """
    tol = config.FLATTEN_TOLERANCE if tolerance is None else float(tolerance)
    if not tol > 0:
        raise ValueError(f"tolerance: got {tolerance!r}, expected a number > 0")
    m = np.array([1.0, 0.0, 0.0, 1.0, 0.0, 0.0])
    return int(_count(path.verbs, path.points, m, tol, config.MAX_CURVE_SEGMENTS))


def flatten_batch(verbs, verb_off, points, point_off, mats, tolerance=None):
    """Flatten many paths at once (concatenated arrays with offsets).

    ``mats`` is float64 (G, 6), one affine (a, b, c, d, e, f) per path.
    Returns (segments (M, 4) float64 as x0 y0 x1 y1, offsets (G + 1,)).
    """
    tol = config.FLATTEN_TOLERANCE if tolerance is None else float(tolerance)
    if not tol > 0:
        raise ValueError(f"tolerance: got {tolerance!r}, expected a number > 0")
    return _flatten_batch(
        verbs,
        verb_off,
        points,
        point_off,
        np.ascontiguousarray(mats, np.float64).reshape(-1, 6),
        tol,
        config.MAX_CURVE_SEGMENTS,
    )


def flatten(path, transform=None, tolerance=None) -> np.ndarray:
    """Line segments (M, 4) float64 (x0, y0, x1, y1) of ``path`` under ``transform``; contours closed.

    >>> from glyphmask.path import Path
    >>> flatten(Path.from_svg("M0 0 L4 0 L0 4 Z")).tolist()
    [[0.0, 0.0, 4.0, 0.0], [4.0, 0.0, 0.0, 4.0], [0.0, 4.0, 0.0, 0.0]]
    """
    from .path import IDENTITY, _check_matrix, as_path

    p = as_path(path)
    m = np.array(_check_matrix(IDENTITY if transform is None else transform), np.float64)
    segs, _ = flatten_batch(p.verbs, np.array([0, p.verbs.size]), p.points, np.array([0, len(p.points)]), m[None])
    return segs
