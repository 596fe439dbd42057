"""Half-plane masks: edges -> per-pixel sample masks (exact evaluation or Hough table), convex polygons, tiles;
and disc masks (round caps and joins) by one distance test per sample.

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
from typing import NamedTuple

import numpy as np

from ._jit import jit, jit_inline
from .bits import PIXELS_EVALUATED, PIXELS_FULL, TABLE_EXACT, full_mask, popcount64
from .composite import over_premul

__all__ = [
    "AX",
    "AY",
    "DX",
    "DY",
    "EDGE_FIELDS",
    "FLIP",
    "HALF",
    "HORIZ",
    "INVL",
    "ROW",
    "SAMPLE_INSET",
    "SAMPLE_RADIUS",
    "SLACK",
    "TABLE_EPS",
    "EdgeEval",
    "build_table",
    "classify",
    "classify_disc",
    "raster_disc",
    "raster_prim",
    "setup_discs",
    "setup_polygons",
    "write_pixel",
    "write_span",
]

EDGE_FIELDS = 10
AX, AY, DX, DY, FLIP, HORIZ, INVL, ROW, SLACK, HALF = range(EDGE_FIELDS)

#: Margin (px) by which table cells decide a sample; far above the rounding of d and k_b.
TABLE_EPS = 2.0**-24

#: No sample lies nearer a pixel's border than this (px): samples sit at (k + 0.5) / N, N <= 64.
SAMPLE_INSET = 0.5 / 64

#: Relative rounding bound used for slack: generous against the 3 roundings of E.
_REL = 2.0**-46


def build_table(positions: np.ndarray, dtype, angles: int, distances: int):
    """Hough table (angles, distances, 2) of masks: [..., 0] certainly inside, [..., 1] ambiguous.

    Cell (k, l) spans direction angles [k, k + 1) * pi / angles and centre
    distances -R + [l, l + 1) * 2R / distances, R = sqrt(2) / 2. Returns
    (table, R, distances / (2R)).

    >>> from glyphmask.samples import pattern
    >>> t, R, inv = build_table(pattern(16).positions, np.uint16, 8, 8)
    >>> t.shape, int(t[0, 0, 0]), hex(int(t[0, 7, 0] | t[0, 7, 1]))  # d near -R: none; near +R: all or ambiguous
    ((8, 8, 2), 0, '0xffff')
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
    k = np.int64(0)  # not the literal 0: numba would compile a copy of _setup_edge for it (see write_span)
    for g in range(len(vert_off) - 1):
        v0, v1 = vert_off[g], vert_off[g + 1]
        edge_off[g] = k
        n = v1 - v0
        area = 0.0
        if n == 3:  # exact for snapped near coordinates
            area = (verts[v0 + 1, 0] - verts[v0, 0]) * (verts[v0 + 2, 1] - verts[v0, 1]) - (
                verts[v0 + 1, 1] - verts[v0, 1]
            ) * (verts[v0 + 2, 0] - verts[v0, 0])
        elif n > 3:
            x0, y0 = verts[v0, 0], verts[v0, 1]
            for i in range(1, n - 1):
                area += (verts[v0 + i, 0] - x0) * (verts[v0 + i + 1, 1] - y0) - (verts[v0 + i, 1] - y0) * (
                    verts[v0 + i + 1, 0] - x0
                )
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
    """+1 when the polygon side of edge e holds every sample of pixels [r0, r1) x [c0, c1), -1 none, 0 some.

    The test box is the pixels' box inset by SAMPLE_INSET, where the samples are, so an edge along the box's
    border (a tile-aligned edge) decides the box instead of leaving it partly covered.
    """
    row = edges[e]
    cx = 0.5 * (c0 + c1)
    cy = 0.5 * (r0 + r1)
    ec = row[DX] * (cy - row[AY]) - row[DY] * (cx - row[AX])
    hw = 0.5 * (c1 - c0) - SAMPLE_INSET
    hh = 0.5 * (r1 - r0) - SAMPLE_INSET
    bound = hw * abs(row[DY]) + hh * abs(row[DX]) + 2.0 * row[SLACK]
    r = 1 if ec > bound else (-1 if ec < -bound else 0)
    return -r if row[FLIP] != 0.0 else r


@jit_inline
def _exact_bits(ec, kb, q, n, horiz):
    """Canonical mask from the centre value ec and per-sample terms kb[q]."""
    m = np.uint64(0)
    if horiz:
        for b in range(n):
            if ec + kb[q, b] >= 0.0:
                m |= np.uint64(1) << np.uint64(b)
    else:
        for b in range(n):
            if ec + kb[q, b] > 0.0:
                m |= np.uint64(1) << np.uint64(b)
    return m


