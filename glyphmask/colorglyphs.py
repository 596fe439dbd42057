"""Colour glyphs: COLR v0/v1 and CPAL, CBDT/CBLC and sbix -> a paint description (what to paint, not pixels).

fontTools parses the tables; this module turns one glyph into a small tree of
tuples that glyphmask.paint draws (each leaf outline through the coverage-mask
fill). Nodes, in font units (y up):

- ``("solid", color)``
- ``("linear", stops, extend, (x0, y0), (x1, y1))``: the three anchors of COLR v1
  reduced to two (p2 turns the colour lines; p1 is projected as the spec says)
- ``("radial", stops, extend, (x0, y0), r0, (x1, y1), r1)``: two-circle gradient
- ``("sweep", stops, extend, (cx, cy), start_deg, end_deg)``: counter-clockwise
- ``("glyph", gid, child)``: ``child`` painted inside glyph ``gid``'s outline
- ``("layers", (child, ...))``: painted in order, each source-over the ones before
- ``("transform", (xx, yx, xy, yy, dx, dy), child)``
- ``("composite", mode, source, backdrop)``: mode is a COMPOSITE_MODES name
- ``("clip", (xmin, ymin, xmax, ymax), child)``: a ClipList box

A colour is straight (r, g, b, a) in 0..1, or ``("fg", alpha)`` for palette entry
0xFFFF (the text colour, times alpha); ``stops`` is a tuple of (offset, colour),
``extend`` one of "pad", "repeat", "reflect". COLR v0 layers read as
``("layers", (("glyph", gid, ("solid", colour)), ...))``. Variable paints (Var*)
are read with their default values: glyphmask does not apply COLR variation deltas.

Bitmaps (CBDT formats 17-19, sbix 'png ' and 'dupe') read as a :class:`Bitmap`:
the PNG bytes of the best strike and its box. Every glyph's reading is bounded
(config.COLOR_MAX_PAINTS, COLOR_MAX_DEPTH, COLOR_MAX_BITMAP_PIXELS); past a bound,
or on a cycle or a format glyphmask cannot draw, :class:`ColorGlyphError` (a
FontError) names the font, the glyph and why.
"""

from __future__ import annotations

import functools
import math
import struct
import weakref
from typing import Any, NamedTuple

import numpy as np

from . import config
from ._emoji_data import EMOJI_PRESENTATION
from .font import FontError
from .fonttables import FontTable
from .lru import LRUCache

__all__ = [
    "COMPOSITE_MODES",
    "Bitmap",
    "ColorGlyph",
    "ColorGlyphError",
    "Undrawable",
    "bitmap_scale",
    "classify",
    "color_box",
    "color_formats",
    "color_glyph",
    "color_table",
    "decode_png",
    "defer_to_color_font",
    "ink_box",
    "palette_count",
    "raster_box",
    "warm",
]

#: PaintComposite modes, by their COLR v1 number (all are drawn: Porter-Duff, separable and HSL blends).
COMPOSITE_MODES = (
    "clear",
    "src",
    "dest",
    "src_over",
    "dest_over",
    "src_in",
    "dest_in",
    "src_out",
    "dest_out",
    "src_atop",
    "dest_atop",
    "xor",
    "plus",
    "screen",
    "overlay",
    "darken",
    "lighten",
    "color_dodge",
    "color_burn",
    "hard_light",
    "soft_light",
    "difference",
    "exclusion",
    "multiply",
    "hue",
    "saturation",
    "color",
    "luminosity",
)
_EXTEND = ("pad", "repeat", "reflect")
FOREGROUND = 0xFFFF


class ColorGlyphError(FontError):
    """A colour glyph glyphmask cannot draw (bound exceeded, cycle, unsupported format); names the glyph."""


class Bitmap(NamedTuple):
    """A bitmap glyph: PNG bytes and its box in pixels of its strike (x0, y0 top-left, y down from the pen)."""

    png: bytes
    ppem: float
    x0: float
    y0: float
    width: int
    height: int


