"""Slow, obviously correct twins of the kernels, for property tests to compare against."""

from __future__ import annotations

import numpy as np

from glyphmask.kernels.fill import EXACT_RANGE, MAX_SLOPE
from glyphmask.samples import pattern

# ---------------------------------------------------------------------------
# Core rasterizer twins


def inside_samples(segs: np.ndarray, width: int, height: int, samples: int, fill_rule: str) -> np.ndarray:
    """Per-sample point-in-polygon by winding number: bool (height, width, samples).

    A sample at (sx, sy) counts an edge (ordered top to bottom) when
    ya <= sy < yb and the sample lies at or right of the edge: its edge function
    E = dx (sy - ya) - dy (sx - xa) <= 0, (dx, dy) = (xb - xa, yb - ya) (exact
    for vertices on the 2^-8 grid, as the half-plane masks evaluate it), for an
    edge with every coordinate within EXACT_RANGE and a slope below MAX_SLOPE;
    a farther edge when its rounded crossing xi = xa + (sy - ya) * slope <= sx.
    The tie rule the fill kernels document.
    """
    pos = pattern(samples).positions
    jj, ii = np.meshgrid(np.arange(width), np.arange(height))
    sx = jj[:, :, None] + pos[None, None, :, 0]
    sy = ii[:, :, None] + pos[None, None, :, 1]
    wind = np.zeros(sx.shape, np.int64)
    for x0, y0, x1, y1 in np.asarray(segs, np.float64).reshape(-1, 4):
        if y0 == y1:
            continue
        d = 1 if y0 < y1 else -1
        xa, ya, xb, yb = (x0, y0, x1, y1) if y0 < y1 else (x1, y1, x0, y0)
        dx, dy = xb - xa, yb - ya
        with np.errstate(over="ignore", invalid="ignore"):  # huge slopes are clamped, as the kernel clamps them
            slope = min(max(dx / dy, -MAX_SLOPE), MAX_SLOPE)
            if max(abs(xa), abs(xb), abs(ya), abs(yb)) <= EXACT_RANGE and abs(slope) < MAX_SLOPE:
                right = dx * (sy - ya) - dy * (sx - xa) <= 0.0
            else:
                right = xa + (sy - ya) * slope <= sx
        hit = (ya <= sy) & (sy < yb) & right
        wind += d * hit
    return wind != 0 if fill_rule == "nonzero" else (wind % 2) == 1


def masks_from_inside(inside: np.ndarray) -> np.ndarray:
    """Pack a bool (H, W, N) array into masks: bit b set where inside[..., b]."""
    n = inside.shape[2]
    dtype = np.uint16 if n == 16 else np.uint64
    weights = np.left_shift(np.ones(n, dtype), np.arange(n, dtype=dtype))
    return np.bitwise_or.reduce(np.where(inside, weights, dtype(0)), axis=2).astype(dtype)


def _clip_polygon(poly, x0, y0, x1, y1):
    """Sutherland-Hodgman clip of a polygon (list of (x, y)) to an axis-aligned box."""

    def clip(pts, inside, cross):
        out = []
        for k in range(len(pts)):
            p, q = pts[k - 1], pts[k]
            if inside(q):
                if not inside(p):
                    out.append(cross(p, q))
                out.append(q)
            elif inside(p):
                out.append(cross(p, q))
        return out

    def at_x(x):
        return lambda p, q: (x, p[1] + (q[1] - p[1]) * (x - p[0]) / (q[0] - p[0]))

    def at_y(y):
        return lambda p, q: (p[0] + (q[0] - p[0]) * (y - p[1]) / (q[1] - p[1]), y)

    pts = list(poly)
    for inside, cross in (
        (lambda p: p[0] >= x0, at_x(x0)),
        (lambda p: p[0] <= x1, at_x(x1)),
        (lambda p: p[1] >= y0, at_y(y0)),
        (lambda p: p[1] <= y1, at_y(y1)),
    ):
        if not pts:
            break
        pts = clip(pts, inside, cross)
    return pts


