"""One colour glyph's description (cached), its boxes, a layout's colour glyphs, emoji in font fallback."""

from __future__ import annotations

import math
import struct
from typing import NamedTuple

import numpy as np

from .. import cancel, config
from .._emoji_data import EMOJI_PRESENTATION
from ..font import FontError
from ..lru import LRUCache
from .bitmaps import _read_bitmap, _strike, bitmap_scale
from .colrv1 import _box, _union, _V1Reader
from .tables import (
    _NO_TABLES,
    _TABLES,
    ColorGlyph,
    ColorGlyphError,
    _glyph_label,
    _palette_color,
    _Tables,
    _tables,
    color_table,
)

__all__ = [
    "Undrawable",
    "classify",
    "color_box",
    "color_glyph",
    "defer_to_color_font",
    "ink_box",
    "raster_box",
    "warm",
]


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


def color_box(font, gid: int) -> tuple | None:
    """Font-unit box (y up) of colour glyph ``gid`` (its largest bitmap strike for bitmaps), or None.

    Raises ColorGlyphError where the glyph cannot be read (layout then keeps its outline box)."""
    cg = color_glyph(font, gid)
    return None if cg is None else cg.box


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


def classify(lay, palette: int = 0) -> tuple[np.ndarray | None, tuple]:
    """(bool per glyph of ``lay``: drawn in colour, or None when no glyph is; the Undrawable glyphs), worked
    out from the fonts' colour tables and each colour glyph's description. A Layout keeps the answer per
    palette (Layout.colour_glyphs): call that, not this, to ask twice."""
    used = set(np.unique(lay.glyphs["font"]).tolist())  # an unused fallback font's tables are never read
    loaded = [_TABLES(f) if i in used else _NO_TABLES for i, f in enumerate(lay.fonts)]
    tables = [t for t, _ in loaded]
    if not any(t.has.any() or t.svg_only.any() or err for t, err in loaded):
        return None, ()
    g = lay.glyphs
    fi, gids = g["font"].astype(np.int64), g["gid"].astype(np.int64)
    colour = np.zeros(len(g), np.bool_)
    bad: list[tuple[int, str]] = []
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
    for n, k in enumerate(np.flatnonzero(colour).tolist()):
        if n % 16 == 15:
            cancel.check()  # a new colour glyph is read in milliseconds: a long text of them is cancellable
        font, gid = lay.fonts[fi[k]], int(gids[k])
        try:
            cg = color_glyph(font, gid, palette, lay.size)
            if cg is not None:  # it is: the glyph has colour data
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
