"""Bitmap colour glyphs (CBDT formats 17-19, sbix 'png ' and 'dupe'): the strike, the PNG, its resampling."""

from __future__ import annotations

import math
import struct

from .. import config
from .tables import Bitmap, ColorGlyph, ColorGlyphError, _Tables

__all__ = ["bitmap_scale", "decode_png"]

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
