"""Stroke geometry: lines and polylines -> convex polygons (segment quads, caps, joins) whose union is the stroke.

Every piece is convex, so the half-plane route rasterizes it as the AND of
its edges, and the stroke is the OR of its pieces' masks: overlaps at joins
are covered once, as in one filled outline. Round caps and joins are regular
polygons whose sagitta is at most ``tolerance`` px.
"""

from __future__ import annotations

import math

import numpy as np

from .. import config

__all__ = ["CAPS", "JOINS", "stroke_polygons", "disc_points"]

CAPS = ("butt", "square", "round")
JOINS = ("miter", "bevel", "round")


def disc_points(cx: float, cy: float, r: float, tolerance: float = config.STROKE_TOLERANCE) -> np.ndarray:
    """A regular polygon inscribed in the circle, sagitta r (1 - cos(pi / n)) <= tolerance.

    >>> len(disc_points(0, 0, 1.0, 1 / 64))
    18
    """
    n = 8
    if r > tolerance:
        n = max(n, math.ceil(math.pi / math.acos(1.0 - tolerance / r)))
    n = min(n, 4096)
    t = np.arange(n) * (2.0 * math.pi / n)
    return np.stack([cx + r * np.cos(t), cy + r * np.sin(t)], axis=1)


def stroke_polygons(points, width: float, *, cap: str = "butt", join: str = "miter", closed: bool = False,
                    miter_limit: float = config.STROKE_MITER_LIMIT,
                    tolerance: float = config.STROKE_TOLERANCE) -> list[np.ndarray]:
    """Convex polygons (each (K, 2) float64) whose union is the stroke of the polyline ``points``.

    ``width`` is the full stroke width (callers widen hairlines to 1 px first).

    >>> [p.tolist() for p in stroke_polygons([(0, 0), (4, 0)], 2)]
    [[[0.0, 1.0], [4.0, 1.0], [4.0, -1.0], [0.0, -1.0]]]
    """
    pts = np.asarray(points, np.float64).reshape(-1, 2)
    h = 0.5 * float(width)
    if h <= 0 or not len(pts):
        return []
    keep = np.ones(len(pts), bool)
    keep[1:] = np.any(pts[1:] != pts[:-1], axis=1)  # drop repeated points: zero-length segments
    pts = pts[keep]
    if closed and len(pts) > 2 and np.array_equal(pts[0], pts[-1]):
        pts = pts[:-1]
    if len(pts) == 1:  # a dot: only square and round caps draw it (SVG)
        x, y = pts[0]
        if cap == "square":
            return [np.array([[x - h, y - h], [x + h, y - h], [x + h, y + h], [x - h, y + h]])]
        return [disc_points(x, y, h, tolerance)] if cap == "round" else []
    closed = closed and len(pts) > 2
    segs = list(zip(pts, np.roll(pts, -1, axis=0))) if closed else list(zip(pts[:-1], pts[1:]))
    dirs = []
    out: list[np.ndarray] = []
    for k, (p, q) in enumerate(segs):
        d = q - p
        length = math.hypot(d[0], d[1])
        u = d / length
        n = np.array([-u[1], u[0]]) * h
        a, b = p.copy(), q.copy()
        if not closed and cap == "square":
            if k == 0:
                a = a - u * h
            if k == len(segs) - 1:
                b = b + u * h
        out.append(np.array([a + n, b + n, b - n, a - n]))
        dirs.append(u)
    if not closed and cap == "round":
        out.append(disc_points(pts[0, 0], pts[0, 1], h, tolerance))
        out.append(disc_points(pts[-1, 0], pts[-1, 1], h, tolerance))
    # joins between segment k - 1 and k at its start vertex
    for k in range(0 if closed else 1, len(segs)):
        v = segs[k][0]
        u1, u2 = dirs[k - 1], dirs[k]
        cross = u1[0] * u2[1] - u1[1] * u2[0]
        dot = u1[0] * u2[0] + u1[1] * u2[1]
        if join == "round":
            out.append(disc_points(v[0], v[1], h, tolerance))
            continue
        if abs(cross) < 1e-12 and dot > 0:  # straight on: the quads already meet
            continue
        s = -1.0 if cross > 0 else 1.0  # the outer side is away from the turn
        n1 = np.array([-u1[1], u1[0]]) * s
        n2 = np.array([-u2[1], u2[0]]) * s
        p1, p2 = v + n1 * h, v + n2 * h
        cos_phi = float(n1 @ n2)  # angle between the normals; miter length / width = 1 / cos(phi / 2)
        if join == "miter" and 1.0 + cos_phi >= 2.0 / (miter_limit * miter_limit):
            tip = v + (n1 + n2) * (h / (1.0 + cos_phi))
            out.append(np.array([v, p1, tip, p2]))
        else:
            out.append(np.array([v, p1, p2]))
    return out
