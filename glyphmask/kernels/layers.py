"""Layered text shading: a fill layer's coverage over an already shaded stroke layer (outline text)."""

import numpy as np

from ._jit import jit

__all__ = ["shade_fill_over"]


@jit
def _encode(v, linear):
    v = min(max(v, 0.0), 1.0)
    if linear:
        v = 12.92 * v if v <= 0.0031308 else 1.055 * v ** (1.0 / 2.4) - 0.055
    return np.uint8(int(v * 255.0 + 0.5))


@jit
def shade_fill_over(cov_f, cov_s, fg, sc, bg, inv_gamma, linear, levels, lut32, out, out32):
    """Where ``cov_f`` > 0, out = fg at cov_f over (sc at cov_s over bg), source-over in float64.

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
                cf = cf ** inv_gamma
                cs = cs ** inv_gamma
            a_s = sc[3] * cs
            k_s = bg[3] * (1.0 - a_s)
            a_f = fg[3] * cf
            k_f = 1.0 - a_f
            a = a_f + (a_s + k_s) * k_f
            if a <= 0.0:
                for ch in range(4):
                    out[i, j, ch] = 0
                continue
            inv = 1.0 / a
            for ch in range(3):
                out[i, j, ch] = _encode((fg[ch] * a_f + (sc[ch] * a_s + bg[ch] * k_s) * k_f) * inv, linear)
            out[i, j, 3] = np.uint8(int(min(a, 1.0) * 255.0 + 0.5))
