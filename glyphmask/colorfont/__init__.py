"""Colour fonts: COLR v0/v1 and CPAL, CBDT/CBLC and sbix glyphs, read into paint descriptions and painted.

The package, by job: :mod:`.tables` (which colour tables a font has, the description's types),
:mod:`.colrv1` (COLR v1 paint graphs into the description, and its box), :mod:`.bitmaps` (CBDT and sbix
strikes and PNGs), :mod:`.glyphs` (one glyph's description, cached, its boxes, a layout's colour glyphs,
emoji handed on to a colour font in fallback), :mod:`.paint` (a description to an RGBA raster).
"""

from .bitmaps import bitmap_scale, decode_png
from .glyphs import (
    Undrawable,
    classify,
    color_box,
    color_glyph,
    defer_to_color_font,
    ink_box,
    raster_box,
    warm,
)
from .paint import ColorRaster, color_work, composite, paint_description, paint_glyph
from .tables import COMPOSITE_MODES, Bitmap, ColorGlyph, ColorGlyphError, color_formats, color_table, palette_count

__all__ = [
    "COMPOSITE_MODES",
    "Bitmap",
    "ColorGlyph",
    "ColorGlyphError",
    "ColorRaster",
    "Undrawable",
    "bitmap_scale",
    "classify",
    "color_box",
    "color_formats",
    "color_glyph",
    "color_table",
    "color_work",
    "composite",
    "decode_png",
    "defer_to_color_font",
    "ink_box",
    "paint_description",
    "paint_glyph",
    "palette_count",
    "raster_box",
    "warm",
]
