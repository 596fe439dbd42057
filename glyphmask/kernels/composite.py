"""The one place where pixels are written: sRGB encode/decode, source-over of a colour at a coverage and of
premultiplied layers, shading tables, and the conversion of a float canvas to uint8.

Two kinds of destination:

- premultiplied float32 canvases (scenes, Canvas): ``over_premul`` per pixel, ``over_coverage`` per array;
- straight-alpha uint8 images, RGBA (H, W, 4) or RGB (H, W, 3), as render_text returns them and draw_text
  draws into them: ``over_store`` is the one blend that writes such a pixel, from a premultiplied source
  over a straight destination; ``shade_px`` (colour over a background colour, render_text's shading),
  ``over_coverage8`` (a colour at per-pixel coverage, draw_text) and ``over_layer`` (a premultiplied RGBA
  raster in the blending space: stroke layers, scenes), ``over_premul_rgba8`` (colour glyphs: a
  premultiplied RGBA8 raster in sRGB values) and ``shade_fill_over`` (outline text: the fill over the
  stroke over the background, from both coverages) all end in it.

Blending is in the values given: sRGB values by default, linear light when ``linear`` (the colours are then
linear, destination pixels are decoded through ``decode_table(True)`` and results encoded back to sRGB).
"""

import numpy as np

from ._jit import jit, jit_inline

__all__ = [
    "decode_table",
    "over_coverage",
    "over_coverage8",
    "over_layer",
    "over_premul",
    "over_premul_rgba8",
    "over_store",
    "shade_fill_over",
    "shade_lut",
    "shade_px",
    "srgb_decode",
    "srgb_encode",
    "srgb_to_linear",
    "to_straight_rgba8",
]


@jit_inline
def srgb_encode(v):
    """Linear light -> sRGB value (0..1, unclamped)."""
    return 12.92 * v if v <= 0.0031308 else 1.055 * v ** (1.0 / 2.4) - 0.055


@jit_inline
def srgb_decode(v):
    """sRGB value -> linear light (0..1)."""
    return v / 12.92 if v <= 0.04045 else ((v + 0.055) / 1.055) ** 2.4


def srgb_to_linear(v: float) -> float:
    """srgb_decode for Python callers (colours of a plan; the same arithmetic)."""
    return v / 12.92 if v <= 0.04045 else ((v + 0.055) / 1.055) ** 2.4


def _table(linear: bool) -> np.ndarray:
    unit = [k / 255.0 for k in range(256)]
    t = np.array([[srgb_to_linear(v) for v in unit] if linear else unit, unit])
    t.setflags(write=False)
    return t


#: decode_table's two tables, as globals the kernels can read (numba freezes global arrays as constants).
decode_table_unit, decode_table_linear = _table(False), _table(True)


def decode_table(linear: bool = False) -> np.ndarray:
    """float64 (2, 256): what uint8 level k of a destination pixel is in the blending space: row 0 its colour
    (k / 255, or that decoded to linear light when ``linear``), row 1 its alpha (k / 255). Table look-ups
    instead of divisions: the same values, several times faster per pixel."""
    return decode_table_linear if linear else decode_table_unit


# -- premultiplied float canvases ----------------------------------------------------------------------


@jit_inline
def _clip(dst, h, w, top, left):
    """Rows [i0, i1) and columns [j0, j1) of an (h, w) source placed at (top, left) that land on dst."""
    H, W = dst.shape[0], dst.shape[1]
    return max(0, -top), min(h, H - top), max(0, -left), min(w, W - left)


@jit_inline
def over_premul(canvas, i, j, c, rgba):
    """Source-over of colour rgba (premultiplied r, g, b, then a) at coverage c onto canvas[i, j]."""
    f = 1.0 - rgba[3] * c
    canvas[i, j, 0] = rgba[0] * c + canvas[i, j, 0] * f
    canvas[i, j, 1] = rgba[1] * c + canvas[i, j, 1] * f
    canvas[i, j, 2] = rgba[2] * c + canvas[i, j, 2] * f
    canvas[i, j, 3] = rgba[3] * c + canvas[i, j, 3] * f


@jit
def over_coverage(canvas, cov, top, left, rgba):
    """canvas[top:, left:] = colour * cov  over  canvas (premultiplied, in place).

    ``cov`` is float32 (h, w); the window is clipped to the canvas. ``rgba`` is
    the colour premultiplied (r a, g a, b a, a), in 0..1 in the canvas' space.
    """
    i0, i1, j0, j1 = _clip(canvas, cov.shape[0], cov.shape[1], top, left)
    for i in range(i0, i1):
        for j in range(j0, j1):
            c = cov[i, j]
            if c > 0.0:
                over_premul(canvas, top + i, left + j, c, rgba)


