"""Subpixel window draw: cached glyph masks -> coverage at any 1/N px offset, by shift tables and popcount.

A glyph cached with its pen on an integer pixel is drawn with its pen at
x = n + h/N, y = m + v/N. Output pixel (s, u) of the glyph's footprint covers
a window straddling four cached texels: TL (s-1, u-1), TR (s-1, u), BL (s, u-1)
and BR (s, u). HT[h] selects the bits taken from the left texel column,
VT[v] those from the upper row, so

    coverage * N = popcount(TL & HT & VT) + popcount(TR & ~HT & VT)
                 + popcount(BL & HT & ~VT) + popcount(BR & ~HT & ~VT).

Every sample sits at (k + 0.5) / N, so offsets rounded to 1/N px (half up)
select exactly the same samples as the exact offset. Cached masks carry a
one-pixel zero border: footprint rows and columns 1..size-1 are all that can
be non-zero, and their four texels are always in range (no bounds checks).
"""

import functools

import numpy as np

from ._jit import jit, jit_inline
from .bits import ALL64, popcount64
from .composite import over_coverage8, shade_px

__all__ = [
    "COVERAGE",
    "OVER",
    "SHADE",
    "instance_rows",
    "pack_windows16",
    "popcount64",
    "window_kernel",
    "window_tables16",
    "window_tables64",
]

#: Variants of the draw kernel (window_kernel's ``paint``): coverage only; shaded into a fresh RGBA image
#: (from a table of the colour at each coverage level); composited onto an existing uint8 image.
COVERAGE, SHADE, OVER = 0, 1, 2


def window_tables16(ht: np.ndarray, vt: np.ndarray) -> np.ndarray:
    """The packed 16-sample form: K[h * 16 + v] = H64[h] & V64[v], lanes (TL, TR, BL, BR) of 16 bits.

    With G = TL | TR << 16 | BL << 32 | BR << 48, coverage * 16 = popcount(G & K[h * 16 + v]).
    """
    h = ht.astype(np.uint64)[:, None]
    v = vt.astype(np.uint64)[None, :]
    nh, nv = h ^ np.uint64(0xFFFF), v ^ np.uint64(0xFFFF)
    k = (h & v) | ((nh & v) << np.uint64(16)) | ((h & nv) << np.uint64(32)) | ((nh & nv) << np.uint64(48))
    return np.ascontiguousarray(k.reshape(-1))


def window_tables64(ht: np.ndarray, vt: np.ndarray) -> np.ndarray:
    """The 64-sample form: rows (HT, VT) as one uint64 (2, 64) array (four popcounts per pixel)."""
    return np.ascontiguousarray(np.stack([ht, vt]).astype(np.uint64))


@jit
def _paint_pending(cov, levels, fg, bg, inv_gamma, linear, lut32, out, out32, pending, npend):
    """Shade queued pixels from their final coverage, as one glyph's pixels are: table or blend.

    The draw loop combines overlapping glyphs as a + b (1 - a). In the SHADE
    variant a pixel's first touch writes its colour from the table (its
    coverage is n / levels); its second touch queues it here (once: later
    touches find it queued), so the blend stays out of the loop. The last
    write of a pixel is the one for its final coverage, as if shaded after
    drawing.
    """
    W = cov.shape[1]
    for q in range(npend):
        i, j = pending[q] // W, pending[q] % W
        c = cov[i, j]
        t = c * np.float32(levels)
        k = int(t)
        if k == t:
            out32[i, j] = lut32[k]
        else:
            cc = np.float64(c)
            if inv_gamma != 1.0:
                cc = cc**inv_gamma
            shade_px(cc, fg, bg, linear, out, i, j)


@jit
def _pending_capacity(mw, mh, inst, H, W):
    """Room for the queue of blended pixels: the instances' footprints clipped to the canvas, at most
    the canvas (a pixel is queued once), so scratch scales with the image, not with the glyphs."""
    cap = 0
    for k in range(inst.shape[0]):
        g, x0, y0 = inst[k, 0], inst[k, 1], inst[k, 2]
        du = min(mw[g], W - x0) - max(1, -x0)
        dv = min(mh[g], H - y0) - max(1, -y0)
        if du > 0 and dv > 0:
            cap += du * dv
            if cap >= H * W:
                return H * W
    return max(cap, 1)