def _signed_area(pts):
    a = 0.0
    for k in range(len(pts)):
        (x0, y0), (x1, y1) = pts[k - 1], pts[k]
        a += x0 * y1 - x1 * y0
    return 0.5 * a


def exact_area(polygons, width: int, height: int) -> np.ndarray:
    """Exact covered area per pixel by clipping each polygon to each pixel square.

    Exact for contours that do not overlap (holes of opposite orientation
    subtract); returns |sum of signed areas| per pixel.
    """
    out = np.zeros((height, width))
    for i in range(height):
        for j in range(width):
            s = 0.0
            for poly in polygons:
                s += _signed_area(_clip_polygon([tuple(map(float, p)) for p in poly], j, i, j + 1, i + 1))
            out[i, j] = abs(s)
    return out


def supersample(polygons, width: int, height: int, n: int = 64, fill_rule: str = "nonzero") -> np.ndarray:
    """Coverage by an n x n regular grid of point samples per pixel (winding numbers)."""
    segs = []
    for poly in polygons:
        p = np.asarray(poly, np.float64)
        q = np.roll(p, -1, axis=0)
        segs.append(np.concatenate([p, q], axis=1))
    segs = np.concatenate(segs)
    t = (np.arange(n) + 0.5) / n
    sx = (np.arange(width)[:, None] + t[None, :]).reshape(-1)
    sy = (np.arange(height)[:, None] + t[None, :]).reshape(-1)
    X, Y = np.meshgrid(sx, sy)
    wind = np.zeros(X.shape, np.int64)
    for x0, y0, x1, y1 in segs:
        if y0 == y1:
            continue
        d = 1 if y0 < y1 else -1
        xa, ya, xb, yb = (x0, y0, x1, y1) if y0 < y1 else (x1, y1, x0, y0)
        xi = xa + (Y - ya) * (xb - xa) / (yb - ya)
        wind += d * ((ya <= Y) & (Y < yb) & (xi <= X))
    ins = wind != 0 if fill_rule == "nonzero" else (wind % 2) == 1
    return ins.reshape(height, n, width, n).mean(axis=(1, 3))


# ---------------------------------------------------------------------------
# Scene twins (half-plane masks): per-sample exact point-in-triangle tests


def _snap_int(v) -> int:
    """A coordinate snapped as glyphmask.scene.snap does, as an exact integer count of 2^-8 px."""
    from glyphmask import config

    s = 2**config.VERTEX_SNAP_BITS
    return int(np.round(float(v) * s))  # exact: v * 2^8 is scaled exactly, round gives an integer-valued float


def inside_triangle_samples(tri, width: int, height: int, samples: int = 16) -> np.ndarray:
    """bool (height, width, samples): sample inside the snapped triangle, exact integer arithmetic.

    A sample p is inside when, for every directed edge u -> v of the
    counter-clockwise (positive area) triangle, E = (v - u) x (p - u) > 0, or
    E == 0 and the edge points up (dy < 0) or is horizontal pointing right:
    the sign of E at p + (eps, eps^2), a symbolic perturbation that puts every
    sample of a triangulation in exactly one triangle. Zero-area triangles
    contain nothing.
    """
    from glyphmask import config

    s = 2**config.VERTEX_SNAP_BITS
    (ax, ay), (bx, by), (cx, cy) = [(_snap_int(x), _snap_int(y)) for x, y in tri]
    area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
    out = np.zeros((height, width, samples), bool)
    if area == 0:
        return out
    if area < 0:
        bx, by, cx, cy = cx, cy, bx, by
    pos = pattern(samples).positions
    # sample coordinates in 2^-8 px units, exact integers (positions are odd multiples of 1/32 or 1/128)
    px = (np.arange(width)[None, :, None] * s + np.rint(pos[:, 0] * s).astype(np.int64)[None, None, :]).astype(object)
    py = (np.arange(height)[:, None, None] * s + np.rint(pos[:, 1] * s).astype(np.int64)[None, None, :]).astype(object)
    px = np.broadcast_to(px, out.shape)
    py = np.broadcast_to(py, out.shape)
    ok = np.ones(out.shape, bool)
    for (ux, uy), (vx, vy) in (((ax, ay), (bx, by)), ((bx, by), (cx, cy)), ((cx, cy), (ax, ay))):
        dx, dy = vx - ux, vy - uy
        e = dx * (py - uy) - dy * (px - ux)
        tie = dy < 0 or (dy == 0 and dx > 0)
        ok &= (e > 0) | ((e == 0) & tie) if tie else (e > 0)
    return ok