@jit
def to_straight_rgba8(canvas, linear, out):
    """Premultiplied float canvas -> straight-alpha uint8 RGBA (sRGB encoded if ``linear``)."""
    H, W = canvas.shape[0], canvas.shape[1]
    for i in range(H):
        for j in range(W):
            a = canvas[i, j, 3]
            if a <= 0.0:
                for c in range(4):
                    out[i, j, c] = 0
                continue
            for c in range(3):
                v = min(max(canvas[i, j, c] / a, 0.0), 1.0)
                if linear:
                    v = srgb_encode(v)
                out[i, j, c] = np.uint8(int(v * 255.0 + 0.5))
            out[i, j, 3] = np.uint8(int(min(a, 1.0) * 255.0 + 0.5))


# -- straight uint8 images --------------------------------------------------------------------------


@jit_inline
def over_store(pr, pg, pb, sa, br, bg, bb, ba, linear, out, i, j):
    """out[i, j] = premultiplied source (pr, pg, pb, sa) over the straight colour (br, bg, bb, ba), stored
    straight as uint8 (sRGB encoded if ``linear``). RGB images (3 channels) are opaque: ba is 1 there and
    only the colour is stored."""
    k = ba * (1.0 - sa)
    a = sa + k
    nc = out.shape[2]
    if a <= 0.0:
        for ch in range(nc):
            out[i, j, ch] = 0
        return
    inv = 1.0 / a
    v = (pr + br * k) * inv
    if linear:
        v = srgb_encode(v)
    out[i, j, 0] = np.uint8(int(min(max(v, 0.0), 1.0) * 255.0 + 0.5))
    v = (pg + bg * k) * inv
    if linear:
        v = srgb_encode(v)
    out[i, j, 1] = np.uint8(int(min(max(v, 0.0), 1.0) * 255.0 + 0.5))
    v = (pb + bb * k) * inv
    if linear:
        v = srgb_encode(v)
    out[i, j, 2] = np.uint8(int(min(max(v, 0.0), 1.0) * 255.0 + 0.5))
    if nc == 4:
        out[i, j, 3] = np.uint8(int(min(a, 1.0) * 255.0 + 0.5))


@jit_inline
def shade_px(c, fg, bg, linear, out, i, j):
    """out[i, j] = straight colour fg at coverage c over the straight colour bg."""
    sa = fg[3] * c
    over_store(fg[0] * sa, fg[1] * sa, fg[2] * sa, sa, bg[0], bg[1], bg[2], bg[3], linear, out, i, j)


@jit
def shade_lut(fg, bg, inv_gamma, linear, levels):
    """The (levels + 1, 4) uint8 pixels of colour ``fg`` over ``bg`` at coverage k / levels, k = 0..levels.

    Every pixel one glyph covers has such a coverage (popcount / samples), so
    text painting looks them up instead of blending (kernels/window.py).
    """
    lut = np.empty((1, levels + 1, 4), np.uint8)
    for k in range(levels + 1):
        c = k / levels
        if inv_gamma != 1.0 and c > 0.0:
            c = c**inv_gamma
        shade_px(c, fg, bg, linear, lut, 0, k)
    return lut[0]


@jit_inline
def _dest(out, i, j, dec):
    """The straight colour of uint8 pixel out[i, j] in the blending space (alpha 1 for RGB images); ``dec``
    is decode_table(linear)."""
    a = dec[1, out[i, j, 3]] if out.shape[2] == 4 else 1.0
    return dec[0, out[i, j, 0]], dec[0, out[i, j, 1]], dec[0, out[i, j, 2]], a


@jit
def over_coverage8(target, cov, top, left, fg, inv_gamma, linear, dec):
    """Straight colour ``fg`` at per-pixel coverage ``cov`` (float32 (h, w), raised to ``inv_gamma``) over
    the uint8 RGBA or RGB ``target`` at (top, left), in place; clipped to the target, zero coverage skipped.
    ``dec``: decode_table(linear).

    An opaque colour at full coverage replaces the pixel: its bytes are those over_store gives any
    destination there (k = 0, a = 1), computed once.
    """
    i0, i1, j0, j1 = _clip(target, cov.shape[0], cov.shape[1], top, left)
    solid = np.empty((1, 1, target.shape[2]), np.uint8)
    over_store(fg[0], fg[1], fg[2], 1.0, 0.0, 0.0, 0.0, 1.0, linear, solid, 0, 0)
    opaque = fg[3] == 1.0
    for i in range(i0, i1):
        for j in range(j0, j1):
            c = np.float64(cov[i, j])
            if c > 0.0:
                ti, tj = top + i, left + j
                if c == 1.0 and opaque:
                    for ch in range(target.shape[2]):
                        target[ti, tj, ch] = solid[0, 0, ch]
                    continue
                if inv_gamma != 1.0:
                    c = c**inv_gamma
                br, bg, bb, ba = _dest(target, ti, tj, dec)
                sa = fg[3] * c
                over_store(fg[0] * sa, fg[1] * sa, fg[2] * sa, sa, br, bg, bb, ba, linear, target, ti, tj)