@jit
def _fill(out32, value):
    H, W = out32.shape
    for i in range(H):
        for j in range(W):
            out32[i, j] = value


@jit
def pack_windows16(masks, mask_off, mw, mh, packed):
    """For replayed draws: packed[s, u] = TL | TR << 16 | BL << 32 | BR << 48, the window's four texels.

    Built once per prepared draw, it turns each output pixel into one load,
    one AND and one popcount (draw_packed16). Rows/columns 0 stay unused.
    """
    for g in range(mw.size):
        base, w, h = mask_off[g], mw[g], mh[g]
        for s in range(1, h):
            up = base + (s - 1) * w
            lo = base + s * w
            for u in range(1, w):
                packed[lo + u] = (
                    np.uint64(masks[up + u - 1])
                    | (np.uint64(masks[up + u]) << np.uint64(16))
                    | (np.uint64(masks[lo + u - 1]) << np.uint64(32))
                    | (np.uint64(masks[lo + u]) << np.uint64(48))
                )


@jit_inline
def _quantise(c, N):
    """Pen coordinate c -> (whole pixel, offset in 1/N px): rounded half up, carried into the pixel at N."""
    i = np.floor(c)
    h = np.floor((c - i) * N + 0.5)
    if h == N:
        i += 1.0
        h = 0.0
    return i, h


@jit
def instance_rows(boxes, slots, fi, scales, xs, ys, dx, dy, N, W, H, left, top, inst, need, grow):
    """Instance rows (slot, x, y, h, v) of the glyphs whose mask image can reach the W x H canvas.

    Per glyph k (fonttables.by_font's rows): its ink box in font units (boxes[k]: inf when empty,
    nothing drawn; NaN when not read yet), its atlas slot (slots[k]) and its font fi[k], at
    scales[fi[k]] px per unit. The pen (xs + dx, ys + dy) splits into whole pixels and 1/N px offsets,
    rounding half up and carrying at N: every sample sits at (k + 0.5) / N, so the rounded offset
    selects the same samples as the exact one. The mask image is cache.glyph_placement's. A glyph counts
    as on the canvas when its drawn rows/columns 1..size-1 may reach it (a pixel of slack either way);
    one without a slot yet (slots[k] < 0, or a slot newer than ``left``/``top``) or without a box read
    is flagged in ``need`` instead. ``grow``: whole pixels the atlas' images add on every side (stroked
    glyphs; 0 for plain ones). Returns (rows written, glyphs flagged).
    """
    m = 0
    flagged = 0
    for k in range(slots.size):
        b = boxes[k]
        if b[0] != b[0]:
            need[k] = True
            flagged += 1
            continue
        if not b[0] < np.inf:
            continue
        sc = scales[fi[k]]
        ix, hx = _quantise(xs[k] + dx, N)
        iy, vy = _quantise(ys[k] + dy, N)
        lf = np.floor(b[0] * sc) - 1.0 - grow
        tp = np.floor(-b[3] * sc) - 1.0 - grow
        w = max(2.0, np.ceil(b[2] * sc) + 1.0 + grow - lf)
        h = max(2.0, np.ceil(-b[1] * sc) + 1.0 + grow - tp)
        x0, y0 = ix + lf, iy + tp
        if x0 + w > -1.0 and x0 < W + 1.0 and y0 + h > -1.0 and y0 < H + 1.0:
            s = slots[k]
            if s < 0 or s >= left.size:  # not there, or appended by another thread after left/top were read
                need[k] = True
                flagged += 1
                continue
            inst[m, 0] = s
            inst[m, 1] = np.int64(ix) + left[s]
            inst[m, 2] = np.int64(iy) + top[s]
            inst[m, 3] = np.int64(hx)
            inst[m, 4] = np.int64(vy)
            m += 1
    return m, flagged


