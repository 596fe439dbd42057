"""COLR v1: a paint graph read into the paint description (glyphmask.colorfont.tables), and its box."""

from __future__ import annotations

import functools
import math
import struct

from .. import config
from .tables import _EXTEND, COMPOSITE_MODES, ColorGlyphError, _palette_color, _Tables

__all__: list[str] = []


def _matrix_of(p, fmt: int):
    """(xx, yx, xy, yy, dx, dy) of a transform paint (static format number ``fmt``)."""
    F = _formats()
    if fmt == F.PaintTransform:
        m = p.Transform
        return (m.xx, m.yx, m.xy, m.yy, m.dx, m.dy)
    if fmt == F.PaintTranslate:
        return (1.0, 0.0, 0.0, 1.0, p.dx, p.dy)
    if fmt in (F.PaintScale, F.PaintScaleAroundCenter, F.PaintScaleUniform, F.PaintScaleUniformAroundCenter):
        sx, sy = (p.scaleX, p.scaleY) if fmt in (F.PaintScale, F.PaintScaleAroundCenter) else (p.scale, p.scale)
        m = (sx, 0.0, 0.0, sy, 0.0, 0.0)
    elif fmt in (F.PaintRotate, F.PaintRotateAroundCenter):
        a = math.radians(p.angle)
        c, s = math.cos(a), math.sin(a)
        m = (c, s, -s, c, 0.0, 0.0)
    else:  # skew: x by -xSkewAngle's tangent (the spec's sign), y by ySkewAngle's
        m = (1.0, math.tan(math.radians(p.ySkewAngle)), math.tan(math.radians(-p.xSkewAngle)), 1.0, 0.0, 0.0)
    if fmt in (
        F.PaintScaleAroundCenter,
        F.PaintScaleUniformAroundCenter,
        F.PaintRotateAroundCenter,
        F.PaintSkewAroundCenter,
    ):
        cx, cy = p.centerX, p.centerY  # translate(c) . m . translate(-c)
        xx, yx, xy, yy = m[:4]
        m = (xx, yx, xy, yy, cx - (xx * cx + xy * cy), cy - (yx * cx + yy * cy))
    return m


@functools.cache
def _formats():
    """fontTools' PaintFormat enum, imported with the first COLR v1 paint (otTables: 25 ms, not at import)."""
    from fontTools.ttLib.tables import otTables as ot

    return ot.PaintFormat


_TRANSFORMS = frozenset(range(12, 32, 2))  # static PaintTransform .. PaintSkewAroundCenter


