"""The exact reference of a scene: each item's exact area coverage of its true geometry, composited in float."""

from __future__ import annotations

import math

import numpy as np

__all__ = ["exact_image", "premultiply_color"]


def premultiply_color(rgba) -> np.ndarray:
    """A straight RGBA colour in 0..1 (clamped) -> premultiplied float64 in 0..1."""
    r, g, b, a = (min(max(float(c), 0.0), 1.0) for c in rgba)
    return np.array([r * a, g * a, b * a, a])


def _line_outline(item, steps_per_radian: float | None = None) -> np.ndarray | None:
    """The exact outline (one simple contour) of a straight stroke at its true width; round caps as
    polygons with sagitta under 1e-4 px (well below every error this suite measures)."""
    (x0, y0), (x1, y1) = item.start, item.end
    dx, dy = x1 - x0, y1 - y0
    length = math.hypot(dx, dy)
    h = 0.5 * item.width
    if h <= 0:
        return None
    if length == 0:
        if item.cap == "butt":
            return None
        ux, uy = 1.0, 0.0
    else:
        ux, uy = dx / length, dy / length
    nx, ny = -uy, ux
    if item.cap == "round":
        n = max(8, math.ceil(math.pi / math.acos(max(1.0 - 1e-4 / h, -1.0)))) if h > 1e-4 else 8
        pts = []
        for (cx, cy), sgn in (((x1, y1), 1.0), ((x0, y0), -1.0)):
            base = math.atan2(ny, nx)
            for k in range(n + 1):  # half circle from +n to -n through the cap direction
                t = base - math.pi * k / n if sgn > 0 else base + math.pi - math.pi * k / n
                pts.append((cx + h * math.cos(t), cy + h * math.sin(t)))
        return np.array(pts)
    ext = h if item.cap == "square" else 0.0
    ax, ay = x0 - ux * ext, y0 - uy * ext
    bx, by = x1 + ux * ext, y1 + uy * ext
    return np.array(
        [(ax + nx * h, ay + ny * h), (bx + nx * h, by + ny * h), (bx - nx * h, by - ny * h), (ax - nx * h, ay - ny * h)]
    )


def _ccw(poly: np.ndarray) -> np.ndarray:
    x, y = poly[:, 0], poly[:, 1]
    area = float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))
    return poly if area >= 0 else poly[::-1]


#: Supersampling of overlapping glyphs: 8 x 8 sub-pixels of 64 samples each (4096 per pixel).
_SS = 8


def _text_coverage(item, width: int, height: int) -> np.ndarray:
    """Exact area coverage of the item's glyph outlines (each glyph by glyphmask.fill quality "area").

    Where glyphs overlap (Devanagari headlines, Arabic joins, marks), summing areas would count the
    overlap twice, so those pixels take the union from 4096 samples per pixel (64-sample masks on an
    8x finer grid: within about 1/500 of the exact area on an edge).
    """
    from ..raster import coverage, fill_batch

    cov = np.zeros((height, width), np.float64)
    hits = np.zeros((height, width), np.int32)
    paths, sizes, mats, places = [], [], [], []
    for g in item.layout().glyph_list():
        path = g.font.glyph_path(g.gid)
        b = path.bounds()
        if b is None:
            continue
        s = item.size / g.font.units_per_em
        left = max(math.floor(g.x + b[0] * s) - 1, 0)
        right = min(math.ceil(g.x + b[2] * s) + 1, width)
        top = max(math.floor(g.y - b[3] * s) - 1, 0)
        bottom = min(math.ceil(g.y - b[1] * s) + 1, height)
        if right <= left or bottom <= top:
            continue
        paths.append(path)
        sizes.append((right - left, bottom - top))
        mats.append((s, 0.0, 0.0, -s, g.x, g.y))
        places.append((top, left))
    if not paths:
        return cov
    local = [(m[0], 0.0, 0.0, m[3], m[4] - left, m[5] - top) for m, (top, left) in zip(mats, places)]
    for c, (top, left), (w, h) in zip(fill_batch(paths, sizes, transforms=local, quality="area"), places, sizes):
        cov[top : top + h, left : left + w] += c
        hits[top : top + h, left : left + w] += c > 0
    shared = hits > 1
    if shared.any():
        rows, cols = np.nonzero(shared)
        t0, t1, l0, l1 = rows.min(), rows.max() + 1, cols.min(), cols.max() + 1
        k = _SS
        inside = np.zeros(((t1 - t0) * k, (l1 - l0) * k), np.uint64)
        jobs, jsizes, jmats, jplaces = [], [], [], []
        for path, m, (top, left), (w, h) in zip(paths, mats, places, sizes):
            a0, a1, b0, b1 = max(top, t0), min(top + h, t1), max(left, l0), min(left + w, l1)
            if a1 <= a0 or b1 <= b0:
                continue
            jobs.append(path)
            jsizes.append(((b1 - b0) * k, (a1 - a0) * k))
            jmats.append((m[0] * k, 0.0, 0.0, m[3] * k, (m[4] - b0) * k, (m[5] - a0) * k))
            jplaces.append(((a0 - t0) * k, (b0 - l0) * k))
        for mk, (y, x), (w, h) in zip(fill_batch(jobs, jsizes, transforms=jmats, quality="mask64"), jplaces, jsizes):
            inside[y : y + h, x : x + w] |= mk  # the union of the glyphs' sample sets, per sample
        fine = coverage(inside).astype(np.float64)
        ss = fine.reshape(t1 - t0, k, l1 - l0, k).mean(axis=(1, 3))
        win = shared[t0:t1, l0:l1]
        cov[t0:t1, l0:l1][win] = ss[win]
    return np.minimum(cov, 1.0)


