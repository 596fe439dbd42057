"""PNG kernels: an image's palette and index scanlines in one pass, and packing to 1/2/4-bit depth.

Text renders are one colour over one background, so they hold at most samples + 1
distinct pixels (a few more where glyphs overlap): a palette image of one byte (or
less) per pixel says the same thing as four bytes of RGBA, in a quarter of zlib's time.
"""

import numpy as np

from ._jit import jit

__all__ = ["pack_scanlines", "palette_scanlines"]

_HASH = 1024  # open-addressing slots: 4x the 256 colours a palette can hold, so probes stay short


@jit
def palette_scanlines(px, raw, palette):
    """Index every pixel of ``px`` ((H, W) uint32, RGBA bytes as one word) into ``palette`` (uint32[256]).

    Writes PNG scanlines into ``raw`` ((H, W + 1) uint8): filter byte 0 (none), then
    the palette index of each pixel, in order of first appearance. Returns the
    number of colours, or -1 as soon as a 257th appears (``raw`` is then partial).
    """
    H, W = px.shape
    keys = np.zeros(_HASH, np.uint32)
    slots = np.zeros(_HASH, np.int32)  # index + 1; 0 = empty
    n = 0
    last, last_i = px[0, 0] if H and W else np.uint32(0), -1
    for i in range(H):
        raw[i, 0] = 0
        for j in range(W):
            v = px[i, j]
            if v == last and last_i >= 0:
                raw[i, j + 1] = last_i
                continue
            h = ((np.int64(v) * 2654435761) & 0xFFFFFFFF) >> 22  # Knuth's multiplicative hash: the top 10 of 32 bits
            while True:
                s = slots[h]
                if s == 0:
                    if n == 256:
                        return -1
                    keys[h] = v
                    palette[n] = v
                    n += 1
                    slots[h] = n
                    s = n
                    break
                if keys[h] == v:
                    break
                h = (h + 1) & (_HASH - 1)
            last, last_i = v, s - 1
            raw[i, j + 1] = s - 1
    return n


@jit
def pack_scanlines(raw, bits, out):
    """Pack 8-bit index scanlines ``raw`` ((H, W + 1), filter byte first) to ``bits`` (1, 2 or 4) per pixel.

    ``out`` is (H, 1 + ceil(W * bits / 8)) uint8; pixels fill each byte from its high bits, as PNG orders them.
    """
    H = raw.shape[0]
    W = raw.shape[1] - 1
    per = 8 // bits
    for i in range(H):
        out[i, 0] = raw[i, 0]
        for b in range(out.shape[1] - 1):
            acc = 0
            for k in range(per):
                j = b * per + k
                v = raw[i, j + 1] if j < W else 0
                acc = (acc << bits) | v
            out[i, b + 1] = acc