class _V1Reader:
    """COLR v1 paint graph -> the tuple tree, counting nodes and depth against the bounds."""

    def __init__(self, font, t: _Tables, palette: int, label: str):
        self.font, self.t, self.label = font, t, label
        self.pal = t.palettes[palette] if t.palettes else ()
        self.count = 0
        self.stop_count = 0  # colour stops of every gradient read (a shared ColorLine counts per reference)
        self.held_stops = 0  # colour stops of the distinct ColorLines
        self.lines: dict = {}  # ColorLine -> (stops, extend), by its offset in the table (see _line_key)
        self.active: list[int] = []  # base glyphs being read (a PaintColrGlyph back to one is a cycle)

    def base(self, g: int, depth: int):
        if g in self.active:
            raise ColorGlyphError(f"{self.label}: PaintColrGlyph cycle through gid {g}")
        self.active.append(g)
        p = self.paint(self.t.v1[g], depth)
        self.active.pop()
        clip = self.t.clips.get(self.font.glyph_name(g))
        if clip is not None:
            p = ("clip", (float(clip.xMin), float(clip.yMin), float(clip.xMax), float(clip.yMax)), p)
        return p

    def stops(self, line):
        """(stops, extend) of a ColorLine, read once per glyph however many gradients refer to it (a font may
        point every layer at one ColorLine); its stop count is checked against COLOR_MAX_STOPS before fontTools
        parses a stop, and each reference counts its stops as work (every gradient evaluates them per pixel)."""
        key, n = _line_key(line)
        if n > config.COLOR_MAX_STOPS:
            raise ColorGlyphError(
                f"{self.label}: a ColorLine of {n} colour stops, over the bound of "
                f"{config.COLOR_MAX_STOPS} (config.COLOR_MAX_STOPS)"
            )
        self.stop_count += n
        hit = self.lines.get(key)
        if hit is not None:
            return hit
        stops = sorted(
            (
                (float(s.StopOffset), _palette_color(self.pal, s.PaletteIndex, s.Alpha, self.label))
                for s in line.ColorStop
            ),
            key=lambda s: s[0],
        )
        if not stops:
            raise ColorGlyphError(f"{self.label}: a gradient without colour stops")
        self.held_stops += len(stops)
        hit = self.lines[key] = (tuple(stops), _EXTEND[int(line.Extend)] if int(line.Extend) < 3 else "pad")
        return hit

    def paint(self, p, depth: int):
        self.count += 1
        if self.count > config.COLOR_MAX_PAINTS:
            raise ColorGlyphError(f"{self.label}: more than {config.COLOR_MAX_PAINTS} paints (config.COLOR_MAX_PAINTS)")
        if depth > config.COLOR_MAX_DEPTH:
            raise ColorGlyphError(f"{self.label}: paint depth over {config.COLOR_MAX_DEPTH} (config.COLOR_MAX_DEPTH)")
        fmt = int(p.Format)
        if 3 <= fmt <= 31 and fmt % 2 == 1 and fmt != 11:  # PaintVar*: the default values, no deltas
            fmt -= 1
        F, d = _formats(), depth + 1
        if fmt == F.PaintColrLayers:
            layers = self.t.colr.LayerList.Paint if self.t.colr.LayerList else []
            sub = layers[p.FirstLayerIndex : p.FirstLayerIndex + p.NumLayers]
            return ("layers", tuple(self.paint(q, d) for q in sub))
        if fmt == F.PaintSolid:
            return ("solid", _palette_color(self.pal, p.PaletteIndex, p.Alpha, self.label))
        if fmt == F.PaintLinearGradient:
            stops, ext = self.stops(p.ColorLine)
            return ("linear", stops, ext, *_two_anchors((p.x0, p.y0), (p.x1, p.y1), (p.x2, p.y2)))
        if fmt == F.PaintRadialGradient:
            stops, ext = self.stops(p.ColorLine)
            return (
                "radial",
                stops,
                ext,
                (float(p.x0), float(p.y0)),
                float(p.r0),
                (float(p.x1), float(p.y1)),
                float(p.r1),
            )
        if fmt == F.PaintSweepGradient:
            stops, ext = self.stops(p.ColorLine)
            return ("sweep", stops, ext, (float(p.centerX), float(p.centerY)), float(p.startAngle), float(p.endAngle))
        if fmt == F.PaintGlyph:
            return ("glyph", self.t.names[p.Glyph], self.paint(p.Paint, d))
        if fmt == F.PaintColrGlyph:
            g = self.t.names[p.Glyph]
            if g not in self.t.v1:
                raise ColorGlyphError(f"{self.label}: PaintColrGlyph of {p.Glyph!r}, which has no COLR v1 paint")
            return self.base(g, d)
        if fmt in _TRANSFORMS:
            return ("transform", tuple(float(v) for v in _matrix_of(p, fmt)), self.paint(p.Paint, d))
        if fmt == F.PaintComposite:
            mode = int(p.CompositeMode)
            if not 0 <= mode < len(COMPOSITE_MODES):
                raise ColorGlyphError(f"{self.label}: composite mode {mode} unknown")
            return ("composite", COMPOSITE_MODES[mode], self.paint(p.SourcePaint, d), self.paint(p.BackdropPaint, d))
        raise ColorGlyphError(f"{self.label}: paint format {fmt} not supported")