def _stroked_coverage(item, width: int, height: int) -> np.ndarray:
    """Coverage of a text item's stroked glyphs (outline text: each glyph grown by stroke_width px, round
    joins), from 4096 samples per pixel: 64-sample masks on an 8x finer grid of each glyph's fill OR its
    outline (flattened at the fine scale, 1/1024 px) swept by a disc of 8 x stroke_width, the union over all
    glyphs taken per sample. There is no closed form for the area of a grown outline; the sweep is checked
    against a per-sample distance twin (tests/test_stroke_text.py), and 4096 samples put an edge pixel within
    about 1/500 of its area."""
    from ..flatten import flatten
    from ..glyphstroke import sweep_segments
    from ..raster import coverage, fill_batch

    k, r = _SS, item.stroke_width
    cov = np.zeros((height, width), np.float64)
    x0, y0, x1, y1 = item.bounds()
    t0, t1 = max(math.floor(y0) - 1, 0), min(math.ceil(y1) + 1, height)
    l0, l1 = max(math.floor(x0) - 1, 0), min(math.ceil(x1) + 1, width)
    if t1 <= t0 or l1 <= l0:
        return cov
    inside = np.zeros(((t1 - t0) * k, (l1 - l0) * k), np.uint64)
    paths, sizes, mats, places = [], [], [], []
    for g in item.layout().glyph_list():
        path = g.font.glyph_path(g.gid)
        b = path.bounds()
        if b is None:
            continue
        s = item.size / g.font.units_per_em
        gl, gr = max(math.floor(g.x + b[0] * s - r) - 1, l0), min(math.ceil(g.x + b[2] * s + r) + 1, l1)
        gt, gb = max(math.floor(g.y - b[3] * s - r) - 1, t0), min(math.ceil(g.y - b[1] * s + r) + 1, t1)
        if gr <= gl or gb <= gt:
            continue
        paths.append(path)
        sizes.append(((gr - gl) * k, (gb - gt) * k))
        mats.append((s * k, 0.0, 0.0, -s * k, (g.x - gl) * k, (g.y - gt) * k))
        places.append(((gt - t0) * k, (gl - l0) * k))
    if not paths:
        return cov
    segs = [flatten(p, m) for p, m in zip(paths, mats)]
    off = np.concatenate(([0], np.cumsum([len(sg) for sg in segs])))
    swept = sweep_segments(np.concatenate(segs), off, np.array(sizes), r * k, 64)
    for f, sw, (y, x), (w, h) in zip(fill_batch(paths, sizes, transforms=mats, quality="mask64"), swept, places, sizes):
        inside[y : y + h, x : x + w] |= f | sw
    fine = coverage(inside).astype(np.float64)
    cov[t0:t1, l0:l1] = fine.reshape(t1 - t0, k, l1 - l0, k).mean(axis=(1, 3))
    return cov