@functools.cache
def window_kernel(samples: int, paint: int):
    """The draw kernel for ``samples`` (16 or 64) and variant ``paint`` (COVERAGE, SHADE or OVER), built once.

    ``draw(data, off, mw, mh, inst, tables, cov, args)`` draws glyph instances
    into float32 ``cov`` (H, W): inst rows (glyph, x, y, h, v) index
    off/mw/mh, (x, y) is the output pixel of the cached texel (0, 0), (h, v)
    the offset in 1/samples px; footprints are clipped to ``cov``. With 16
    samples ``data`` holds pack_windows16's words and ``tables`` is
    window_tables16's (one AND and one popcount per pixel); with 64 it holds
    the uint64 masks and ``tables`` is window_tables64's (four). ``args``:

    - COVERAGE: ``()``;
    - SHADE: ``(fill, fg, bg, inv_gamma, linear, lut32, out, out32)``: pixels are
      shaded into ``out`` (uint8 RGBA, ``out32`` its uint32 view) as they are
      drawn (see _paint_pending), after filling it with lut32[0] when ``fill``;
    - OVER: ``(last, fg, inv_gamma, linear, dec, target, top, left)``: after the
      last batch (``last``) the coverage is composited onto the uint8 RGBA/RGB
      ``target`` at (top, left) (composite.over_coverage8).

    The variant and sample count are closure constants: numba compiles one
    specialised loop per kernel (no flags tested per pixel, no placeholder
    arrays), and caches it on disk (ints only in the closure keep its cache key
    stable across processes).
    """
    if samples not in (16, 64) or paint not in (COVERAGE, SHADE, OVER):
        raise ValueError(f"window_kernel: got samples={samples!r}, paint={paint!r}, expected 16 or 64 and a variant")
    N, mode = samples, paint

    @jit
    def draw(data, off, mw, mh, inst, tables, cov, args):
        H, W = cov.shape
        inv = np.float32(1.0 / N)
        npend = np.int64(0)  # a literal 0 compiled _paint_pending once more (kernels/_jit.py)
        shading = False
        if mode == SHADE:
            fill, fg, bg, inv_gamma, linear, lut32, out, out32 = args
            if fill:
                _fill(out32, lut32[0])
            pending = np.empty(_pending_capacity(mw, mh, inst, H, W), np.int64)
            queued = np.zeros((H, W), np.uint8)
            # Tested per pixel at run time although always true: with the closure constant alone, LLVM
            # compiled this loop 10-20% slower (measured on the warm draws, same machine, interleaved).
            shading = lut32.size > 0
        full = ALL64
        for k in range(inst.shape[0]):
            g, x0, y0, h, v = inst[k, 0], inst[k, 1], inst[k, 2], inst[k, 3], inst[k, 4]
            base, w, hh = off[g], mw[g], mh[g]
            if N == 16:
                key = tables[h * 16 + v]
            else:
                hl, vu = tables[0, h], tables[1, v]
                hr, vd = hl ^ full, vu ^ full
            s0, s1 = max(1, -y0), min(hh, H - y0)
            u0, u1 = max(1, -x0), min(w, W - x0)
            for s in range(s0, s1):
                lo = base + s * w
                up = lo - w
                for u in range(u0, u1):
                    if N == 16:
                        n = popcount64(data[lo + u] & key)
                    else:
                        n = (
                            popcount64(data[up + u - 1] & hl & vu)
                            + popcount64(data[up + u] & hr & vu)
                            + popcount64(data[lo + u - 1] & hl & vd)
                            + popcount64(data[lo + u] & hr & vd)
                        )
                    if n:
                        i, j = y0 + s, x0 + u
                        a = cov[i, j]
                        if a == 0.0:
                            cov[i, j] = np.float32(n) * inv
                            if mode == SHADE and shading:
                                out32[i, j] = lut32[n]
                        else:
                            cov[i, j] = a + (np.float32(n) * inv) * (np.float32(1.0) - a)
                            if mode == SHADE and shading:
                                if not queued[i, j]:
                                    queued[i, j] = 1
                                    pending[npend] = i * W + j
                                    npend += 1
        if mode == SHADE:  # N as an int64, not a literal: one _paint_pending for both sample counts
            _paint_pending(cov, np.int64(N), fg, bg, inv_gamma, linear, lut32, out, out32, pending, npend)
        if mode == OVER:
            last, fg, inv_gamma, linear, dec, target, top, left = args
            if last:
                over_coverage8(target, cov, top, left, fg, inv_gamma, linear, dec)

    return draw
