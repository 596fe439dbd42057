"""Compositing kernels: coverage x colour, source-over onto a premultiplied float canvas."""

import numpy as np

from ._jit import jit

__all__ = ["over_coverage", "to_straight_rgba8", "shade_lut", "over_premul_rgba8"]


@jit
def over_coverage(canvas, cov, top, left, r, g, b, a):
    """canvas[top:, left:] = colour * cov  over  canvas (premultiplied, in place).

    ``cov`` is float32 (h, w); the window is clipped to the canvas. (r, g, b)
    are straight, a the colour's alpha; all in 0..1 in the canvas' space.
    """
    H, W = canvas.shape[0], canvas.shape[1]
    h, w = cov.shape
    i0, j0 = max(0, -top), max(0, -left)
    i1, j1 = min(h, H - top), min(w, W - left)
    pr, pg, pb = r * a, g * a, b * a
    for i in range(i0, i1):
        row = canvas[top + i]
        for j in range(j0, j1):
            c = cov[i, j]
            if c <= 0.0:
                continue
            px = row[left + j]
            k = 1.0 - a * c
            px[0] = pr * c + px[0] * k
            px[1] = pg * c + px[1] * k
            px[2] = pb * c + px[2] * k
            px[3] = a * c + px[3] * k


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
                    v = 12.92 * v if v <= 0.0031308 else 1.055 * v ** (1.0 / 2.4) - 0.055
                out[i, j, c] = np.uint8(int(v * 255.0 + 0.5))
            out[i, j, 3] = np.uint8(int(min(a, 1.0) * 255.0 + 0.5))


@jit
def _shade_px(c, fg, bg, linear, out, i, j):
    sa = fg[3] * c
    k = bg[3] * (1.0 - sa)
    a = sa + k
    if a <= 0.0:
        for ch in range(4):
            out[i, j, ch] = 0
        return
    inv = 1.0 / a
    for ch in range(3):
        v = (fg[ch] * sa + bg[ch] * k) * inv
        if linear:
            v = 12.92 * v if v <= 0.0031308 else 1.055 * v ** (1.0 / 2.4) - 0.055
        out[i, j, ch] = np.uint8(int(min(max(v, 0.0), 1.0) * 255.0 + 0.5))
    out[i, j, 3] = np.uint8(int(min(a, 1.0) * 255.0 + 0.5))


@jit
def shade_lut(fg, bg, inv_gamma, linear, levels):
    """The (levels + 1, 4) uint8 pixels of colour ``fg`` over ``bg`` at coverage k / levels, k = 0..levels.

    Every pixel one glyph covers has such a coverage (popcount / samples), so
    text painting looks them up instead of blending (window.draw_packed16).
    """
    lut = np.empty((1, levels + 1, 4), np.uint8)
    for k in range(levels + 1):
        c = k / levels
        if inv_gamma != 1.0 and c > 0.0:
            c = c ** inv_gamma
        _shade_px(c, fg, bg, linear, lut, 0, k)
    return lut[0]


@jit
def _decode(v):
    return v / 12.92 if v <= 0.04045 else ((v + 0.055) / 1.055) ** 2.4


@jit
def _encode(v):
    return 12.92 * v if v <= 0.0031308 else 1.055 * v ** (1.0 / 2.4) - 0.055


@jit
def over_premul_rgba8(out, src, top, left, linear):
    """Premultiplied RGBA8 ``src`` source-over straight RGBA8 ``out`` at (top, left), in place, clipped.

    The colour glyphs' draw (glyphmask.paint rasters onto render_text's image).
    Both hold sRGB values; with ``linear`` the blend is done in linear light.
    """
    H, W = out.shape[0], out.shape[1]
    h, w = src.shape[0], src.shape[1]
    for i in range(max(0, -top), min(h, H - top)):
        for j in range(max(0, -left), min(w, W - left)):
            sa8 = src[i, j, 3]
            if sa8 == 0:
                continue
            px = out[top + i, left + j]
            sa = sa8 / 255.0
            da = px[3] / 255.0
            k = da * (1.0 - sa)
            a = sa + k
            for c in range(3):
                s = src[i, j, c] / 255.0
                d = px[c] / 255.0
                if linear:
                    s = _decode(min(s / sa, 1.0)) * sa
                    d = _decode(d)
                v = (s + d * k) / a
                if linear:
                    v = _encode(v)
                px[c] = np.uint8(int(min(max(v, 0.0), 1.0) * 255.0 + 0.5))
            px[3] = np.uint8(int(min(a, 1.0) * 255.0 + 0.5))
