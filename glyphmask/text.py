"""Text rendering: layout -> cached glyph masks -> windowed coverage -> colour over background."""

from __future__ import annotations

import math

import numpy as np

from . import config
from .cache import GlyphCache, default_cache
from .color import parse_color
from .image import Image, srgb_to_linear
from .kernels.composite import shade_lut
from .kernels.window import draw_packed16, draw_windows64, pack_windows16, window_tables16
from .layout import layout_text
from .samples import check_samples, pattern
from .lru import LRUCache

__all__ = ["render_text", "text_coverage", "glyphs_coverage"]

_TABLE16 = None


def _table16() -> np.ndarray:
    global _TABLE16
    if _TABLE16 is None:
        p = pattern(16)
        _TABLE16 = window_tables16(p.ht, p.vt)
    return _TABLE16


def _split(coords: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Pen coordinates -> (integer pixels, offsets in 1/n px), rounding half up and carrying at n.

    Rounding to the nearest 1/n loses nothing: every sample sits at (k + 0.5) / n,
    so the rounded offset selects the same samples as the exact one.
    """
    i = np.floor(coords)
    k = np.floor((coords - i) * n + 0.5)
    carry = k == n
    return (i + carry).astype(np.int64), np.where(carry, 0, k).astype(np.int64)


# Placeholders for draws that only compute coverage (numba wants typed arguments).
_NO_RGB = np.zeros(4)
_NO_LUT = np.zeros(1, np.uint32)
_NO_OUT = np.zeros((1, 1, 4), np.uint8)
_NO_OUT32 = np.zeros((1, 1), np.uint32)


class _Prepared:
    """A draw ready to replay: instance rows and the rasters they index, copied out of the glyph cache."""

    __slots__ = ("masks", "off", "mw", "mh", "inst", "nbytes")

    def __init__(self, masks, off, mw, mh, inst):
        self.masks, self.off, self.mw, self.mh, self.inst = masks, off, mw, mh, inst
        self.nbytes = masks.nbytes + inst.nbytes + 3 * off.nbytes

    def draw(self, cov: np.ndarray, samples: int, plan=None, out=None) -> None:
        """Coverage into ``cov``; with a _Plan and ``out`` (background-filled), shade as it draws."""
        if not len(self.inst):
            return
        if plan is None:
            paint, fg, bg, inv_gamma, linear, lut32, out, out32 = False, _NO_RGB, _NO_RGB, 1.0, False, \
                _NO_LUT, _NO_OUT, _NO_OUT32
        else:
            paint, fg, bg, inv_gamma, linear, lut32 = True, plan.fg, plan.bg, plan.inv_gamma, plan.linear, plan.lut32
            out32 = out.view(np.uint32).reshape(out.shape[:2])
        if samples == 16:
            draw_packed16(self.masks, self.off, self.mw, self.mh, self.inst, _table16(), cov,
                          paint, fg, bg, inv_gamma, linear, lut32, out, out32)
        else:
            p = pattern(64)
            draw_windows64(self.masks, self.off, self.mw, self.mh, self.inst, p.ht, p.vt, cov,
                           paint, fg, bg, inv_gamma, linear, lut32, out, out32)


def _prepare(fonts, font_index, gids, xs, ys, size, samples, cache, dx, dy) -> _Prepared:
    """Look up (or rasterize, one kernel call per font) each distinct glyph and build the instance rows.

    Glyph k is gids[k] of fonts[font_index[k]] with its pen at (xs[k] + dx, ys[k] + dy).
    """
    font_index = np.asarray(font_index, np.int64)
    gids = np.asarray(gids, np.int64)
    distinct, slot = np.unique(font_index << 32 | gids, return_inverse=True)
    rasters = []
    for f in np.unique(distinct >> 32).tolist():
        rasters += cache.get_many(fonts[f], (distinct[(distinct >> 32) == f] & 0xFFFFFFFF).tolist(), size, samples)
    mw = np.array([e.width for e in rasters], np.int64)
    mh = np.array([e.height for e in rasters], np.int64)
    left = np.array([e.left for e in rasters], np.int64)
    top = np.array([e.top for e in rasters], np.int64)
    n, h = _split(np.asarray(xs, np.float64) + dx, samples)
    m, v = _split(np.asarray(ys, np.float64) + dy, samples)
    slot = slot.reshape(-1).astype(np.int64)
    inst = np.ascontiguousarray(np.stack([slot, n + left[slot], m + top[slot], h, v], axis=1))
    off = np.zeros(len(rasters), np.int64)
    off[1:] = np.cumsum(mw * mh)[:-1]
    dtype = pattern(samples).dtype
    masks = np.concatenate([e.masks.reshape(-1) for e in rasters]) if rasters else np.zeros(0, dtype)
    if samples == 16:  # replays read one packed word per pixel instead of four texels
        packed = np.zeros(masks.size, np.uint64)
        pack_windows16(masks, off, mw, mh, packed)
        masks = packed
    return _Prepared(masks, off, mw, mh, inst)


def glyphs_coverage(glyphs, size: float, width: int, height: int, *, samples: int = 16,
                    cache: GlyphCache | None = None, dx: float = 0.0, dy: float = 0.0) -> np.ndarray:
    """Coverage (height, width) float32 of positioned glyphs, drawn through the subpixel glyph cache.

    ``glyphs`` is a sequence of (font, glyph id, x, y): the pen position in
    pixels (y down), shifted by (dx, dy). Rasters missing from the cache are
    rasterized together in one kernel call per font; each instance is then
    drawn with the shift-table window, so one raster serves every 1/N px
    offset. Overlapping glyphs combine as source-over of their coverages.

    >>> from glyphmask.font import default_font
    >>> f = default_font()
    >>> cov = glyphs_coverage([(f, f.glyph_id("I"), 2.5, 14.0)], 16.0, 8, 16)
    >>> round(float(cov.sum()), 2)   # the stem of "I": 1.58 x 11.66 px = 18.41 px of ink, in 1/16 samples
    18.25
    """
    samples = check_samples(samples)
    cache = default_cache() if cache is None else cache
    cov = np.zeros((height, width), np.float32)
    if len(glyphs):
        fonts = list(dict.fromkeys(g[0] for g in glyphs))
        index = {f: k for k, f in enumerate(fonts)}
        _prepare(fonts, [index[g[0]] for g in glyphs], [g[1] for g in glyphs], [g[2] for g in glyphs],
                 [g[3] for g in glyphs], size, samples, cache, dx, dy).draw(cov, samples)
    return cov


# -- render_text / text_coverage -------------------------------------------------------

#: Prepared draws of recent layouts (the warm path: no glyph lookups, no Python per glyph).
_RUNS = LRUCache("text-runs", max_entries=config.TEXT_RUN_CACHE_ENTRIES)


def _check_int(name, v, lo, hi, none_ok=False):
    if v is None and none_ok:
        return None
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or not lo <= v <= hi:
        raise ValueError(f"{name}: got {v!r}, expected {'None or ' if none_ok else ''}an integer in {lo}..{hi}")
    return int(v)


def _check_gamma(gamma) -> float:
    if isinstance(gamma, bool) or not isinstance(gamma, (int, float)) or not 0.1 <= gamma <= 10.0:
        raise ValueError(f"gamma: got {gamma!r}, expected a number in 0.1..10 (1 = linear coverage)")
    return float(gamma)


def _prepared(text, font, size, width, height, origin, max_width, align, line_height, letter_spacing, padding,
              features, direction, language, script, fallback, samples, cache):
    """Validate, lay out and prepare the draw of ``text``: (prepared draw, canvas width, height)."""
    samples = check_samples(samples)
    side = config.MAX_TEXT_SIDE
    width = _check_int("width", width, 1, side, none_ok=True)
    height = _check_int("height", height, 1, side, none_ok=True)
    padding = _check_int("padding", padding, 0, side)
    lay = layout_text(text, font, size, origin=origin, max_width=max_width, align=align, line_height=line_height,
                      letter_spacing=letter_spacing, features=features, direction=direction, language=language,
                      script=script, fallback=fallback)
    key = (id(lay), samples, width, height, padding, id(cache))
    hit = _RUNS.get(key)
    if hit is not None and hit[0] is lay:
        _, W, H, prep = hit
    else:
        W, H, dx, dy = _canvas(lay, width, height, padding, origin is None)
        if W * H > config.MAX_TEXT_PIXELS:
            raise ValueError(f"width x height: the text needs {W}x{H} px, more than the {config.MAX_TEXT_PIXELS} "
                             "px allowed; pass max_width to wrap, or a smaller size")
        g = lay.glyphs
        prep = _prepare(lay.fonts, g["font"], g["gid"], g["x"], g["y"], lay.size, samples,
                        default_cache() if cache is None else cache, dx, dy)
        _RUNS.put(key, (lay, W, H, prep))
    return prep, W, H


def _canvas(lay, width, height, padding, default_origin):
    """Canvas size and the integer shift of the layout onto it.

    Without a size, the canvas is the ink box (the advance box for text with
    no ink) plus ``padding``, and the layout moves by whole pixels so its
    subpixel positions are kept. With a size, positions stay as laid out
    (shifted by ``padding`` when the origin is the default one).
    """
    x0, y0, x1, y1 = lay.ink_bounds or lay.bounds
    if width is None and height is None:
        dx, dy = padding - math.floor(x0), padding - math.floor(y0)
        return (max(1, math.ceil(x1) - math.floor(x0) + 2 * padding),
                max(1, math.ceil(y1) - math.floor(y0) + 2 * padding), dx, dy)
    d = padding if default_origin else 0
    W = width if width is not None else max(1, math.ceil(x1 + d) + padding)
    H = height if height is not None else max(1, math.ceil(y1 + d) + padding)
    return W, H, d, d


def text_coverage(text: str, font=None, size: float = 16.0, *, width=None, height=None, origin=None,
                  max_width=None, align="left", line_height=1.0, letter_spacing=0.0, padding=0, features=None,
                  direction=None, language=None, script=None, fallback=(), samples=16, gamma=1.0,
                  cache: GlyphCache | None = None) -> np.ndarray:
    """Coverage (H, W) float32 in [0, 1] of ``text``; the arguments are those of :func:`render_text`.

    >>> cov = text_coverage("Hi", size=20)
    >>> cov.dtype, cov.max()
    (dtype('float32'), np.float32(1.0))
    """
    inv_gamma = 1.0 / _check_gamma(gamma)
    prep, W, H = _prepared(text, font, size, width, height, origin, max_width, align, line_height, letter_spacing,
                           padding, features, direction, language, script, fallback, samples, cache)
    cov = np.zeros((H, W), np.float32)
    prep.draw(cov, samples)
    if inv_gamma != 1.0:
        np.power(cov, inv_gamma, out=cov)
    return cov


class _Plan:
    """Everything a repeated render_text call needs: the prepared draw, canvas size, colours, shading table."""

    __slots__ = ("prep", "W", "H", "fg", "bg", "inv_gamma", "linear", "lut32", "samples")

    def __init__(self, prep, W, H, fg, bg, inv_gamma, linear, samples):
        self.prep, self.W, self.H, self.samples = prep, W, H, samples
        self.fg, self.bg, self.inv_gamma, self.linear = fg, bg, inv_gamma, linear
        self.lut32 = np.ascontiguousarray(shade_lut(fg, bg, inv_gamma, linear, samples).view(np.uint32)[:, 0])

    def render(self) -> Image:
        out = np.empty((self.H, self.W, 4), np.uint8)
        out.view(np.uint32).fill(self.lut32[0])  # background everywhere; the draw paints the glyphs
        self.prep.draw(np.zeros((self.H, self.W), np.float32), self.samples, self, out)
        return Image(out)


#: Plans of recent render_text calls, keyed by their raw arguments (the warm path skips validation,
#: layout and glyph lookups: what is left is the window draw and the shading pass).
_PLANS = LRUCache("text-plans", max_entries=config.TEXT_RUN_CACHE_ENTRIES)


def render_text(text: str, font=None, size: float = 16.0, *, color="#000000", background=None, width=None,
                height=None, origin=None, max_width=None, align="left", line_height=1.0, letter_spacing=0.0,
                padding=0, features=None, direction=None, language=None, script=None, fallback=(), samples=16,
                gamma=1.0, linear=False, cache: GlyphCache | None = None) -> Image:
    """Render ``text`` to an RGBA Image (straight alpha).

    - ``font``: a Font, a bundled font name or a font file path (None: DejaVu Sans);
      ``fallback``: fonts tried in order for characters ``font`` lacks.
    - ``size``: pixels per em (0 < size <= 2048); ``origin``: pen position of the first
      baseline (px, y down). Without ``width``/``height`` the image is the ink box
      plus ``padding``.
    - ``max_width``, ``align``, ``line_height``, ``letter_spacing``, ``features``,
      ``direction``, ``language``, ``script``: layout and shaping, see ``layout_text``.
    - ``color``/``background``: CSS hex or (r, g, b[, a]) tuples; background None is
      transparent. Blending is in sRGB values (as browsers and tiny-skia);
      ``linear=True`` blends in linear light.
    - ``samples``: 16 or 64 per pixel; glyphs are positioned to 1/16 (1/64) px.
    - ``gamma``: coverage is raised to 1/gamma before blending; above 1 thickens
      strokes (useful for light text on dark backgrounds), below 1 thins them.

    Repeated calls with the same arguments replay a cached plan.

    >>> img = render_text("Hello", size=24, color="#1a1a1a", background="#ffffff", padding=2)
    >>> img.height, img.array[0, 0].tolist()
    (23, [255, 255, 255, 255])
    """
    key = (text, font, size, color, background, width, height, origin, max_width, align, line_height,
           letter_spacing, padding, tuple(sorted(features.items())) if isinstance(features, dict) else features,
           direction, language, script, tuple(fallback), samples, gamma, linear, id(cache))
    try:
        plan = _PLANS.get(key)
    except TypeError:  # an unhashable argument (a list origin, say): no memo, same result
        key, plan = None, None
    if plan is None:
        inv_gamma = 1.0 / _check_gamma(gamma)
        fg = parse_color(color, "color")
        bg = (0.0, 0.0, 0.0, 0.0) if background is None else parse_color(background, "background")
        prep, W, H = _prepared(text, font, size, width, height, origin, max_width, align, line_height,
                               letter_spacing, padding, features, direction, language, script, fallback, samples,
                               cache)
        if linear:
            fg = (*map(srgb_to_linear, fg[:3]), fg[3])
            bg = (*map(srgb_to_linear, bg[:3]), bg[3])
        plan = _Plan(prep, W, H, np.array(fg), np.array(bg), inv_gamma, bool(linear), samples)
        if key is not None:
            _PLANS.put(key, plan)
    return plan.render()