class ColorGlyph(NamedTuple):
    """One glyph's colour description: a COLR paint tree or a bitmap, and its box in font units (y up)."""

    paint: tuple | None
    bitmap: Bitmap | None
    box: tuple | None  # (xmin, ymin, xmax, ymax): clip box, or the union of what it paints
    paints: int  # nodes read (the work bound counts these)
    source: str  # "COLRv0", "COLRv1", "CBDT", "sbix"
    stops: int = 0  # colour stops of its gradients, per reference (the work bound counts these)
    held_stops: int = 0  # colour stops held (a ColorLine shared by several gradients once)

    @property
    def nbytes(self) -> int:
        return 200 + 120 * self.paints + 96 * self.held_stops + (len(self.bitmap.png) if self.bitmap else 0)

    @property
    def work(self) -> int:
        """Numpy passes per raster pixel: one per paint node, one per colour stop of each gradient."""
        return self.paints + self.stops


# -- which tables a font has --------------------------------------------------------------


def color_formats(font) -> tuple[str, ...]:
    """The colour formats of ``font``: any of "COLRv0", "COLRv1", "CBDT", "sbix", "SVG" (SVG is not drawn)."""
    return _tables(font).formats


def palette_count(font) -> int:
    """CPAL palettes of ``font`` (0 without CPAL)."""
    return len(_tables(font).palettes)


class _Tables(NamedTuple):
    formats: tuple
    colr: Any  # fontTools otTables.COLR (v1) or None
    v0: dict  # base gid -> ((layer gid, palette index), ...)
    v1: dict  # base gid -> Paint
    clips: dict  # base glyph name -> ClipBox
    palettes: tuple  # of tuples of (r, g, b, a) floats
    strikes: tuple  # bitmap strikes, by ppem: (ppem, {glyph name: glyph}, kind)
    has: np.ndarray  # bool per glyph id: has colour data glyphmask reads (COLR, CBDT, sbix)
    names: dict  # glyph name -> gid
    svg_only: np.ndarray  # bool per glyph id: only an SVG document (not drawn: reported)


_COLOR_TAGS = ("COLR", "CBDT", "sbix", "SVG ")