@jit_inline
def _table_bits(ec, kb, q, n, horiz, invl, row, table, R, inv_dd, stats):
    d = ec * invl
    if d <= -R:
        return np.uint64(0)
    if d >= R:
        return full_mask(n)
    nd = table.shape[1]
    col = min(int((d + R) * inv_dd), nd - 1)
    m = np.uint64(table[row, col, 0])
    amb = np.uint64(table[row, col, 1])
    b = 0
    while amb != np.uint64(0):
        if amb & np.uint64(1):
            v = ec + kb[q, b]
            if v > 0.0 or (horiz and v == 0.0):
                m |= np.uint64(1) << np.uint64(b)
            stats[TABLE_EXACT] += 1
        amb >>= np.uint64(1)
        b += 1
    return m


# The row-span helpers take an edge as a tuple of floats (_span_edge): plain calls with no array arguments,
# which LLVM inlines, so they need no reference counting and no inlining in numba's IR (slow to compile).


@jit
def _span_edge(edges, e):
    """(AX, AY, DX, DY, FLIP, HALF) of edge row e."""
    return edges[e, AX], edges[e, AY], edges[e, DX], edges[e, DY], edges[e, FLIP], edges[e, HALF]


@jit
def _side(ed, cy, j):
    """Pixel (row centre cy, column j) against edge ed: +1 all samples on the polygon side, -1 none, 0 some.

    The same arithmetic as the per-pixel test, so the decision is identical;
    along a row it is monotone in j, which makes the sets below intervals.
    """
    ax, ay, dx, dy, flip, half = ed
    ec = dx * (cy - ay) - dy * ((j + 0.5) - ax)
    r = 1 if ec > half else (-1 if ec < -half else 0)
    return -r if flip != 0.0 else r


@jit
def _first(ed, cy, lo, hi, guess, want_ge, level):
    """Smallest j in [lo, hi] with (side >= level) == want_ge, given that predicate is monotone rising in j."""
    j = min(max(guess, lo), hi)
    while j > lo and (_side(ed, cy, j - 1) >= level) == want_ge:
        j -= 1
    while j < hi and (_side(ed, cy, j) >= level) != want_ge:
        j += 1
    return j


@jit
def _row_spans(ed, cy, lo, hi, flo, fhi):
    """Narrow the row's not-excluded span [lo, hi) and fully-inside span [flo, fhi) by edge ed.

    Starting points come from the linear edge function; the walk in _first
    makes the ends exact against _side (at most a few steps).
    """
    ax, ay, dx, dy, flip, half = ed
    s = -1.0 if flip != 0.0 else 1.0
    slope = -s * dy  # oriented edge value grows by this per pixel to the right
    if slope == 0.0:
        c = _side(ed, cy, lo)
        if c < 0:
            return lo, lo, flo, flo
        if c == 0:
            return lo, hi, hi, hi
        return lo, hi, flo, fhi
    g0 = s * (dx * (cy - ay) - dy * (0.5 - ax))  # oriented value at column 0
    lim = 1e9
    a = min(max((-half - g0) / slope, -lim), lim)  # column where the value crosses -half
    b = min(max((half - g0) / slope, -lim), lim)  # ... and +half
    if slope > 0:  # excluded on the left, full on the right
        lo = _first(ed, cy, lo, hi, int(math.floor(a)), True, 0)
        flo = max(flo, _first(ed, cy, lo, hi, int(math.floor(b)), True, 1))
    else:  # full on the left, excluded on the right: predicates fall, so search their negation
        hi = _first(ed, cy, lo, hi, int(math.floor(a)), False, 0)
        fhi = min(fhi, _first(ed, cy, lo, hi, int(math.floor(b)), False, 1))
    return lo, hi, flo, fhi


# -- discs: round caps and joins ---------------------------------------------------
#
# A disc primitive keeps its centre and radius in one edge row (AX, AY, DX; DY = the padding below).
# Sample b of pixel (i, j) is inside when (j + 0.5 + ox_b - cx)^2 + (i + 0.5 + oy_b - cy)^2 < r^2: one
# distance test per sample. Pixel and tile shortcuts compare the centre distance against r -+ (the
# pixel's sample radius + a padding larger than the rounding of the distances), so they agree with the
# per-sample test.

#: Largest distance of a sample from its pixel centre, for every pattern (the pixel's half diagonal).
SAMPLE_RADIUS = math.sqrt(2.0) / 2.0