def _line_key(line) -> tuple:
    """(identity, stop count) of a ColorLine (or VarColorLine). fontTools reads lazily: a ColorLine that no
    attribute was read from still holds its reader, whose offset names the subtable (every reference to one
    ColorLine gets its own object), and whose first bytes are Extend (uint8) and StopCount (uint16): read
    there, the count costs nothing however many stops follow."""
    r = line.__dict__.get("reader")
    if r is not None:
        return ("offset", r.offset), struct.unpack_from(">BH", r.data, r.offset)[1]
    return ("object", id(line)), len(line.ColorStop)


def _two_anchors(p0, p1, p2):
    """COLR v1's linear gradient anchors (p0, p1, p2) -> (p0, p3): the gradient runs from p0 to p3, the
    projection of p1 onto the normal of p0->p2 (colour lines are parallel to p0->p2)."""
    x0, y0 = float(p0[0]), float(p0[1])
    dx1, dy1 = p1[0] - x0, p1[1] - y0
    nx, ny = p2[1] - y0, -(p2[0] - x0)  # perpendicular to p0 -> p2
    nn = nx * nx + ny * ny
    if nn == 0.0:  # p2 == p0: degenerate, the spec draws nothing; keep p1
        return (x0, y0), (float(p1[0]), float(p1[1]))
    k = (dx1 * nx + dy1 * ny) / nn
    return (x0, y0), (x0 + k * nx, y0 + k * ny)


# -- boxes ---------------------------------------------------------------------------


def _apply(m, x, y):
    return m[0] * x + m[2] * y + m[4], m[1] * x + m[3] * y + m[5]


def _mul(a, b):
    """a . b (b applied first)."""
    return (
        a[0] * b[0] + a[2] * b[1],
        a[1] * b[0] + a[3] * b[1],
        a[0] * b[2] + a[2] * b[3],
        a[1] * b[2] + a[3] * b[3],
        a[0] * b[4] + a[2] * b[5] + a[4],
        a[1] * b[4] + a[3] * b[5] + a[5],
    )


IDENTITY = (1.0, 0.0, 0.0, 1.0, 0.0, 0.0)


def _leaves(node, out: set) -> set:
    """Glyph ids of every PaintGlyph under ``node``."""
    kind = node[0]
    if kind == "glyph":
        out.add(node[1])
        _leaves(node[2], out)
    elif kind == "layers":
        for c in node[1]:
            _leaves(c, out)
    elif kind in ("transform", "clip"):
        _leaves(node[2], out)
    elif kind == "composite":
        _leaves(node[2], out)
        _leaves(node[3], out)
    return out


def _box(font, paint) -> tuple | None:
    """Font-unit box of what ``paint`` can cover: glyph boxes under their transforms, cut by clip boxes."""
    gids = sorted(_leaves(paint, set()))
    if gids:
        font.glyph_outlines(gids)  # every layer's outline in one read (glyph_bounds below then reads nothing)

    def walk(node, m):
        kind = node[0]
        if kind == "glyph":
            b = font.glyph_bounds(node[1])
            return None if b is None else _corners(m, b)
        if kind == "layers":
            return _union(walk(c, m) for c in node[1])
        if kind == "transform":
            return walk(node[2], _mul(m, node[1]))
        if kind == "composite":
            return _union((walk(node[2], m), walk(node[3], m)))
        if kind == "clip":
            inner = walk(node[2], m)
            c = _corners(m, node[1])
            if inner is None:
                return None
            b = (max(inner[0], c[0]), max(inner[1], c[1]), min(inner[2], c[2]), min(inner[3], c[3]))
            return b if b[0] < b[2] and b[1] < b[3] else None
        return None  # a fill outside any glyph paints nothing (the spec bounds it by the clip box)

    return walk(paint, IDENTITY)


def _corners(m, b):
    pts = [_apply(m, x, y) for x in (b[0], b[2]) for y in (b[1], b[3])]
    xs, ys = [p[0] for p in pts], [p[1] for p in pts]
    return (min(xs), min(ys), max(xs), max(ys))


def _union(boxes):
    bs = [b for b in boxes if b is not None]
    if not bs:
        return None
    return (min(b[0] for b in bs), min(b[1] for b in bs), max(b[2] for b in bs), max(b[3] for b in bs))