def _read_tables(font) -> _Tables:
    tags = font._tables
    has = np.zeros(font.num_glyphs, np.bool_)
    v0: dict[int, tuple] = {}
    v1: dict[int, Any] = {}
    clips: dict[str, Any] = {}
    palettes: tuple = ()
    formats, strikes, colr = [], [], None
    if not any(t in tags for t in _COLOR_TAGS):  # most fonts: no glyph names read, nothing parsed
        return _Tables((), None, v0, v1, clips, palettes, (), has, {}, has)
    names = {n: i for i, n in enumerate(font._glyph_order)}
    if "CPAL" in tags:
        palettes = tuple(
            tuple((c.red / 255, c.green / 255, c.blue / 255, c.alpha / 255) for c in p)
            for p in font._decoded("CPAL").palettes
        )
    if "COLR" in tags:
        t = font._decoded("COLR")
        if t.version == 0:
            for base, layers in t.ColorLayers.items():
                v0[names[base]] = tuple((names[r.name], r.colorID) for r in layers)
        else:
            colr = t.table
            if colr.BaseGlyphRecordArray:
                recs = colr.LayerRecordArray.LayerRecord if colr.LayerRecordArray else []
                for b in colr.BaseGlyphRecordArray.BaseGlyphRecord:
                    v0[names[b.BaseGlyph]] = tuple(
                        (names[r.LayerGlyph], r.PaletteIndex)
                        for r in recs[b.FirstLayerIndex : b.FirstLayerIndex + b.NumLayers]
                    )
            if colr.BaseGlyphList:
                for rec in colr.BaseGlyphList.BaseGlyphPaintRecord:
                    v1[names[rec.BaseGlyph]] = rec.Paint
            if colr.ClipList:
                clips = colr.ClipList.clips
        if v0:
            formats.append("COLRv0")
        if v1:
            formats.append("COLRv1")
        for g in (*v0, *v1):
            has[g] = True
    if "CBDT" in tags and "CBLC" in tags:
        cbdt, cblc = font._decoded("CBDT"), font._decoded("CBLC")
        for st, data in zip(cblc.strikes, cbdt.strikeData):
            strikes.append((float(st.bitmapSizeTable.ppemY), data, "CBDT"))
            for n in data:
                has[names[n]] = True
        formats.append("CBDT")
    if "sbix" in tags:
        for ppem, st in font._decoded("sbix").strikes.items():
            strikes.append((float(ppem), st.glyphs, "sbix"))
            for n, g in st.glyphs.items():
                if g.graphicType is not None:
                    has[names[n]] = True
        formats.append("sbix")
    svg = np.zeros(font.num_glyphs, np.bool_)
    if "SVG " in tags:  # only its document index: which glyphs it has (glyphmask does not draw SVG)
        formats.append("SVG")
        b = font._table("SVG ", 10)
        off = struct.unpack_from(">L", b, 2)[0]
        n = struct.unpack_from(">H", b, off)[0] if off + 2 <= len(b) else 0
        for k in range(min(n, (len(b) - off - 2) // 12)):
            first, last = struct.unpack_from(">HH", b, off + 2 + 12 * k)
            svg[first : last + 1] = True
    strikes.sort(key=lambda s: s[0])
    return _Tables(tuple(formats), colr, v0, v1, clips, palettes, tuple(strikes), has, names, svg & ~has)


def _load_tables(font) -> tuple:
    """(tables, None), or (no colour, the FontError's message) for colour tables fontTools cannot read."""
    try:
        return font._once("colour tables", lambda: _read_tables(font)), None
    except FontError as e:
        none = np.zeros(font.num_glyphs, np.bool_)
        return _Tables((), None, {}, {}, {}, (), (), none, {}, none), str(e)


_TABLES = FontTable(_load_tables)  # read once per Font, a failure too (drawn from outlines, reported)
_NO_TABLES = (_Tables((), None, {}, {}, {}, (), (), np.zeros(0, np.bool_), {}, np.zeros(0, np.bool_)), None)


def _tables(font) -> _Tables:
    """The font's colour tables; FontError where they are corrupt (the API functions raise it)."""
    t, err = _TABLES(font)
    if err is not None:
        raise FontError(err)
    return t


def warm(font) -> None:
    """Read ``font``'s colour tables and one glyph (fontTools decodes all of COLR v1's LayerList on first use:
    1.3 s for Noto Color Emoji's 76,764 paints), so that the first colour glyph of a request costs nothing
    extra; the service's warm-up calls it for every served colour font."""
    t = _tables(font)
    g = np.flatnonzero(t.has)
    if g.size:
        try:
            color_glyph(font, int(g[0]))
        except ColorGlyphError:
            pass


def color_table(font) -> np.ndarray:
    """Bool per glyph id of ``font``: True where the glyph has colour data (COLR, CBDT or sbix)."""
    return _tables(font).has


# -- one glyph ---------------------------------------------------------------------------

_GLYPHS = LRUCache("color-glyphs", max_bytes=config.COLOR_GLYPH_CACHE_BYTES)


def color_glyph(font, gid: int, palette: int = 0, size: float | None = None) -> ColorGlyph | None:
    """The colour description of glyph ``gid`` (None: it has no colour data; draw its outline).

    ``palette`` picks a CPAL palette (one the font lacks reads as palette 0, as CSS
    font-palette does). ``size`` (px per em) picks the bitmap strike: the smallest
    at least as large, else the largest. Raises ColorGlyphError where glyphmask
    cannot draw it.
    """
    t = _tables(font)
    g = font._check_gid(gid)
    if not t.has[g]:
        return None
    if not 0 <= palette < len(t.palettes):
        palette = 0
    strike = _strike(font, t, g, size) if t.strikes and g not in t.v1 and g not in t.v0 else None
    key = (font.identity, g, palette, strike)
    hit = _GLYPHS.get(key)
    if hit is None:
        hit = _read_glyph(font, t, g, palette, strike)
        _GLYPHS.put(key, hit)
    return hit


def _glyph_label(font, g: int) -> str:
    try:
        name = font.glyph_name(g)
    except FontError:
        name = f"glyph{g}"
    return f"{font._label}: colour glyph {name!r} (gid {g})"


def _read_glyph(font, t: _Tables, g: int, palette: int, strike) -> ColorGlyph:
    label = _glyph_label(font, g)
    try:
        if g in t.v1:
            r = _V1Reader(font, t, palette, label)
            paint = r.base(g, 0)
            return ColorGlyph(paint, None, _box(font, paint), r.count, "COLRv1", r.stop_count, r.held_stops)
        if g in t.v0:
            pal = t.palettes[palette] if t.palettes else ()
            layers = tuple(("glyph", lg, ("solid", _palette_color(pal, ci, 1.0, label))) for lg, ci in t.v0[g])
            if len(layers) > config.COLOR_MAX_PAINTS:
                raise ColorGlyphError(
                    f"{label}: {len(layers)} layers, over the bound of "
                    f"{config.COLOR_MAX_PAINTS} (config.COLOR_MAX_PAINTS)"
                )
            paint = ("layers", layers)
            return ColorGlyph(paint, None, _box(font, paint), len(layers) + 1, "COLRv0")
        return _read_bitmap(font, t, g, strike, label)
    except ColorGlyphError:
        raise
    except FontError as e:
        raise ColorGlyphError(f"{label}: {e}"[:400]) from None
    except (KeyError, IndexError, AttributeError, TypeError, ValueError, struct.error) as e:
        raise ColorGlyphError(f"{label}: corrupt colour data ({type(e).__name__}: {e})"[:400]) from None


def _palette_color(pal, index: int, alpha: float, label: str):
    if index == FOREGROUND:
        return ("fg", float(alpha))
    if not 0 <= index < len(pal):
        raise ColorGlyphError(f"{label}: palette index {index} outside the palette's {len(pal)} entries")
    r, g, b, a = pal[index]
    return (r, g, b, a * float(alpha))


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


def color_box(font, gid: int) -> tuple | None:
    """Font-unit box (y up) of colour glyph ``gid`` (its largest bitmap strike for bitmaps), or None.

    Raises ColorGlyphError where the glyph cannot be read (layout then keeps its outline box)."""
    cg = color_glyph(font, gid)
    return None if cg is None else cg.box


# -- bitmaps ---------------------------------------------------------------------------


def _strike(font, t: _Tables, g: int, size: float | None):
    """Index into t.strikes of the strike to draw glyph ``g`` at ``size``: the smallest at least as large
    that has the glyph, else the largest that has it; None when no strike has it."""
    name = font.glyph_name(g)
    have = [
        i
        for i, (_, glyphs, kind) in enumerate(t.strikes)
        if name in glyphs and (kind != "sbix" or glyphs[name].graphicType is not None)
    ]
    if not have:
        return None
    if size is None:
        return have[-1]
    for i in have:
        if t.strikes[i][0] >= size:
            return i
    return have[-1]


def _read_bitmap(font, t: _Tables, g: int, strike, label: str) -> ColorGlyph:
    if strike is None:
        raise ColorGlyphError(f"{label}: no bitmap strike has this glyph")
    ppem, glyphs, kind = t.strikes[strike]
    name = font.glyph_name(g)
    bg = glyphs[name]
    if kind == "CBDT":
        fmt = type(bg).__name__.rsplit("_", 1)[-1]
        if fmt not in ("17", "18", "19"):
            raise ColorGlyphError(f"{label}: CBDT bitmap format {fmt} not supported (PNG formats 17-19 are)")
        m = bg.metrics
        png, x0, y0 = bg.imageData, float(m.BearingX), -float(m.BearingY)
    else:
        for _ in range(8):  # 'dupe': the data is another glyph's id
            if bg.graphicType != "dupe":
                break
            bg = glyphs[bg.referenceGlyphName]
        if bg.graphicType != "png ":
            raise ColorGlyphError(
                f"{label}: sbix graphic type {bg.graphicType!r} not supported ('png ' and 'dupe' are)"
            )
        png = bg.imageData
        x0, y0 = float(bg.originOffsetX), None  # the bitmap's bottom edge is at originOffsetY above the pen
    w, h = _png_size(png, label)
    if w * h > config.COLOR_MAX_BITMAP_PIXELS:
        raise ColorGlyphError(
            f"{label}: bitmap {w}x{h} over the bound of {config.COLOR_MAX_BITMAP_PIXELS} "
            "pixels (config.COLOR_MAX_BITMAP_PIXELS)"
        )
    if not ppem > 0:  # a strike's ppem scales it: 0 has no size (and would divide by zero)
        raise ColorGlyphError(f"{label}: bitmap strike of ppem {ppem:g}, expected ppem >= 1")
    decode_png(png, w, h, label)  # a PNG that does not decode is found here: the glyph is drawn from its outline
    if y0 is None:
        y0 = -float(bg.originOffsetY) - h
    s = font.units_per_em / ppem
    box = (x0 * s, -(y0 + h) * s, (x0 + w) * s, -y0 * s)
    return ColorGlyph(None, Bitmap(bytes(png), ppem, x0, y0, w, h), box, 1, kind)


def _png_size(png: bytes, label: str) -> tuple[int, int]:
    if len(png) < 24 or png[:8] != b"\x89PNG\r\n\x1a\n" or png[12:16] != b"IHDR":
        raise ColorGlyphError(f"{label}: bitmap data is not a PNG")
    return struct.unpack(">II", png[16:24])


def bitmap_scale(bm: Bitmap, size: float) -> tuple[int, float, int]:
    """How a bitmap is resampled to ``size`` (glyphmask.paint): (f, k, pad): first reduced by the integer
    factor f (a box average; f > 1 only where the strike is over 32 times the size, so that the padding
    below stays small: ppem 65535 at size 1 would pad by 65536 px), then scaled by k output px per reduced
    source px, from the image padded by ``pad`` transparent px per side (the resampling box starts up to
    one output px before the bitmap, and Pillow's box must lie inside the image)."""
    k = size / bm.ppem
    f = math.ceil(1.0 / (16.0 * k)) if k < 1.0 / 32.0 else 1
    k *= f
    return f, k, math.ceil(1.0 / k) + 1


def decode_png(png: bytes, w: int, h: int, label: str):
    """The PNG decoded by Pillow, premultiplied (mode RGBa: resampling must not bleed hidden colour); its
    size checked against the header's ``w`` x ``h`` (already bounded). ColorGlyphError where it does not decode."""
    import io

    from PIL import Image

    try:
        im = Image.open(io.BytesIO(png))
        if im.size != (w, h):
            raise ValueError(f"PNG is {im.size[0]}x{im.size[1]}, its header said {w}x{h}")
        return im.convert("RGBA").convert("RGBa")
    except Exception as e:  # Pillow raises many kinds on a corrupt PNG
        raise ColorGlyphError(f"{label}: PNG does not decode ({type(e).__name__}: {e})"[:400]) from None


def ink_box(font, gid: int) -> tuple | None:
    """Font-unit ink box of glyph ``gid``: its outline's, grown by its colour glyph's box (layout's ink bounds)."""
    b = font.glyph_bounds(gid)
    if _TABLES(font)[0].has[gid]:
        try:
            b = _union((b, color_box(font, gid)))
        except ColorGlyphError:
            pass  # drawn from its outline (and reported by classify)
    return b


def raster_box(font, gid: int, cg: ColorGlyph, size: float) -> tuple[int, int, int, int] | None:
    """(left, top, width, height) px of the raster of ``cg`` at ``size`` (pen at phase 0; one more pixel
    for any subpixel phase), checked against COLOR_MAX_RASTER_PIXELS and COLOR_MAX_WORK; None: nothing to paint."""
    if cg.box is None:
        return None
    s = size / font.units_per_em
    x0, y0, x1, y1 = cg.box
    left, top = math.floor(x0 * s), math.floor(-y1 * s)
    w, h = math.ceil(x1 * s) + 1 - left, math.ceil(-y0 * s) + 1 - top
    if cg.bitmap is not None:
        f, _, pad = bitmap_scale(cg.bitmap, size)
        bm = cg.bitmap
        padded = (-(-bm.width // f) + 2 * pad) * (-(-bm.height // f) + 2 * pad)
        if padded > config.COLOR_MAX_BITMAP_PIXELS * 2:
            raise ColorGlyphError(
                f"{_glyph_label(font, gid)}: bitmap {bm.width}x{bm.height} at ppem {bm.ppem:g} resampled at size "
                f"{size:g} reads {padded} px with its border, over the bound of {config.COLOR_MAX_BITMAP_PIXELS * 2} "
                "(2 x config.COLOR_MAX_BITMAP_PIXELS)"
            )
    if w * h > config.COLOR_MAX_RASTER_PIXELS:
        raise ColorGlyphError(
            f"{_glyph_label(font, gid)}: {w}x{h} px at size {size:g}, over the bound of "
            f"{config.COLOR_MAX_RASTER_PIXELS} pixels (config.COLOR_MAX_RASTER_PIXELS)"
        )
    if w * h * cg.work > config.COLOR_MAX_WORK:
        raise ColorGlyphError(
            f"{_glyph_label(font, gid)}: {cg.paints} paints + {cg.stops} colour stops x {w * h} px at size {size:g}, "
            f"over the work bound {config.COLOR_MAX_WORK} (config.COLOR_MAX_WORK)"
        )
    return left, top, w, h


class Undrawable(NamedTuple):
    """A glyph of a Layout that glyphmask cannot draw in colour."""

    index: int  # type: ignore[assignment]  # into Layout.glyphs (a field that hides tuple.index, kept public)
    font: object
    gid: int
    cluster: int  # index into Layout.text of its first character
    reason: str
    outline: bool  # True: drawn from its monochrome outline instead; False: nothing drawn


def _classified_bytes(entry) -> int:
    colour, bad = entry[1]
    return 200 + (0 if colour is None else int(colour.nbytes)) + sum(200 + len(u.reason) for u in bad)


#: classify's answers by layout identity, bounded by bytes (of the answers: a layout is held weakly, so it
#: lives as long as the layout cache or its caller keeps it, not as long as this cache does).
_CLASSIFIED = LRUCache("color-classify", max_bytes=config.COLOR_CLASSIFY_CACHE_BYTES, sizeof=_classified_bytes)


def classify(lay, palette: int = 0) -> tuple[np.ndarray | None, tuple]:
    """(bool per glyph of ``lay``: drawn in colour, or None when no glyph is; the Undrawable glyphs)."""
    key = (id(lay), palette)
    hit = _CLASSIFIED.get(key, count=False)
    if hit is not None and hit[0]() is lay:  # not a dead layout's entry whose id a new one took
        _CLASSIFIED.tally(hits=1)
        return hit[1]
    _CLASSIFIED.tally(misses=1)
    res = _classify(lay, palette)
    _CLASSIFIED.put(key, (weakref.ref(lay), res))
    return res


def _classify(lay, palette):
    used = set(np.unique(lay.glyphs["font"]).tolist())  # an unused fallback font's tables are never read
    loaded = [_TABLES(f) if i in used else _NO_TABLES for i, f in enumerate(lay.fonts)]
    tables = [t for t, _ in loaded]
    if not any(t.has.any() or t.svg_only.any() or err for t, err in loaded):
        return None, ()
    g = lay.glyphs
    fi, gids = g["font"].astype(np.int64), g["gid"].astype(np.int64)
    colour = np.zeros(len(g), np.bool_)
    bad = []
    for f, t in enumerate(tables):
        if f not in used:
            continue
        sel = fi == f
        if loaded[f][1] is not None:  # unreadable colour tables: every glyph of the font drawn from its outline
            bad.extend(
                (k, f"colour tables unreadable, outline drawn: {loaded[f][1]}") for k in np.flatnonzero(sel).tolist()
            )
            continue
        colour[sel] = t.has[gids[sel]]
        for k in np.flatnonzero(sel & ~colour).tolist():
            if t.svg_only[gids[k]]:
                bad.append((k, f"{_glyph_label(lay.fonts[f], int(gids[k]))}: SVG colour glyphs are not supported"))
    for k in np.flatnonzero(colour).tolist():
        font, gid = lay.fonts[fi[k]], int(gids[k])
        try:
            cg = color_glyph(font, gid, palette, lay.size)
            raster_box(font, gid, cg, lay.size)
        except ColorGlyphError as e:
            colour[k] = False
            bad.append((k, str(e)))
    undrawable = tuple(
        Undrawable(
            k,
            lay.fonts[fi[k]],
            int(gids[k]),
            int(g["cluster"][k]),
            reason,
            lay.fonts[fi[k]].glyph_bounds(int(gids[k])) is not None,
        )
        for k, reason in sorted(bad)
    )
    return (colour if colour.any() else None), undrawable


# -- emoji presentation in font fallback ---------------------------------------------------------

_BITMAP_OR_COLR = ("COLR", "CBDT", "sbix")
_EP_LO = np.array([a for a, _ in EMOJI_PRESENTATION], np.uint32)
_EP_HI = np.array([b for _, b in EMOJI_PRESENTATION], np.uint32)


def defer_to_color_font(g: np.ndarray, fonts: tuple, k: int, utf32: np.ndarray, end: int) -> int:
    """Hand emoji to a colour font of the fallback chain: glyphs ``g`` (shaping.GLYPH_DTYPE, clusters
    ascending, shaped with fonts[k]) of clusters that ask for emoji presentation (their first character has
    Emoji_Presentation=Yes, UTS #51, or the cluster holds U+FE0F and no U+FE0E) get glyph id 0 when fonts[k]
    has no colour glyph for them and a later font with colour glyphs maps that first character, so the
    fallback shapes them with it (DejaVu Sans maps a monochrome U+1F600). ``utf32``: the paragraph's code
    points. Returns how many glyphs were handed on; ``g`` is changed in place."""
    later = [f for f in fonts[k + 1 :] if any(t in f._tables for t in _BITMAP_OR_COLR)]  # no table read yet
    if not later or not len(g):
        return 0
    cl = g["cluster"]
    starts = np.flatnonzero(np.concatenate(([True], cl[1:] != cl[:-1])))
    first = utf32[cl[starts]]
    i = np.searchsorted(_EP_LO, first, side="right") - 1
    want = (i >= 0) & (first <= _EP_HI[np.maximum(i, 0)])
    vs = np.flatnonzero((utf32 == 0xFE0F) | (utf32 == 0xFE0E))
    if not want.any() and not vs.size:
        return 0
    cend = np.append(cl[starts[1:]], end)
    mine = color_table(fonts[k])
    n = 0
    for s in range(len(starts)):
        a, b = int(cl[starts[s]]), int(cend[s])
        sel = vs[(vs >= a) & (vs < b)]
        wants = bool(want[s])
        if sel.size:
            wants = 0xFE0F in utf32[sel] and 0xFE0E not in utf32[sel]
        if not wants:
            continue
        rows = slice(starts[s], starts[s + 1] if s + 1 < len(starts) else len(g))
        gids = g["gid"][rows]
        if (gids == 0).any() or mine[gids].any():
            continue
        if any(f.glyph_id(int(first[s])) for f in later):
            g["gid"][rows] = 0
            n += rows.stop - rows.start
    return n