def triangle_sample_counts(tris, width: int, height: int, samples: int = 16) -> np.ndarray:
    """int (height, width, samples): how many triangles contain each sample (the naive twin)."""
    out = np.zeros((height, width, samples), np.int64)
    for t in tris:
        out += inside_triangle_samples(t, width, height, samples)
    return out


def unpack_masks(masks: np.ndarray, samples: int) -> np.ndarray:
    """bool (H, W, samples) from masks: [..., b] is bit b."""
    m = np.asarray(masks).astype(np.uint64)
    return ((m[..., None] >> np.arange(samples, dtype=np.uint64)) & np.uint64(1)).astype(bool)


# ---------------------------------------------------------------------------
# Text painting twin


def shade(cov, fg, bg, gamma=1.0, linear=False):
    """Colour fg over bg by coverage, straight-alpha uint8 RGBA (the blend, per pixel, in numpy)."""

    def lin(v):
        return v / 12.92 if v <= 0.04045 else ((v + 0.055) / 1.055) ** 2.4

    fg, bg = list(fg), list(bg)
    if linear:
        fg[:3] = [lin(v) for v in fg[:3]]
        bg[:3] = [lin(v) for v in bg[:3]]
    c = np.asarray(cov, np.float64)
    c = np.where(c > 0, c ** (1.0 / gamma), 0.0)
    sa = fg[3] * c
    k = bg[3] * (1.0 - sa)
    a = sa + k
    out = np.zeros(c.shape + (4,), np.uint8)
    safe = np.where(a > 0, a, 1.0)
    for ch in range(3):
        v = np.clip((fg[ch] * sa + bg[ch] * k) / safe, 0.0, 1.0)
        if linear:
            v = np.where(v <= 0.0031308, 12.92 * v, 1.055 * v ** (1 / 2.4) - 0.055)
        out[..., ch] = np.where(a > 0, np.floor(v * 255.0 + 0.5), 0)
    out[..., 3] = np.where(a > 0, np.floor(np.minimum(a, 1.0) * 255.0 + 0.5), 0)
    return out


def disc_samples(cx: float, cy: float, r: float, width: int, height: int, samples: int = 16) -> np.ndarray:
    """Per-sample disc test, bool (height, width, samples): (px + ox)^2 + (py + oy)^2 < r^2 with px, py the
    pixel centre minus the centre and o the sample's offset from the pixel centre (the kernel's arithmetic)."""
    o = pattern(samples).positions - 0.5
    jj, ii = np.meshgrid(np.arange(width), np.arange(height))
    sx = (jj + 0.5 - cx)[:, :, None] + o[None, None, :, 0]
    sy = (ii + 0.5 - cy)[:, :, None] + o[None, None, :, 1]
    return sx * sx + sy * sy < r * r


# ---------------------------------------------------------------------------
# PNG palette twin


def palette_scanlines(px: np.ndarray):
    """(palette in order of first appearance, (H, W + 1) filter-0 index scanlines), or None past 256 colours."""
    flat = px.ravel()
    values, first, inverse = np.unique(flat, return_index=True, return_inverse=True)
    if len(values) > 256:
        return None
    order = np.argsort(first)  # by first appearance
    rank = np.empty(len(values), np.int64)
    rank[order] = np.arange(len(values))
    raw = np.zeros((px.shape[0], px.shape[1] + 1), np.uint8)
    raw[:, 1:] = rank[inverse].reshape(px.shape)
    return values[order], raw