@jit
def setup_discs(cx, cy, r, W, H, edges, first, bbox):
    """Disc k -> edges[first + k] (centre, radius, padding) and its clipped pixel box bbox[k] (empty for r <= 0)."""
    for k in range(len(cx)):
        e = edges[first + k]
        e[AX] = cx[k]
        e[AY] = cy[k]
        e[DX] = r[k]
        # relative rounding of centre differences and squares, far above the few roundings involved
        e[DY] = (abs(cx[k]) + abs(cy[k]) + r[k] + W + H) * 1e-12 + 1e-9
        bbox[k, 0] = 0
        bbox[k, 1] = 0
        bbox[k, 2] = 0
        bbox[k, 3] = 0
        if not (r[k] > 0.0):
            continue
        bbox[k, 0] = max(int(math.floor(max(cy[k] - r[k], -1.0))), 0)
        bbox[k, 1] = min(int(math.ceil(min(cy[k] + r[k], H + 1.0))), H)
        bbox[k, 2] = max(int(math.floor(max(cx[k] - r[k], -1.0))), 0)
        bbox[k, 3] = min(int(math.ceil(min(cx[k] + r[k], W + 1.0))), W)


@jit
def classify_disc(edges, e, r0, r1, c0, c1):
    """+1 when disc e holds every sample of pixels [r0, r1) x [c0, c1), -1 none, 0 some."""
    cx, cy, r, pad = edges[e, AX], edges[e, AY], edges[e, DX], edges[e, DY]
    nx = min(max(cx, c0), c1) - cx  # nearest point of the box
    ny = min(max(cy, r0), r1) - cy
    if math.sqrt(nx * nx + ny * ny) > r + pad:
        return -1
    fx = max(abs(c0 - cx), abs(c1 - cx))  # farthest corner
    fy = max(abs(r0 - cy), abs(r1 - cy))
    if math.sqrt(fx * fx + fy * fy) < r - pad:
        return 1
    return 0


# -- how the rasterizers write ------------------------------------------------------------------------------
#
# The rasterizers below write their masks through write_span / write_pixel to one of two destinations, chosen
# by ``over``:
#
# - a mask buffer (``over`` false): pixel (i, j) ORs its mask into buf[i - oy0, j - ox0] (uint64, 2-D);
# - the premultiplied float canvas (``over`` true): the mask's coverage popcount / N composites colour ``paint``
#   = (r a, g a, b a, a, 1/N) source-over onto canvas[i, j] (composite.over_premul): the fused path for a
#   shape made of one primitive, with no mask buffer.
#
# Callers pass ``over`` as the literal True or False, so numba compiles one copy of each rasterizer per
# destination with the other branch removed: as a run-time flag the scenes measured 15-25 % slower. Every
# other argument must not be a literal (numba compiles a copy per literal value too): offsets are int64
# variables (kernels/tiles.py's _ORIGIN where they are 0). write_span and write_pixel are inlined in numba's
# IR (a few call sites each): as plain calls their array arguments measured slower.


@jit_inline
def write_span(buf, oy0, ox0, canvas, paint, over, i, j0, j1, full):
    """Pixels [j0, j1) of row i fully covered (``full``: the all-samples mask)."""
    if over and paint[3] >= 1.0:  # opaque: source-over at full coverage is the colour (the same float32 values)
        for j in range(j0, j1):
            px = canvas[i, j]
            px[0], px[1], px[2], px[3] = paint[0], paint[1], paint[2], paint[3]
    elif over:
        for j in range(j0, j1):
            over_premul(canvas, i, j, 1.0, paint)
    else:
        for j in range(j0, j1):
            buf[i - oy0, j - ox0] = full


@jit_inline
def write_pixel(buf, oy0, ox0, canvas, paint, over, i, j, m):
    """Pixel (i, j) with sample mask m (not zero)."""
    if over:
        over_premul(canvas, i, j, popcount64(m) * paint[4], paint)
    else:
        buf[i - oy0, j - ox0] |= m


class EdgeEval(NamedTuple):
    """How the rasterizers evaluate sample masks (one per render; see glyphmask.tiler.tiles.run)."""

    ox: np.ndarray  #: (N,) float64 sample offsets from the pixel centre, x
    oy: np.ndarray  #: (N,) float64 ... and y
    use_table: bool  #: Hough table (build_table) for edge masks, else exact evaluation
    table: np.ndarray  #: build_table's table, uint64
    R: float  #: build_table's R
    inv_dd: float  #: build_table's distances / (2R)
    skip: bool  #: tile and pixel skipping (False: every edge at every sample, the benchmark's baseline)
    kb: np.ndarray  #: scratch (max edges, N) float64
    part: np.ndarray  #: scratch (max edges,) int64


