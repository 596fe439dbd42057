"""Stroke geometry: segments and polylines -> mask-core primitives (quads, join polygons, discs) whose union
is the stroke.

A segment of width w is an oriented rectangle (four half-planes); square caps
extend it by w / 2 at each end; round caps and round joins are discs (one
distance test per sample, glyphmask.kernels.halfplane), not polygons, so
their cost does not grow with the width. Miter and bevel joins are the
convex wedge between two segments' outer corners (and the miter tip). All
pieces of one stroke are one shape (the OR of their masks), so overlaps at
joins and caps are covered once, as in one filled outline. Every piece is O(1)
primitives whatever the width: a polyline of n points gives at most 2n + 2.
"""

from __future__ import annotations

import numpy as np

from .. import config

__all__ = ["CAPS", "JOINS", "dash_polyline", "hairline", "segment_quads", "stroke_pieces"]

CAPS = ("butt", "square", "round")
JOINS = ("miter", "bevel", "round")


def hairline(widths, alpha, scale: float = 1.0):
    """Widths below 1 px: drawn 1 px wide with the alpha scaled by the width (Skia's and tiny-skia's
    hairline model), so a 0.25 px line is a 1 px line at a quarter of its alpha.

    ``scale`` is the px per unit of a transform the stroke is drawn under (widths in its units, the
    1 px rule in px, as tiny-skia decides it after the transform).

    >>> hairline(np.array([0.25, 3.0]), np.array([1.0, 0.5]))
    (array([1., 3.]), array([0.25, 0.5 ]))
    """
    px = np.asarray(widths, np.float64) * scale
    thin = px < 1.0
    return np.where(thin, 1.0, px) / scale, np.where(thin, np.asarray(alpha, np.float64) * px, alpha)


def segment_quads(p0: np.ndarray, p1: np.ndarray, half: np.ndarray, square: np.ndarray | bool = False) -> np.ndarray:
    """(N, 4, 2) oriented rectangles of the segments p0 -> p1 (N, 2) with half widths ``half`` (N,).

    ``square`` (bool or (N,)) extends both ends by the half width. A zero-length
    segment has direction +x: its square cap is the axis-aligned square, its
    butt quad has zero area (draws nothing), as SVG draws dots.

    >>> segment_quads(np.array([[0., 0]]), np.array([[4., 0]]), np.array([1.]))[0].tolist()
    [[0.0, 1.0], [4.0, 1.0], [4.0, -1.0], [0.0, -1.0]]
    """
    d = p1 - p0
    length = np.hypot(d[:, 0], d[:, 1])
    zero = ~(length > 0)
    safe = np.where(zero, 1.0, length)
    u = np.where(zero[:, None], np.array([1.0, 0.0]), d / safe[:, None])
    ext = (u * half[:, None]) * np.asarray(square, bool).reshape(-1, 1)
    a, b = p0 - ext, p1 + ext
    n = np.stack([-u[:, 1], u[:, 0]], axis=1) * half[:, None]
    return np.stack([a + n, b + n, b - n, a - n], axis=1)