def pack_scanlines(raw: np.ndarray, bits: int) -> np.ndarray:
    """8-bit index scanlines -> ``bits`` per pixel, high bits first, rows padded with zeros."""
    idx = raw[:, 1:].astype(np.uint8)
    bitplanes = np.unpackbits(idx[..., None], axis=2)[..., 8 - bits :]  # (H, W, bits), MSB first
    packed = np.packbits(bitplanes.reshape(idx.shape[0], -1), axis=1)
    return np.concatenate([raw[:, :1], packed], axis=1)


# ---------------------------------------------------------------------------
# Window-draw twin (kernels/window.py)


def window_counts(
    masks: np.ndarray, x0: int, y0: int, h: int, v: int, width: int, height: int, samples: int
) -> np.ndarray:
    """int (height, width): samples of a cached mask image drawn with texel (0, 0) at pixel (x0, y0), shifted
    right by h / samples px and down by v / samples px: each set sample moves with the image and is counted in
    the output pixel it lands in (no shift tables; the canvas clips)."""
    pos = pattern(samples).positions
    r, c, b = np.nonzero(unpack_masks(masks, samples))
    j = x0 + np.floor(c + pos[b, 0] + h / samples).astype(np.int64)  # exact: all terms are multiples of 2^-7
    i = y0 + np.floor(r + pos[b, 1] + v / samples).astype(np.int64)
    keep = (i >= 0) & (i < height) & (j >= 0) & (j < width)
    out = np.zeros((height, width), np.int64)
    np.add.at(out, (i[keep], j[keep]), 1)
    return out


# ---------------------------------------------------------------------------
# Outline text twin (stroke_width)


def outline_distance(segs: np.ndarray, width: int, height: int, samples: int = 16) -> np.ndarray:
    """float (height, width, samples): each sample's distance to the nearest segment (x0, y0, x1, y1 rows)."""
    pos = pattern(samples).positions
    jj, ii = np.meshgrid(np.arange(width), np.arange(height))
    sx = jj[:, :, None] + pos[None, None, :, 0]
    sy = ii[:, :, None] + pos[None, None, :, 1]
    best = np.full(sx.shape, np.inf)
    for x0, y0, x1, y1 in np.asarray(segs, np.float64).reshape(-1, 4):
        dx, dy = x1 - x0, y1 - y0
        ll = dx * dx + dy * dy
        t = np.clip(((sx - x0) * dx + (sy - y0) * dy) / ll, 0.0, 1.0) if ll > 0 else 0.0
        best = np.minimum(best, np.hypot(sx - (x0 + t * dx), sy - (y0 + t * dy)))
    return best


def stroked_samples(segs: np.ndarray, width: int, height: int, radius: float, samples: int = 16):
    """(inside, distance): a stroked glyph's samples, bool (height, width, samples), and each sample's distance
    to the outline. A sample is inside when it is inside the outline (non-zero) or closer than ``radius`` to it."""
    d = outline_distance(segs, width, height, samples)
    return inside_samples(segs, width, height, samples, "nonzero") | (d < radius), d


def shade_layers(layers, bg, gamma=1.0, linear=False):
    """Layers of (coverage, colour) source-over ``bg`` in order (outline text: stroke, then fill), straight-alpha
    uint8 RGBA: the blend per pixel in numpy, float64, premultiplied, in linear light when ``linear``."""

    def lin(v):
        return v / 12.92 if v <= 0.04045 else ((v + 0.055) / 1.055) ** 2.4

    def space(c):
        c = [float(v) for v in c]
        return [lin(v) for v in c[:3]] + [c[3]] if linear else c

    b = space(bg)
    shape = np.shape(layers[0][0])
    acc = np.empty(shape + (4,))
    acc[...] = [b[0] * b[3], b[1] * b[3], b[2] * b[3], b[3]]
    for cov, color in layers:
        c = np.asarray(cov, np.float64)
        c = np.where(c > 0, c ** (1.0 / gamma), 0.0)[..., None]
        f = space(color)
        acc = np.array([f[0] * f[3], f[1] * f[3], f[2] * f[3], f[3]]) * c + acc * (1.0 - f[3] * c)
    a = acc[..., 3]
    out = np.zeros(shape + (4,), np.uint8)
    safe = np.where(a > 0, a, 1.0)
    for ch in range(3):
        v = np.clip(acc[..., ch] / safe, 0.0, 1.0)
        if linear:
            v = np.where(v <= 0.0031308, 12.92 * v, 1.055 * v ** (1 / 2.4) - 0.055)
        out[..., ch] = np.where(a > 0, np.floor(v * 255.0 + 0.5), 0)
    out[..., 3] = np.where(a > 0, np.floor(np.minimum(a, 1.0) * 255.0 + 0.5), 0)
    return out


