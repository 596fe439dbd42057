"""Half-plane masks: edges -> per-pixel sample masks (exact evaluation or Hough table), convex polygons, tiles.

An edge u -> v of a convex polygon gives, per pixel, the mask of samples on
the polygon's side; the polygon's mask is the AND of its edges' masks.

Watertight rule. Every edge is first put in its canonical direction a -> b
(pointing down, horizontal ones pointing right). Its edge function

    E(p) = dx * (py - ay) - dy * (px - ax),   (dx, dy) = b - a

is evaluated for the canonical direction only, and sample p is on the
canonical side when E(p) > 0, or E(p) == 0 and the edge is horizontal. That
is the sign of E at p + (eps, eps^2): a sample on an edge belongs to the side
on its right (+x), below a horizontal edge, as in the edge-flag fill. The
opposite direction takes the complement. Two polygons sharing an edge
compute the same canonical mask (the same arithmetic on the same numbers) and
split its samples exactly; at a shared vertex the symbolic perturbation puts
each sample in exactly one polygon.

Exactness. Vertices are snapped to multiples of 2^-8 px (config.VERTEX_SNAP_BITS).
With both ends within 2^16 px of the origin every difference and product in
E fits 53 bits, so E is exact and ties are decided exactly. An edge with one
far end is anchored at its near end (exact at the vertex that samples can
reach); one with both ends far is re-anchored at a point on it near the
canvas, computed with compensated arithmetic, so a 1e15 px edge crossing the
canvas is placed to about 1e-12 px. Per pixel, E is evaluated at the pixel
centre c, and the sample value is E(c) + k_b with k_b = dx * oy_b - dy * ox_b
(o_b the sample's offset from c). Every shortcut (tile and pixel tests, the
table) agrees with that value by a margin larger than its rounding error.

Table mode. Per canonical direction angle phi (bins over [0, pi)) and signed
centre distance d = E(c) / |b - a| (bins over the pixel's sample radius), the
table holds the samples certainly inside for every (phi, d) in the cell and
those that are ambiguous; ambiguous samples are evaluated exactly, so table
masks equal exact masks bit for bit.

Edges live in rows of a float64 array (columns AX .. HALF below).
"""

import math

import numpy as np

from ._jit import jit
from .window import popcount64

__all__ = [
    "EDGE_FIELDS", "AX", "AY", "DX", "DY", "FLIP", "HORIZ", "INVL", "ROW", "SLACK", "HALF",
    "TABLE_EPS", "build_table", "setup_polygons", "classify", "raster_prim", "popcount64",
]

EDGE_FIELDS = 10
AX, AY, DX, DY, FLIP, HORIZ, INVL, ROW, SLACK, HALF = range(EDGE_FIELDS)

#: Margin (px) by which table cells decide a sample; far above the rounding of d and k_b.
TABLE_EPS = 2.0 ** -24

#: Relative rounding bound used for slack: generous against the 3 roundings of E.
_REL = 2.0 ** -46


def build_table(positions: np.ndarray, dtype, angles: int, distances: int):
    """Hough table (angles, distances, 2) of masks: [..., 0] certainly inside, [..., 1] ambiguous.

    Cell (k, l) spans direction angles [k, k + 1) * pi / angles and centre
    distances -R + [l, l + 1) * 2R / distances, R = sqrt(2) / 2. Returns
    (table, R, distances / (2R)).

    >>> from glyphmask.samples import pattern
    >>> t, R, inv = build_table(pattern(16).positions, np.uint16, 8, 8)
    >>> t.shape, hex(int(t[0, 7, 0])), int(t[0, 0, 0])  # d near +R: all inside; near -R: none
    ((8, 8, 2), '0xffff', 0)
    """
    R = math.sqrt(2.0) / 2.0
    dphi = math.pi / angles
    dd = 2.0 * R / distances
    o = np.asarray(positions, np.float64) - 0.5  # (N, 2) offsets from the pixel centre
    n = len(o)
    phi = (np.arange(angles) + 0.5) * dphi
    proj = -np.sin(phi)[:, None] * o[None, :, 0] + np.cos(phi)[:, None] * o[None, :, 1]  # (A, N)
    spread = np.hypot(o[:, 0], o[:, 1]) * (dphi / 2.0) + 1e-12
    d_lo = -R + np.arange(distances) * dd
    lo = d_lo[None, :, None] + proj[:, None, :] - spread - TABLE_EPS  # (A, D, N)
    hi = d_lo[None, :, None] + dd + proj[:, None, :] + spread + TABLE_EPS
    weights = np.left_shift(np.ones(n, np.uint64), np.arange(n, dtype=np.uint64))
    inside = np.where(lo > 0, weights, np.uint64(0)).sum(axis=2, dtype=np.uint64)
    amb = np.where((lo <= 0) & (hi >= 0), weights, np.uint64(0)).sum(axis=2, dtype=np.uint64)
    table = np.stack([inside, amb], axis=2).astype(dtype)
    return table, R, 1.0 / dd


# -- compensated arithmetic for re-anchoring far edges ------------------------

