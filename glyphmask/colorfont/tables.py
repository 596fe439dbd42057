"""Colour tables: which a font has (read once per Font) and the paint description a colour glyph reads into.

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

import struct
from typing import Any, NamedTuple

import numpy as np

from ..font import FontError
from ..fonttables import FontTable

__all__ = [
    "COMPOSITE_MODES",
    "Bitmap",
    "ColorGlyph",
    "ColorGlyphError",
    "color_formats",
    "color_table",
    "palette_count",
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


def color_table(font) -> np.ndarray:
    """Bool per glyph id of ``font``: True where the glyph has colour data (COLR, CBDT or sbix)."""
    return _tables(font).has


def _glyph_label(font, g: int) -> str:
    try:
        name = font.glyph_name(g)
    except FontError:
        name = f"glyph{g}"
    return f"{font._label}: colour glyph {name!r} (gid {g})"


def _palette_color(pal, index: int, alpha: float, label: str):
    if index == FOREGROUND:
        return ("fg", float(alpha))
    if not 0 <= index < len(pal):
        raise ColorGlyphError(f"{label}: palette index {index} outside the palette's {len(pal)} entries")
    r, g, b, a = pal[index]
    return (r, g, b, a * float(alpha))