# ---------------------------------------------------------------------------
# Drawing into images twin (kernels/composite.py over_coverage8 / over_layer; text.draw_text)


def _encode(v):
    return np.where(v <= 0.0031308, 12.92 * v, 1.055 * np.maximum(v, 0.0) ** (1 / 2.4) - 0.055)


def _decode(v):
    return np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4)


def over_premultiplied(dst: np.ndarray, src: np.ndarray, linear: bool = False) -> np.ndarray:
    """Source-over of premultiplied float RGBA ``src`` (H, W, 4) onto the straight uint8 RGBA/RGB image
    ``dst`` (same H, W), per pixel in numpy: a = sa + da (1 - sa), colour = (src + d da (1 - sa)) / a, stored
    half up; RGB images are opaque. Pixels with sa = 0 are left alone. Returns a new array."""
    out = dst.copy()
    d = dst.astype(np.float64) / 255.0
    if linear:
        d[..., :3] = _decode(d[..., :3])
    da = d[..., 3] if dst.shape[2] == 4 else np.ones(dst.shape[:2])
    sa = src[..., 3].astype(np.float64)
    k = da * (1.0 - sa)
    a = sa + k
    safe = np.where(a > 0, a, 1.0)
    touch = sa > 0
    for ch in range(3):
        v = (src[..., ch].astype(np.float64) + d[..., ch] * k) * (1.0 / safe)
        if linear:
            v = _encode(v)
        v = np.where(a > 0, np.floor(np.clip(v, 0.0, 1.0) * 255.0 + 0.5), 0)
        out[..., ch] = np.where(touch, v, dst[..., ch])
    if dst.shape[2] == 4:
        out[..., 3] = np.where(touch, np.where(a > 0, np.floor(np.minimum(a, 1.0) * 255.0 + 0.5), 0), dst[..., 3])
    return out


def over_color(dst: np.ndarray, cov: np.ndarray, fg, gamma: float = 1.0, linear: bool = False) -> np.ndarray:
    """Straight colour fg (0..1, sRGB values) at coverage ``cov`` (raised to 1/gamma) over ``dst``: the
    source fg * sa, sa = fg alpha * coverage, through over_premultiplied."""
    fg = np.array(fg, np.float64)
    if linear:
        fg[:3] = _decode(fg[:3])
    c = np.asarray(cov, np.float64)
    c = np.where(c > 0, c ** (1.0 / gamma), 0.0)
    sa = fg[3] * c
    src = np.stack([fg[0] * sa, fg[1] * sa, fg[2] * sa, sa], axis=-1)
    return over_premultiplied(dst, src, linear)


def over_straight8(dst: np.ndarray, img: np.ndarray, top: int = 0, left: int = 0) -> np.ndarray:
    """A straight uint8 RGBA image ``img`` composited source-over onto ``dst`` at (top, left) (clipped), in
    sRGB values: what a user does with render_text's output. Returns a new array."""
    src = np.zeros(dst.shape[:2] + (4,))
    H, W = dst.shape[:2]
    h, w = img.shape[:2]
    i0, j0, i1, j1 = max(0, top), max(0, left), min(H, top + h), min(W, left + w)
    if i0 < i1 and j0 < j1:
        part = img[i0 - top : i1 - top, j0 - left : j1 - left].astype(np.float64) / 255.0
        src[i0:i1, j0:j1, :3] = part[..., :3] * part[..., 3:]
        src[i0:i1, j0:j1, 3] = part[..., 3]
    return over_premultiplied(dst, src)