def _item_coverages(item, width: int, height: int):
    """[(coverage (H, W) float64, premultiplied colour (4,))] of one item's exact geometry, or None."""
    from .. import scene as sc
    from ..path import Path
    from ..raster import fill

    def area(path, rule="nonzero"):
        return np.asarray(fill(path, width, height, fill_rule=rule, quality="area"), np.float64)

    if isinstance(item, sc.Triangle):
        return [(area(Path.from_polygons([_ccw(sc.snap(item.points))])), premultiply_color(item.color))]
    if isinstance(item, sc.Mesh):
        tris = sc.snap(item.vertices)[item.triangles]
        if item.colors is None:
            return [(np.minimum(area(Path.from_polygons([_ccw(t) for t in tris])), 1.0), premultiply_color(item.color))]
        return [(area(Path.from_polygons([_ccw(t)])), premultiply_color(c)) for t, c in zip(tris, item.colors)]
    if isinstance(item, sc.Line):
        poly = _line_outline(item)
        return [] if poly is None else [(area(Path.from_polygons([poly])), premultiply_color(item.color))]
    if isinstance(item, sc.PathItem):
        return [(area(item.path, item.fill_rule), premultiply_color(item.color))]
    if isinstance(item, (sc.Rect, sc.Circle, sc.Ellipse)):  # the path each fills (a rect's polygon is exact)
        return [(area(item.path), premultiply_color(item.color))]
    if isinstance(item, sc.Transformed):  # fills: the transformed geometry (polygons snapped after it, as drawn)
        inner, path = item.item, item.fill_path()
        if path is None and isinstance(inner, (sc.Triangle, sc.Rect)):
            pts = inner.points if isinstance(inner, sc.Triangle) else inner.corners()
            a, b, c, d, e, f = item.transform
            moved = np.stack([a * pts[:, 0] + c * pts[:, 1] + e, b * pts[:, 0] + d * pts[:, 1] + f], axis=1)
            path = Path.from_polygons([_ccw(sc.snap(moved))])
        if path is None:
            return None
        color = inner.color  # type: ignore[attr-defined]  # every fill item the transform wraps has a color
        return [(area(path, getattr(inner, "fill_rule", "nonzero")), premultiply_color(color))]
    if isinstance(item, sc.TextItem):
        filled = [(_text_coverage(item, width, height), premultiply_color(item.color))]
        if item.stroke_width <= 0:
            return filled
        stroke = item.color if item.stroke_color is None else item.stroke_color  # under the fill, as drawn
        return [(_stroked_coverage(item, width, height), premultiply_color(stroke))] + (
            [] if stroke == item.color else filled
        )
    return None  # polylines and stroked paths (overlapping pieces), unknown item types: no exact reference


def exact_image(scene, reference: dict | None = None) -> np.ndarray | None:
    """The exact reference of a scene: premultiplied float64 (H, W, 4) in 0..255, or None.

    Each item's exact area coverage (glyphmask.fill quality="area" of its true geometry: snapped
    triangle vertices as in the SVG, strokes at their true width, glyph outlines) composited
    source-over in float. With "samples" compositing, items are taken as disjoint and resolved per
    area (the seam-free result). ``reference`` ({"d", "fill_rule", "color"}) replaces the items by
    one path (cases whose own items overlap, e.g. self-intersecting stars). None when an item has no
    exact reference (polylines).
    """
    from ..path import Path
    from ..raster import fill
    from ..scene import load_scene

    sc = load_scene(scene)
    H, W = sc.height, sc.width
    out = np.zeros((H, W, 4), np.float64)
    if sc.background is not None:
        out[:] = premultiply_color(sc.background)
    if reference is not None:
        from ..color import parse_color

        cov = np.asarray(
            fill(Path.from_svg(reference["d"]), W, H, fill_rule=reference.get("fill_rule", "nonzero"), quality="area"),
            np.float64,
        )
        parts = [(cov, premultiply_color(parse_color(reference.get("color", "#000"))))]
    else:
        parts = []
        for it in sc.items:
            p = _item_coverages(it, W, H)
            if p is None:
                return None
            parts += p
    if sc.compositing == "samples":
        bg = out.copy()
        acc = np.zeros((H, W, 4))
        total = np.zeros((H, W, 1))
        for cov, col in parts:
            c = cov[..., None]
            acc += c * (col + bg * (1.0 - col[3]))
            total += c
        out = acc + bg * np.maximum(1.0 - total, 0.0)
    else:
        for cov, col in parts:
            c = cov[..., None]
            out = col * c + out * (1.0 - col[3] * c)
    return out * 255.0
