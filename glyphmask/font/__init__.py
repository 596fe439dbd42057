"""Fonts: loading, validation, metrics, variations and glyph outlines in font units.

A :class:`Font` wraps one face of a TrueType (glyf), OpenType CFF or CFF2 file,
a TTC collection member, or a WOFF/WOFF2 file, optionally at a point of its
variation design space. Opening reads the table directory and the few small
tables every use needs (head, maxp, hhea, OS/2); everything else (cmap, glyph
names, name strings, outlines) is read on first use, and a corrupt table
raises FontError there. Outlines are read by glyphmask.outline straight from
the table bytes into packed arrays, many glyphs per kernel call, once per glyph,
and kept in font units (y up, untransformed); the sfnt version decides which
outlines a font has ('OTTO': CFF/CFF2, else glyf), as FreeType and HarfBuzz
do. Pixel placement is the caller's job: font point (u, v) lands at
(px + u*s, py - v*s), s = size / units_per_em.

The package, by job: :mod:`.sfnt` (the container and table directory checks, FontError, the file cache),
:mod:`.names` (the one name form and look-up, name table strings), :mod:`.variations` (axes and named
instances), :mod:`.face` (the Font), :mod:`.library` (opened fonts and font folders: FontSet, the bundled
fonts, resolve_font).

>>> f = default_font()
>>> f.family, f.units_per_em
('DejaVu Sans', 2048)
>>> gid = f.glyph_id("A")
>>> f.advance(gid), f.glyph_path(gid).bounds()[2] > 0
(1401.0, True)
"""

from .face import Font, FontMetrics, GlyphPoints, VerticalMetrics
from .library import (
    BUNDLED,
    FONT_SUFFIXES,
    FontInfo,
    FontSet,
    bundled_fallback,
    default_font,
    emoji_font,
    font_dir,
    font_set,
    list_fonts,
    open_font,
    resolve_font,
)
from .names import FontIndex, norm_name
from .sfnt import FontError
from .variations import Axis, NamedInstance

__all__ = [
    "BUNDLED",
    "FONT_SUFFIXES",
    "Axis",
    "Font",
    "FontError",
    "FontIndex",
    "FontInfo",
    "FontMetrics",
    "FontSet",
    "GlyphPoints",
    "NamedInstance",
    "VerticalMetrics",
    "bundled_fallback",
    "default_font",
    "emoji_font",
    "font_dir",
    "font_set",
    "list_fonts",
    "norm_name",
    "open_font",
    "resolve_font",
]