@jit
def _two_sum(a, b):
    s = a + b
    bb = s - a
    return s, (a - (s - bb)) + (b - bb)


@jit
def _split(a):
    c = 134217729.0 * a
    hi = c - (c - a)
    return hi, a - hi


@jit
def _two_prod(a, b):
    p = a * b
    ah, al = _split(a)
    bh, bl = _split(b)
    return p, ((ah * bh - p) + ah * bl + al * bh) + al * bl


@jit
def _lerp(a, b, t):
    """a + t * (b - a) to about one rounding of the result, even when a and b are huge and it is small."""
    dh, dl = _two_sum(b, -a)
    p, pe = _two_prod(t, dh)
    s, se = _two_sum(a, p)
    return s + (se + pe + t * dl)


@jit
def _setup_edge(edges, k, ux, uy, vx, vy, W, H, near, angles):
    """Fill edges[k] for the directed edge u -> v whose inside is on its left (E_uv > 0)."""
    if uy < vy or (uy == vy and ux < vx):
        ax, ay, bx, by, flip = ux, uy, vx, vy, 0.0
    else:
        ax, ay, bx, by, flip = vx, vy, ux, uy, 1.0
    dx = bx - ax
    dy = by - ay
    if abs(ax) <= near and abs(ay) <= near:
        px, py = ax, ay
    elif abs(bx) <= near and abs(by) <= near:
        px, py = bx, by
    else:  # both ends far: anchor at the point of the line nearest the canvas centre
        t = ((0.5 * W - ax) * dx + (0.5 * H - ay) * dy) / (dx * dx + dy * dy)
        px, py = _lerp(ax, bx, t), _lerp(ay, by, t)
    ext = max(abs(px), abs(px - W), abs(py), abs(py - H)) + 2.0
    adx, ady = abs(dx), abs(dy)
    slack = (adx + ady) * ext * _REL
    invl = 1.0 / math.sqrt(dx * dx + dy * dy)
    row = min(int(math.atan2(dy, dx) * (angles / math.pi)), angles - 1)
    if slack * invl > TABLE_EPS / 4.0:
        row = -1  # rounding too coarse for the table's margin: evaluate exactly
    e = edges[k]
    e[AX] = px
    e[AY] = py
    e[DX] = dx
    e[DY] = dy
    e[FLIP] = flip
    e[HORIZ] = 1.0 if dy == 0.0 else 0.0
    e[INVL] = invl
    e[ROW] = row
    e[SLACK] = slack
    e[HALF] = 0.5 * (adx + ady) + 2.0 * slack


@jit
def setup_polygons(verts, vert_off, W, H, near, angles, edges, edge_off, bbox):
    """Convex polygons -> edge rows and clipped pixel bounding boxes.

    Polygon g has vertices verts[vert_off[g]:vert_off[g+1]] (either
    orientation, already snapped). Its edges go to edges[edge_off[g]:
    edge_off[g+1]] (edges has room for len(verts) rows); bbox[g] = (r0, r1,
    c0, c1), half-open, empty (r0 >= r1) for polygons of zero area or off the
    canvas. Returns the number of edge rows written.
    """
    k = 0
    for g in range(len(vert_off) - 1):
        v0, v1 = vert_off[g], vert_off[g + 1]
        edge_off[g] = k
        n = v1 - v0
        area = 0.0
        if n == 3:  # exact for snapped near coordinates
            area = ((verts[v0 + 1, 0] - verts[v0, 0]) * (verts[v0 + 2, 1] - verts[v0, 1])
                    - (verts[v0 + 1, 1] - verts[v0, 1]) * (verts[v0 + 2, 0] - verts[v0, 0]))
        elif n > 3:
            x0, y0 = verts[v0, 0], verts[v0, 1]
            for i in range(1, n - 1):
                area += ((verts[v0 + i, 0] - x0) * (verts[v0 + i + 1, 1] - y0)
                         - (verts[v0 + i, 1] - y0) * (verts[v0 + i + 1, 0] - x0))
        bbox[g, 0] = 0
        bbox[g, 1] = 0
        bbox[g, 2] = 0
        bbox[g, 3] = 0
        if not (area != 0.0):  # zero area (collinear, repeated vertices) or NaN: covers nothing
            edge_off[g + 1] = k
            continue
        xmin, xmax = verts[v0, 0], verts[v0, 0]
        ymin, ymax = verts[v0, 1], verts[v0, 1]
        for i in range(n):
            if area > 0.0:
                a, b = v0 + i, v0 + (i + 1) % n
            else:  # clockwise: walk the vertices backwards
                a, b = v0 + (n - 1 - i), v0 + (2 * n - 2 - i) % n
            ux, uy, vx, vy = verts[a, 0], verts[a, 1], verts[b, 0], verts[b, 1]
            xmin, xmax = min(xmin, ux), max(xmax, ux)
            ymin, ymax = min(ymin, uy), max(ymax, uy)
            if ux == vx and uy == vy:
                continue
            _setup_edge(edges, k, ux, uy, vx, vy, W, H, near, angles)
            k += 1
        edge_off[g + 1] = k
        # samples of pixel row i lie strictly inside (i, i + 1): rows floor(ymin) .. ceil(ymax) - 1
        r0 = int(math.floor(max(ymin, -1.0)))
        r1 = int(math.ceil(min(ymax, H + 1.0)))
        c0 = int(math.floor(max(xmin, -1.0)))
        c1 = int(math.ceil(min(xmax, W + 1.0)))
        bbox[g, 0] = max(r0, 0)
        bbox[g, 1] = min(r1, H)
        bbox[g, 2] = max(c0, 0)
        bbox[g, 3] = min(c1, W)
    return k