@jit
def raster_prim(edges, e0, e1, r0, r1, c0, c1, ev, buf, oy0, ox0, canvas, paint, over, stats):
    """The convex polygon with edges [e0, e1) over a pixel box, written to a mask buffer or the canvas (see
    write_pixel); ``ev``: an EdgeEval.

    With ``ev.skip``, edges holding the whole box are dropped first and pixels
    fully inside an edge take its full mask without per-sample work; without
    it every edge is evaluated at every sample.
    """
    ox, oy, use_table, table, R, inv_dd, skip, kb, part = ev
    n = len(ox)
    full = full_mask(n)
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
            write_span(buf, oy0, ox0, canvas, paint, over, i, c0, c1, full)
        stats[PIXELS_FULL] += (r1 - r0) * (c1 - c0)
        return
    for i in range(r0, r1):
        cy = i + 0.5
        lo, hi, flo, fhi = c0, c1, c1, c1
        if skip:
            flo = c0  # spans: pixels outside [lo, hi) are excluded, pixels in [flo, fhi) fully inside
            for q in range(np_):
                lo, hi, flo, fhi = _row_spans(_span_edge(edges, part[q]), cy, lo, hi, flo, fhi)
                if lo >= hi:
                    break
            if lo >= hi:
                continue
            flo, fhi = max(flo, lo), min(fhi, hi)
            if flo < fhi:
                write_span(buf, oy0, ox0, canvas, paint, over, i, flo, fhi, full)
                stats[PIXELS_FULL] += fhi - flo
            else:
                flo, fhi = hi, hi
        for j in range(lo, hi):
            if j == flo:
                continue
            if flo < j < fhi:
                continue
            cx = j + 0.5
            m = full
            evaluated = False
            for q in range(np_):
                e = part[q]
                ec = edges[e, DX] * (cy - edges[e, AY]) - edges[e, DY] * (cx - edges[e, AX])
                half = edges[e, HALF]
                if skip and ec > half:
                    cm = full
                elif skip and ec < -half:
                    cm = np.uint64(0)
                else:
                    evaluated = True
                    horiz = edges[e, HORIZ] != 0.0
                    tr = int(edges[e, ROW])
                    if use_table and tr >= 0:
                        cm = _table_bits(ec, kb, q, n, horiz, edges[e, INVL], tr, table, R, inv_dd, stats)
                    else:
                        cm = _exact_bits(ec, kb, q, n, horiz)
                if edges[e, FLIP] != 0.0:
                    cm = ~cm & full
                m &= cm
                if m == np.uint64(0):
                    break
            if evaluated:
                stats[PIXELS_EVALUATED] += 1
            else:
                stats[PIXELS_FULL] += 1
            if m != np.uint64(0):
                write_pixel(buf, oy0, ox0, canvas, paint, over, i, j, m)


@jit
def raster_disc(edges, e, r0, r1, c0, c1, ox, oy, buf, oy0, ox0, canvas, paint, over, stats):
    """Disc e over a pixel box, written to a mask buffer or the canvas (see write_pixel).

    Per row, the columns whose centres are within r - SAMPLE_RADIUS - pad are full (a span), those
    beyond r + SAMPLE_RADIUS + pad are empty; the rest test each sample.
    """
    n = len(ox)
    full = full_mask(n)
    cx, cy, r, pad = edges[e, AX], edges[e, AY], edges[e, DX], edges[e, DY]
    r_in = r - SAMPLE_RADIUS - pad
    r_out = r + SAMPLE_RADIUS + pad
    rr = r * r
    for i in range(r0, r1):
        dy = i + 0.5 - cy
        if abs(dy) >= r_out:
            continue
        w = math.sqrt(r_out * r_out - dy * dy)
        lo = max(c0, int(math.floor(cx - w - 0.5)))
        hi = min(c1, int(math.ceil(cx + w - 0.5)) + 1)
        flo, fhi = hi, hi
        if abs(dy) < r_in:
            wi = math.sqrt(r_in * r_in - dy * dy)
            flo = max(lo, int(math.ceil(cx - wi - 0.5)))
            fhi = min(hi, int(math.floor(cx + wi - 0.5)) + 1)
            if flo < fhi:
                write_span(buf, oy0, ox0, canvas, paint, over, i, flo, fhi, full)
                stats[PIXELS_FULL] += fhi - flo
            else:
                flo, fhi = hi, hi
        for j in range(lo, hi):
            if flo <= j < fhi:
                continue
            px = j + 0.5 - cx
            m = np.uint64(0)
            for b in range(n):
                sx = px + ox[b]
                sy = dy + oy[b]
                if sx * sx + sy * sy < rr:
                    m |= np.uint64(1) << np.uint64(b)
            stats[PIXELS_EVALUATED] += 1
            if m != np.uint64(0):
                write_pixel(buf, oy0, ox0, canvas, paint, over, i, j, m)