@jit
def over_layer(target, layer, top, left, linear, dec, scale):
    """Source-over of a premultiplied RGBA ``layer`` (h, w, 4) onto the uint8 RGBA or RGB ``target`` at
    (top, left), in place; clipped to the target, transparent pixels skipped.

    ``dec``: decode_table(linear). ``layer`` is premultiplied, in the blending space (sRGB values, or linear
    light when ``linear``), its
    values times ``scale`` in 0..1 (1/255 for uint8 layers): a stroke layer or a colour glyph composites
    through here onto an image.
    """
    i0, i1, j0, j1 = _clip(target, layer.shape[0], layer.shape[1], top, left)
    for i in range(i0, i1):
        for j in range(j0, j1):
            sa = np.float64(layer[i, j, 3]) * scale
            if sa > 0.0:
                ti, tj = top + i, left + j
                br, bg, bb, ba = _dest(target, ti, tj, dec)
                over_store(
                    np.float64(layer[i, j, 0]) * scale,
                    np.float64(layer[i, j, 1]) * scale,
                    np.float64(layer[i, j, 2]) * scale,
                    sa,
                    br,
                    bg,
                    bb,
                    ba,
                    linear,
                    target,
                    ti,
                    tj,
                )


@jit
def over_premul_rgba8(out, src, top, left, linear):
    """Premultiplied RGBA8 ``src`` source-over straight RGBA8 ``out`` at (top, left), in place, clipped.

    The colour glyphs' draw (glyphmask.colorfont.paint rasters onto render_text's image).
    Both hold sRGB values; with ``linear`` the blend is done in linear light (the
    source's colour un-premultiplied, decoded and premultiplied again).
    """
    dec = decode_table_linear if linear else decode_table_unit
    i0, i1, j0, j1 = _clip(out, src.shape[0], src.shape[1], top, left)
    for i in range(i0, i1):
        for j in range(j0, j1):
            sa8 = src[i, j, 3]
            if sa8 == 0:
                continue
            sa = sa8 / 255.0
            s0, s1, s2 = src[i, j, 0] / 255.0, src[i, j, 1] / 255.0, src[i, j, 2] / 255.0
            if linear:
                s0 = srgb_decode(min(s0 / sa, 1.0)) * sa
                s1 = srgb_decode(min(s1 / sa, 1.0)) * sa
                s2 = srgb_decode(min(s2 / sa, 1.0)) * sa
            ti, tj = top + i, left + j
            br, bg, bb, ba = _dest(out, ti, tj, dec)
            over_store(s0, s1, s2, sa, br, bg, bb, ba, linear, out, ti, tj)


@jit
def shade_fill_over(cov_f, cov_s, fg, sc, bg, inv_gamma, linear, levels, lut32, out, out32):
    """Where ``cov_f`` > 0, out = fg at cov_f over (sc at cov_s over bg), from both coverages (outline text).

    ``out`` holds the stroke layer as the window kernel shaded it (sc at cov_s over bg: exact wherever the fill
    does not reach); pixels the fill touches are shaded again from both coverages, so nothing is rounded twice.
    Colours are straight (r, g, b, a) in the blending space (linear light when ``linear``); coverages are raised
    to ``inv_gamma`` first, as one-layer text shades them. Most such pixels lie wholly inside the stroke
    (cov_s = 1) at a coverage of k / ``levels``: they take lut32[k] (shade_lut of fg over the full stroke
    colour) instead of the blend; ``out32`` is ``out`` viewed as uint32 pixels.
    """
    H, W = cov_f.shape
    for i in range(H):
        for j in range(W):
            cf = np.float64(cov_f[i, j])
            if cf == 0.0:
                continue
            cs = np.float64(cov_s[i, j])
            if cs == 1.0:
                t = cf * levels
                k = int(t)
                if k == t:
                    out32[i, j] = lut32[k]
                    continue
            if inv_gamma != 1.0:
                cf = cf**inv_gamma
                cs = cs**inv_gamma
            # The stroke over the background, kept premultiplied (d0..d2, da), is the destination of the fill.
            a_s = sc[3] * cs
            k_s = bg[3] * (1.0 - a_s)
            da = a_s + k_s
            sa = fg[3] * cf
            k = da * (1.0 - sa)
            a = sa + k
            # over_store of the fill over the straight stroke-over-background colour (d / da): written with
            # the premultiplied destination so a transparent one (da = 0) needs no division.
            f = 1.0 - sa
            over_store(
                fg[0] * sa + (sc[0] * a_s + bg[0] * k_s) * f,
                fg[1] * sa + (sc[1] * a_s + bg[1] * k_s) * f,
                fg[2] * sa + (sc[2] * a_s + bg[2] * k_s) * f,
                a,
                0.0,
                0.0,
                0.0,
                0.0,
                linear,
                out,
                i,
                j,
            )