@jit
def classify(edges, e, r0, r1, c0, c1):
    """+1 when the polygon side of edge e holds every sample of pixels [r0, r1) x [c0, c1), -1 none, 0 some."""
    row = edges[e]
    cx = 0.5 * (c0 + c1)
    cy = 0.5 * (r0 + r1)
    ec = row[DX] * (cy - row[AY]) - row[DY] * (cx - row[AX])
    bound = 0.5 * ((c1 - c0) * abs(row[DY]) + (r1 - r0) * abs(row[DX])) + 2.0 * row[SLACK]
    r = 1 if ec > bound else (-1 if ec < -bound else 0)
    return -r if row[FLIP] != 0.0 else r


@jit
def _exact_bits(ec, kb, n, horiz):
    """Canonical mask from the centre value ec and per-sample terms kb."""
    m = np.uint64(0)
    if horiz:
        for b in range(n):
            if ec + kb[b] >= 0.0:
                m |= np.uint64(1) << np.uint64(b)
    else:
        for b in range(n):
            if ec + kb[b] > 0.0:
                m |= np.uint64(1) << np.uint64(b)
    return m


@jit
def _table_bits(ec, kb, n, horiz, invl, row, table, R, inv_dd, stats):
    d = ec * invl
    if d <= -R:
        return np.uint64(0)
    if d >= R:
        return np.uint64(0xFFFFFFFFFFFFFFFF) >> np.uint64(64 - n)
    nd = table.shape[1]
    l = min(int((d + R) * inv_dd), nd - 1)
    m = np.uint64(table[row, l, 0])
    amb = np.uint64(table[row, l, 1])
    b = 0
    while amb != np.uint64(0):
        if amb & np.uint64(1):
            v = ec + kb[b]
            if v > 0.0 or (horiz and v == 0.0):
                m |= np.uint64(1) << np.uint64(b)
            stats[9] += 1
        amb >>= np.uint64(1)
        b += 1
    return m


@jit
def raster_prim(edges, e0, e1, r0, r1, c0, c1, out, oy0, ox0, ox, oy, use_table, table, R, inv_dd,
                skip, kb, part, stats):
    """OR the mask of the convex polygon with edges [e0, e1) into out[i - oy0, j - ox0] over a pixel box.

    With ``skip``, edges holding the whole box are dropped first and pixels
    fully inside an edge take its full mask without per-sample work; without
    it (the benchmark's baseline) every edge is evaluated at every sample.
    ``kb`` (edges, N) and ``part`` (edges,) are scratch. stats[4] counts
    pixels evaluated, stats[5] pixels found fully inside.
    """
    n = len(ox)
    full = np.uint64(0xFFFFFFFFFFFFFFFF) >> np.uint64(64 - n)
    np_ = 0
    for e in range(e0, e1):
        if skip:
            c = classify(edges, e, r0, r1, c0, c1)
            if c < 0:
                return
            if c > 0:
                continue
        part[np_] = e
        dx, dy = edges[e, DX], edges[e, DY]
        for b in range(n):
            kb[np_, b] = dx * oy[b] - dy * ox[b]
        np_ += 1
    if np_ == 0:  # the whole box is inside
        for i in range(r0, r1):
            for j in range(c0, c1):
                out[i - oy0, j - ox0] = full
        stats[5] += (r1 - r0) * (c1 - c0)
        return
    for i in range(r0, r1):
        cy = i + 0.5
        for j in range(c0, c1):
            cx = j + 0.5
            m = full
            evaluated = False
            for q in range(np_):
                row = edges[part[q]]
                ec = row[DX] * (cy - row[AY]) - row[DY] * (cx - row[AX])
                if skip and ec > row[HALF]:
                    cm = full
                elif skip and ec < -row[HALF]:
                    cm = np.uint64(0)
                else:
                    evaluated = True
                    horiz = row[HORIZ] != 0.0
                    tr = int(row[ROW])
                    if use_table and tr >= 0:
                        cm = _table_bits(ec, kb[q], n, horiz, row[INVL], tr, table, R, inv_dd, stats)
                    else:
                        cm = _exact_bits(ec, kb[q], n, horiz)
                if row[FLIP] != 0.0:
                    cm = ~cm & full
                m &= cm
                if m == np.uint64(0):
                    break
            if evaluated:
                stats[4] += 1
            else:
                stats[5] += 1
            if m != np.uint64(0):
                out[i - oy0, j - ox0] |= m
