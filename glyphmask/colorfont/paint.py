"""Painting colour glyphs: a paint description (colorfont.tables) -> a premultiplied RGBA8 raster at a subpixel offset.

COLR: every shape (each PaintGlyph's outline under its transform, each clip box)
is a coverage mask from glyphmask's own fill (raster.fill_packed, all of one
glyph's shapes in one call, at the glyph's subpixel offset); fills (solid,
gradients evaluated at pixel centres) are multiplied by those coverages and
combined in premultiplied float32: layers source-over, PaintComposite by its
mode (all 28 COLR v1 modes: Porter-Duff, separable and HSL blends).
Gradient colours are interpolated premultiplied (as CSS gradients are).

Bitmaps (CBDT, sbix): the PNG is decoded by Pillow, premultiplied, and resampled
with Lanczos (a = 3) straight onto the pixel grid at the glyph's exact position
(Pillow's ``box``), so placement is subpixel too. Lanczos because emoji strikes
are mostly shrunk (Noto's 109 ppem to 16-48 px): Pillow widens the kernel by the
reduction factor, so it low-passes properly (no aliasing), and keeps edges
sharper than an area (box) average at non-integer ratios; its small overshoot
is clamped (colour <= alpha).

Rasters are cached (LRUCache "color-rasters", bounded by bytes) per font, glyph,
size, subpixel phase (1/16 px, the layout's grid), palette and text colour.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .. import cancel, config
from ..lru import LRUCache
from ..path import CLOSE, LINE, MOVE
from ..raster import fill_packed
from .bitmaps import bitmap_scale, decode_png
from .colrv1 import _mul
from .glyphs import color_glyph, raster_box
from .tables import ColorGlyph, _glyph_label

__all__ = ["ColorRaster", "color_work", "composite", "paint_description", "paint_glyph"]

#: Subpixel steps per pixel of colour glyph positions (the 16-sample layout grid).
PHASES = 16


class ColorRaster(NamedTuple):
    """Premultiplied RGBA8 (h, w, 4); texel (r, c) covers [left + c, +1) x [top + r, +1) px from the integer pen."""

    rgba: np.ndarray
    left: int
    top: int

    @property
    def nbytes(self) -> int:
        return int(self.rgba.nbytes) + 64


_RASTERS = LRUCache("color-rasters", max_bytes=config.COLOR_RASTER_CACHE_BYTES)


def _phase(v: float) -> float:
    return min(max(round(float(v) * PHASES), 0), PHASES - 1) / PHASES


def paint_glyph(
    font,
    gid: int,
    size: float,
    *,
    dx: float = 0.0,
    dy: float = 0.0,
    palette: int = 0,
    foreground=(0.0, 0.0, 0.0, 1.0),
    samples: int = 16,
    window: tuple | None = None,
) -> ColorRaster | None:
    """The colour raster of glyph ``gid`` with its pen at (dx, dy) in [0, 1) px (rounded to 1/16 px).

    None where the glyph has no colour data (or nothing of it is inside ``window``). ``foreground`` is the
    straight (r, g, b, a) of palette entry 0xFFFF (the text colour). ``window``: (x0, y0, x1, y1) px from the
    integer pen, the part wanted (a canvas); only the raster's pixels inside it are painted, so the work is
    what reaches the canvas, not the glyph's size. Raises ColorGlyphError where the glyph is over a bound or
    cannot be read.

    >>> from glyphmask.font import emoji_font
    >>> f = emoji_font()
    >>> r = paint_glyph(f, f.glyph_id("😀"), 20.0)
    >>> r.rgba.shape, (r.left, r.top), r.rgba[11, 11].tolist()   # the face's yellow, opaque, premultiplied
    ((22, 23, 4), (1, -18), [253, 224, 48, 255])
    """
    fx, fy = _phase(dx), _phase(dy)
    fg = tuple(float(c) for c in foreground)
    win = None if window is None else tuple(int(v) for v in window)
    key: tuple = (font.key, int(gid), float(size), fx, fy, int(palette), fg, samples)
    hit = _RASTERS.get(key)
    if hit is not None:
        return hit if win is None else _cut(hit, win)
    cg = color_glyph(font, gid, palette, size)
    if cg is None:
        return None
    whole = _inside(_extent(font, cg, float(size), fx, fy), win)
    if not whole:  # only part of it reaches the window: that part, cached apart (by its window)
        key += (win,)
        hit = _RASTERS.get(key)
        if hit is not None:
            return hit
    r = paint_description(font, gid, cg, float(size), fx, fy, fg, samples, None if whole else win)
    _RASTERS.put(key, r)
    return r


def color_work(placed, size: float, palette: int, width: int, height: int) -> int:
    """Pixel operations painting colour glyphs at ``placed`` ((font, gid, x, y): pens on a ``width`` x
    ``height`` canvas) costs, counted before any is painted, as paint_glyph works: a glyph costs its
    work per pixel (paint nodes + colour stops, ColorGlyph.work; a bitmap adds its decoded pixels) times
    the pixels of it that reach the canvas, once per subpixel phase and cut it is painted at (the raster
    cache's key), and each instance adds its composite onto the canvas. Glyphs off the canvas cost nothing.
    The count does not depend on what the raster cache holds (the same request is refused or not alike).

    >>> from glyphmask.font import emoji_font
    >>> f = emoji_font()
    >>> g = f.glyph_id("😀")
    >>> color_work([(f, g, 0.0, 20.0)] * 2, 20.0, 0, 64, 64), color_work([(f, g, -100.0, 20.0)], 20.0, 0, 64, 64)
    (15686, 0)
    """
    work, painted = 0, set()
    for font, gid, x, y in placed:
        qx, qy = round(x * PHASES) / PHASES, round(y * PHASES) / PHASES  # as text._color_rasters places them
        ix, iy = math.floor(qx), math.floor(qy)
        cg = color_glyph(font, gid, palette, size)
        if cg is None:
            continue
        ext = _extent(font, cg, float(size), qx - ix, qy - iy)
        if ext is None:
            continue
        win = (-ix, -iy, width - ix, height - iy)
        cut = _clip(ext, win)
        if cut is None:
            continue
        px = (cut[2] - cut[0]) * (cut[3] - cut[1])
        key = (font.key, gid, qx - ix, qy - iy, None if _inside(ext, win) else win)
        if key not in painted:
            painted.add(key)
            work += cg.work * px + (cg.bitmap.width * cg.bitmap.height if cg.bitmap is not None else 0)
        work += px
    return work


def _extent(font, cg: ColorGlyph, size: float, fx: float, fy: float) -> tuple[int, int, int, int] | None:
    """(left, top, right, bottom) px of ``cg``'s raster at phase (fx, fy) from the integer pen."""
    if cg.box is None:
        return None
    if cg.bitmap is not None:
        bm, k = cg.bitmap, size / cg.bitmap.ppem
        X0, Y0 = fx + bm.x0 * k, fy + bm.y0 * k
        left, top = math.floor(X0), math.floor(Y0)
        return left, top, max(left + 1, math.ceil(X0 + bm.width * k)), max(top + 1, math.ceil(Y0 + bm.height * k))
    s = size / font.units_per_em
    x0, y0, x1, y1 = cg.box
    left, top = math.floor(x0 * s + fx), math.floor(-y1 * s + fy)
    return left, top, max(left + 1, math.ceil(x1 * s + fx)), max(top + 1, math.ceil(-y0 * s + fy))


def _inside(ext, win) -> bool:
    return (
        win is None or ext is None or (win[0] <= ext[0] and win[1] <= ext[1] and ext[2] <= win[2] and ext[3] <= win[3])
    )


def _clip(ext, win):
    """``ext`` cut to ``win`` (None: nothing of it inside)."""
    if win is None:
        return ext
    b = (max(ext[0], win[0]), max(ext[1], win[1]), min(ext[2], win[2]), min(ext[3], win[3]))
    return b if b[0] < b[2] and b[1] < b[3] else None


def _cut(r: ColorRaster | None, win) -> ColorRaster | None:
    """The part of a painted raster inside ``win`` (a copy where it is a part: the whole stays in the cache)."""
    if r is None:
        return None
    h, w = r.rgba.shape[:2]
    b = _clip((r.left, r.top, r.left + w, r.top + h), win)
    if b is None:
        return None
    if b == (r.left, r.top, r.left + w, r.top + h):
        return r
    part = r.rgba[b[1] - r.top : b[3] - r.top, b[0] - r.left : b[2] - r.left].copy()
    part.setflags(write=False)
    return ColorRaster(part, b[0], b[1])


def paint_description(font, gid, cg: ColorGlyph, size: float, fx: float, fy: float, fg, samples=16, window=None):
    """Paint ``cg`` (from color_glyph) at phase (fx, fy), only its pixels inside ``window``
    ((x0, y0, x1, y1) px from the integer pen; None: all of it); see :func:`paint_glyph`."""
    if raster_box(font, gid, cg, size) is None:
        return None
    ext = _clip(_extent(font, cg, size, fx, fy), window)
    if ext is None:
        return None
    if cg.bitmap is not None:
        return _paint_bitmap(font, gid, cg, size, fx, fy, ext)
    s = size / font.units_per_em
    left, top, w, h = ext[0], ext[1], ext[2] - ext[0], ext[3] - ext[1]
    base = (s, 0.0, 0.0, -s, fx - left, fy - top)  # font units (y up) -> raster pixels (y down)
    shapes = _Shapes(font, w, h, samples)
    shapes.collect(cg.paint, base)
    shapes.fill()
    out = _Painter(shapes, fg, w, h).render(cg.paint, base)
    return ColorRaster(_to_rgba8(out), left, top)


# -- shapes: every outline and clip box of one glyph, filled in one call -------------------------


class _Shapes:
    def __init__(self, font, w, h, samples):
        self.font, self.w, self.h, self.samples = font, w, h, samples
        self.items: list = []  # (gid or box, matrix)
        self.cov: list = []

    def collect(self, node, m):
        kind = node[0]
        if kind == "glyph":
            self.items.append((node[1], m))
            self.collect(node[2], m)
        elif kind == "clip":
            self.items.append((node[1], m))
            self.collect(node[2], m)
        elif kind == "layers":
            for c in node[1]:
                self.collect(c, m)
        elif kind == "transform":
            self.collect(node[2], _mul(m, node[1]))
        elif kind == "composite":
            self.collect(node[2], m)
            self.collect(node[3], m)

    def fill(self):
        if not self.items:
            return
        gids = sorted({g for g, _ in self.items if isinstance(g, int)})
        pk = self.font.glyph_outlines(gids) if gids else None
        at = {g: i for i, g in enumerate(gids)}
        verbs, points, vo, po = [], [], [0], [0]
        rect_verbs = np.array([MOVE, LINE, LINE, LINE, CLOSE], np.uint8)
        for g, _ in self.items:
            if isinstance(g, int):
                i = at[g]
                v = pk.verbs[pk.verb_off[i] : pk.verb_off[i + 1]]
                p = pk.points[pk.point_off[i] : pk.point_off[i + 1]]
            else:
                x0, y0, x1, y1 = g
                v, p = rect_verbs, np.array([(x0, y0), (x1, y0), (x1, y1), (x0, y1)], np.float64)
            verbs.append(v)
            points.append(p)
            vo.append(vo[-1] + len(v))
            po.append(po[-1] + len(p))
        mats = np.array([m for _, m in self.items], np.float64)
        masks = fill_packed(
            np.concatenate(verbs),
            np.array(vo, np.int64),
            np.concatenate(points).reshape(-1, 2),
            np.array(po, np.int64),
            [(self.w, self.h)] * len(self.items),
            mats,
            samples=self.samples,
        )
        inv = np.float32(1.0 / self.samples)
        self.cov = [np.bitwise_count(mk).astype(np.float32) * inv for mk in masks]


# -- painting ----------------------------------------------------------------------------


class _Painter:
    """Walks the paint tree in the order _Shapes.collect did, consuming one coverage per shape."""

    def __init__(self, shapes: _Shapes, fg, w, h):
        self.cov = iter(shapes.cov)
        self.fg, self.w, self.h = fg, w, h
        self._centres = None

    def color(self, c) -> np.ndarray:
        if c[0] == "fg":
            r, g, b, a = self.fg
            a *= c[1]
        else:
            r, g, b, a = c
        return np.array([r * a, g * a, b * a, a], np.float32)

    def centres(self, m):
        """Paint-space (font units) coordinates of the pixel centres under matrix ``m`` (font -> pixels)."""
        if self._centres is None:
            jj, ii = np.meshgrid(np.arange(self.w, dtype=np.float64) + 0.5, np.arange(self.h, dtype=np.float64) + 0.5)
            self._centres = (jj, ii)
        jj, ii = self._centres
        xx, yx, xy, yy, dx, dy = m
        det = xx * yy - xy * yx
        if det == 0.0:
            return None
        u, v = jj - dx, ii - dy
        return (yy * u - xy * v) / det, (-yx * u + xx * v) / det

    def render(self, node, m) -> np.ndarray:
        kind = node[0]
        if kind == "glyph":
            cov = next(self.cov)
            child = node[2]
            if child[0] == "solid":  # the common case: colour x coverage, no full-size fill
                return cov[:, :, None] * self.color(child[1])
            return cov[:, :, None] * self.render(child, m)
        if kind == "clip":
            cov = next(self.cov)
            return cov[:, :, None] * self.render(node[2], m)
        if kind == "solid":
            return np.broadcast_to(self.color(node[1]), (self.h, self.w, 4)).copy()
        if kind == "layers":
            acc = np.zeros((self.h, self.w, 4), np.float32)
            for c in node[1]:
                cancel.check()  # a cancelled render stops between layers (a glyph may have thousands)
                src = self.render(c, m)
                acc *= 1.0 - src[:, :, 3:4]
                acc += src
            return acc
        if kind == "transform":
            return self.render(node[2], _mul(m, node[1]))
        if kind == "composite":
            src = self.render(node[2], m)
            dst = self.render(node[3], m)
            return composite(node[1], src, dst)
        return self.gradient(node, m)

    def gradient(self, node, m) -> np.ndarray:
        kind, stops, extend = node[0], node[1], node[2]
        pts = self.centres(m)
        out = np.zeros((self.h, self.w, 4), np.float32)
        if pts is None:
            return out
        x, y = pts
        valid = None
        if kind == "linear":
            (x0, y0), (x1, y1) = node[3], node[4]
            vx, vy = x1 - x0, y1 - y0
            vv = vx * vx + vy * vy
            if vv == 0.0:
                return out
            t = ((x - x0) * vx + (y - y0) * vy) / vv
        elif kind == "radial":
            t, valid = _radial_t(x, y, node[3], node[4], node[5], node[6])
        else:  # sweep: counter-clockwise degrees in font space (y up)
            (cx, cy), a0, a1 = node[3], node[4], node[5]
            if a1 == a0:
                return out
            ang = np.degrees(np.arctan2(y - cy, x - cx)) % 360.0
            t = (ang - a0) / (a1 - a0)
        offs = np.array([s[0] for s in stops])
        cols = np.array([self.color(s[1]) for s in stops], np.float64)
        lo, hi = offs[0], offs[-1]
        if hi > lo:
            u = (t - lo) / (hi - lo)
            if extend == "repeat":
                u = u - np.floor(u)
            elif extend == "reflect":
                u = np.abs(u - 2.0 * np.floor(u * 0.5 + 0.5))
            t = lo + np.clip(u, 0.0, 1.0) * (hi - lo)
        for ch in range(4):
            out[:, :, ch] = np.interp(t, offs, cols[:, ch])
        if valid is not None:
            out[~valid] = 0.0
        return out


def _radial_t(x, y, c0, r0, c1, r1):
    """Two-circle gradient: the largest t with r(t) >= 0 whose circle passes through (x, y), and where one exists."""
    cdx, cdy, dr = c1[0] - c0[0], c1[1] - c0[1], r1 - r0
    px, py = x - c0[0], y - c0[1]
    a = cdx * cdx + cdy * cdy - dr * dr
    b = px * cdx + py * cdy + r0 * dr
    c = px * px + py * py - r0 * r0
    if abs(a) < 1e-9:
        with np.errstate(divide="ignore", invalid="ignore"):
            t = c / (2.0 * b)
        valid = np.isfinite(t) & (r0 + t * dr >= 0.0)
        return np.where(valid, t, 0.0), valid
    disc = b * b - a * c
    ok = disc >= 0.0
    sq = np.sqrt(np.where(ok, disc, 0.0))
    t1, t2 = (b + sq) / a, (b - sq) / a
    hi, lo = np.maximum(t1, t2), np.minimum(t1, t2)
    use_hi = r0 + hi * dr >= 0.0
    t = np.where(use_hi, hi, lo)
    valid = ok & (use_hi | (r0 + lo * dr >= 0.0))
    return np.where(valid, t, 0.0), valid


# -- PaintComposite --------------------------------------------------------------------------


def _lum(c):
    return 0.3 * c[..., 0] + 0.59 * c[..., 1] + 0.11 * c[..., 2]


def _clip_color(c):
    lum = _lum(c)[..., None]
    n = c.min(axis=-1, keepdims=True)
    x = c.max(axis=-1, keepdims=True)
    with np.errstate(divide="ignore", invalid="ignore"):
        c = np.where(n < 0.0, lum + (c - lum) * lum / (lum - n), c)
        c = np.where(x > 1.0, lum + (c - lum) * (1.0 - lum) / (x - lum), c)
    return np.nan_to_num(c)


def _set_lum(c, lum):
    return _clip_color(c + (lum - _lum(c))[..., None])


def _set_sat(c, sat):
    mx, mn = c.max(axis=-1, keepdims=True), c.min(axis=-1, keepdims=True)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.where(mx > mn, (c - mn) * sat[..., None] / (mx - mn), 0.0)
    return np.nan_to_num(out)


def _sat(c):
    return c.max(axis=-1) - c.min(axis=-1)


def _blend(mode, cs, cd):
    """B(cs, cd) of the W3C compositing spec on straight colours (..., 3)."""
    if mode == "multiply":
        return cs * cd
    if mode == "screen":
        return cs + cd - cs * cd
    if mode == "overlay":
        return _blend("hard_light", cd, cs)
    if mode == "darken":
        return np.minimum(cs, cd)
    if mode == "lighten":
        return np.maximum(cs, cd)
    if mode == "color_dodge":
        with np.errstate(divide="ignore", invalid="ignore"):
            r = np.where(cs >= 1.0, 1.0, np.minimum(1.0, cd / (1.0 - cs)))
        return np.where(cd <= 0.0, 0.0, r)
    if mode == "color_burn":
        with np.errstate(divide="ignore", invalid="ignore"):
            r = np.where(cs <= 0.0, 0.0, 1.0 - np.minimum(1.0, (1.0 - cd) / cs))
        return np.where(cd >= 1.0, 1.0, r)
    if mode == "hard_light":
        return np.where(cs <= 0.5, cd * 2.0 * cs, _blend("screen", 2.0 * cs - 1.0, cd))
    if mode == "soft_light":
        d = np.where(cd <= 0.25, ((16.0 * cd - 12.0) * cd + 4.0) * cd, np.sqrt(np.maximum(cd, 0.0)))
        return np.where(cs <= 0.5, cd - (1.0 - 2.0 * cs) * cd * (1.0 - cd), cd + (2.0 * cs - 1.0) * (d - cd))
    if mode == "difference":
        return np.abs(cs - cd)
    if mode == "exclusion":
        return cs + cd - 2.0 * cs * cd
    if mode == "hue":
        return _set_lum(_set_sat(cs, _sat(cd)), _lum(cd))
    if mode == "saturation":
        return _set_lum(_set_sat(cd, _sat(cs)), _lum(cd))
    if mode == "color":
        return _set_lum(cs, _lum(cd))
    return _set_lum(cd, _lum(cs))  # luminosity


def composite(mode: str, s: np.ndarray, d: np.ndarray) -> np.ndarray:
    """``s`` (source) composited onto ``d`` (backdrop) with a COLR v1 mode; premultiplied float (..., 4)."""
    sa, da = s[..., 3:4], d[..., 3:4]
    if mode == "clear":
        return np.zeros_like(s)
    if mode == "src":
        return s
    if mode == "dest":
        return d
    if mode == "src_over":
        return s + d * (1.0 - sa)
    if mode == "dest_over":
        return d + s * (1.0 - da)
    if mode == "src_in":
        return s * da
    if mode == "dest_in":
        return d * sa
    if mode == "src_out":
        return s * (1.0 - da)
    if mode == "dest_out":
        return d * (1.0 - sa)
    if mode == "src_atop":
        return s * da + d * (1.0 - sa)
    if mode == "dest_atop":
        return d * sa + s * (1.0 - da)
    if mode == "xor":
        return s * (1.0 - da) + d * (1.0 - sa)
    if mode == "plus":
        return np.minimum(s + d, 1.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        cs = np.where(sa > 0.0, s[..., :3] / sa, 0.0)
        cd = np.where(da > 0.0, d[..., :3] / da, 0.0)
    b = np.clip(_blend(mode, cs, cd), 0.0, 1.0)
    out = np.empty_like(s)
    out[..., :3] = s[..., :3] * (1.0 - da) + d[..., :3] * (1.0 - sa) + sa * da * b
    out[..., 3:4] = sa + da - sa * da
    return out


def _to_rgba8(acc: np.ndarray) -> np.ndarray:
    a = np.clip(acc[:, :, 3:4], 0.0, 1.0)
    c = np.minimum(np.clip(acc[:, :, :3], 0.0, 1.0), a)  # premultiplied: no channel above alpha
    out = np.empty(acc.shape, np.uint8)
    out[:, :, :3] = np.rint(c * 255.0)
    out[:, :, 3:4] = np.rint(a * 255.0)
    out.setflags(write=False)
    return out


# -- bitmaps -------------------------------------------------------------------------------


def _paint_bitmap(font, gid, cg: ColorGlyph, size: float, fx: float, fy: float, ext) -> ColorRaster:
    """The bitmap resampled onto the output pixels ``ext`` (left, top, right, bottom from the integer pen):
    only the source pixels the Lanczos kernel reads for them are padded and resampled (bitmaps.bitmap_scale
    bounds the padding; raster_box bounded the result)."""
    from PIL import Image

    bm = cg.bitmap
    assert bm is not None  # a bitmap glyph (the caller's dispatch)
    im = decode_png(bm.png, bm.width, bm.height, _glyph_label(font, gid))
    f, k, pad = bitmap_scale(bm, size)
    if f > 1:  # a strike far larger than the size: box-average it first (see bitmap_scale)
        im = im.reduce(f)
    k0 = size / bm.ppem
    X0, Y0 = fx + bm.x0 * k0, fy + bm.y0 * k0  # the bitmap's top-left in output px
    left, top, right, bottom = ext
    u0, v0, u1, v1 = (left - X0) / k, (top - Y0) / k, (right - X0) / k, (bottom - Y0) / k  # reduced source px
    reach = 3.0 * max(1.0, 1.0 / k) + 2.0  # Lanczos a = 3, widened by the reduction factor when shrinking
    cx0, cy0 = max(0, math.floor(u0 - reach)), max(0, math.floor(v0 - reach))
    cx1, cy1 = min(im.width, math.ceil(u1 + reach)), min(im.height, math.ceil(v1 + reach))
    padded = Image.new("RGBa", (max(0, cx1 - cx0) + 2 * pad, max(0, cy1 - cy0) + 2 * pad))
    if cx1 > cx0 and cy1 > cy0:
        padded.paste(im.crop((cx0, cy0, cx1, cy1)), (pad, pad))
    box = (u0 - cx0 + pad, v0 - cy0 + pad, u1 - cx0 + pad, v1 - cy0 + pad)
    out = np.asarray(padded.resize((right - left, bottom - top), Image.Resampling.LANCZOS, box=box)).copy()
    np.minimum(out[:, :, :3], out[:, :, 3:4], out=out[:, :, :3])
    out.setflags(write=False)
    return ColorRaster(out, left, top)