def stroke_pieces(
    points,
    width: float,
    *,
    cap: str = "butt",
    join: str = "miter",
    closed: bool = False,
    miter_limit: float = config.STROKE_MITER_LIMIT,
) -> tuple[list[np.ndarray], np.ndarray]:
    """(convex polygons, discs (K, 3) of cx, cy, r) whose union is the stroke of the polyline ``points``.

    ``width`` is the full stroke width (callers widen hairlines to 1 px first).

    >>> polys, discs = stroke_pieces([(0, 0), (4, 0)], 2, cap="round")
    >>> [p.tolist() for p in polys], discs.tolist()
    ([[[0.0, 1.0], [4.0, 1.0], [4.0, -1.0], [0.0, -1.0]]], [[0.0, 0.0, 1.0], [4.0, 0.0, 1.0]])
    """
    pts = np.asarray(points, np.float64).reshape(-1, 2)
    h = 0.5 * float(width)
    no_discs = np.zeros((0, 3))
    if not h > 0 or not len(pts):
        return [], no_discs
    keep = np.ones(len(pts), bool)
    keep[1:] = np.any(pts[1:] != pts[:-1], axis=1)  # drop repeated points: zero-length segments
    pts = pts[keep]
    if closed and len(pts) > 2 and np.array_equal(pts[0], pts[-1]):
        pts = pts[:-1]
    if len(pts) == 1:  # a dot: only square and round caps draw it (SVG)
        if cap == "square":
            return [segment_quads(pts, pts, np.array([h]), True)[0]], no_discs
        return [], (np.array([[pts[0, 0], pts[0, 1], h]]) if cap == "round" else no_discs)
    closed = closed and len(pts) > 2
    a, b = (pts, np.roll(pts, -1, axis=0)) if closed else (pts[:-1], pts[1:])
    nseg = len(a)
    quads = segment_quads(a, b, np.full(nseg, h))
    d = b - a
    dirs = d / np.hypot(d[:, 0], d[:, 1])[:, None]
    if not closed and cap == "square":  # extend the outer ends only
        quads[0, [0, 3]] -= dirs[0] * h
        quads[-1, [1, 2]] += dirs[-1] * h
    polys: list[np.ndarray] = list(quads)
    discs: list[tuple] = []
    if not closed and cap == "round":
        discs += [(pts[0, 0], pts[0, 1], h), (pts[-1, 0], pts[-1, 1], h)]
    # joins between segment k - 1 and k at its start vertex
    for k in range(0 if closed else 1, nseg):
        v = a[k]
        if join == "round":
            discs.append((v[0], v[1], h))
            continue
        u1, u2 = dirs[k - 1], dirs[k]
        cross = u1[0] * u2[1] - u1[1] * u2[0]
        dot = u1[0] * u2[0] + u1[1] * u2[1]
        if abs(cross) < 1e-12 and dot > 0:  # straight on: the quads already meet
            continue
        s = -1.0 if cross > 0 else 1.0  # the outer side is away from the turn
        n1 = np.array([-u1[1], u1[0]]) * s
        n2 = np.array([-u2[1], u2[0]]) * s
        p1, p2 = v + n1 * h, v + n2 * h
        cos_phi = float(n1 @ n2)  # angle between the normals; miter length / width = 1 / cos(phi / 2)
        if join == "miter" and 1.0 + cos_phi >= 2.0 / (miter_limit * miter_limit):
            tip = v + (n1 + n2) * (h / (1.0 + cos_phi))
            polys.append(np.array([v, p1, tip, p2]))
        else:
            polys.append(np.array([v, p1, p2]))
    return polys, (np.array(discs, np.float64).reshape(-1, 3) if discs else no_discs)


def dash_polyline(points, closed: bool, pattern, offset: float = 0.0) -> list[np.ndarray]:
    """The dashes of a polyline, each an open polyline (N, 2), cut by arc length as SVG and tiny-skia cut them.

    ``pattern`` is an even number of lengths (on, off, on, off, ...; at least one > 0), ``offset`` how far into
    the pattern the polyline starts. A closed polyline runs back to its first point; when the pattern is on
    both where it ends and where it starts, the last dash continues into the first (one dash through the
    start, joined there, as Skia's dasher draws it). Zero-length dashes are single points (dots under round
    and square caps). The caller bounds the count: about length / sum(pattern) x len(pattern).

    >>> [d.tolist() for d in dash_polyline([(0, 0), (10, 0)], False, [3, 2])]
    [[[0.0, 0.0], [3.0, 0.0]], [[5.0, 0.0], [8.0, 0.0]]]
    """
    pts = np.asarray(points, np.float64).reshape(-1, 2)
    if closed and len(pts) > 1:
        pts = np.concatenate([pts, pts[:1]])
    if len(pts) > 1:
        keep = np.ones(len(pts), bool)
        keep[1:] = np.any(pts[1:] != pts[:-1], axis=1)
        pts = pts[keep]
    pat = np.asarray(pattern, np.float64)
    period = float(pat.sum())
    if len(pts) < 2 or not period > 0:
        return []
    seg = np.hypot(*(pts[1:] - pts[:-1]).T)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    total = float(cum[-1])
    phase = float(offset) % period
    reps = int(np.ceil((total + phase) / period)) + 1
    edges = np.concatenate([[0.0], np.cumsum(np.tile(pat, reps))]) - phase
    starts, ends = edges[0:-1:2], edges[1::2]
    keep = np.where(ends > starts, (ends > 0) & (starts < total), (starts >= 0) & (starts < total))
    starts, ends = starts[keep], ends[keep]

    def at(t: float) -> np.ndarray:
        k = min(max(int(np.searchsorted(cum, t, "right")) - 1, 0), len(seg) - 1)
        return pts[k] + (pts[k + 1] - pts[k]) * ((t - cum[k]) / seg[k])

    out = []
    for s0, s1 in zip(np.maximum(starts, 0.0).tolist(), np.minimum(ends, total).tolist()):
        inner = pts[np.searchsorted(cum, s0, "right") : np.searchsorted(cum, s1, "left")]
        out.append(np.concatenate([at(s0)[None], inner, at(s1)[None]]) if s1 > s0 else at(s0)[None])
    if closed and len(out) > 1 and starts[0] <= 0 and ends[-1] >= total:
        out[-1] = np.concatenate([out[-1], out.pop(0)[1:]])
    return out
