"""Images: the RGBA result type, and the canvas that composites coverage into it."""

from __future__ import annotations

import io
import os
import struct
import zlib

import numpy as np

from . import config
from .color import parse_color
from .kernels.composite import over_coverage, to_straight_rgba8
from .kernels.png import pack_scanlines, palette_scanlines

__all__ = ["Image", "Canvas", "srgb_to_linear", "encode_png"]

_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_STRATEGIES = {"default": zlib.Z_DEFAULT_STRATEGY, "rle": zlib.Z_RLE, "filtered": zlib.Z_FILTERED}


def _chunk(tag: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(data, zlib.crc32(tag)))


def _pillow_png(array: np.ndarray) -> bytes:
    """Truecolour PNG through Pillow (its adaptive filters), in the fewest channels that hold the pixels."""
    from PIL import Image as PILImage

    opaque = bool((array[..., 3] == 255).all())
    rgb = array[..., :3]
    grey = bool((rgb[..., 0] == rgb[..., 1]).all() and (rgb[..., 1] == rgb[..., 2]).all())
    if grey:
        data, mode = (array[..., 0], "L") if opaque else (array[..., [0, 3]], "LA")
    else:
        data, mode = (rgb, "RGB") if opaque else (array, "RGBA")
    buf = io.BytesIO()
    PILImage.fromarray(np.ascontiguousarray(data), mode).save(buf, format="PNG",
                                                               compress_level=config.PNG_TRUECOLOR_LEVEL)
    return buf.getvalue()


def encode_png(array: np.ndarray) -> bytes:
    """PNG of a (H, W, 4) uint8 straight-alpha array, in the smallest form that decodes to the same pixels.

    At most 256 distinct pixels (every text render: one colour over one
    background): a palette image (1, 2, 4 or 8 bits per pixel; transparency in
    tRNS). Otherwise truecolour with as few channels as the pixels need (grey,
    grey + alpha, RGB, RGBA). Decoding and converting to RGBA gives ``array``
    back exactly.

    >>> a = np.zeros((2, 3, 4), np.uint8); a[0, 0] = (255, 0, 0, 255)
    >>> from PIL import Image as P
    >>> np.array_equal(np.array(P.open(io.BytesIO(encode_png(a))).convert("RGBA")), a)
    True
    """
    H, W = array.shape[:2]
    px = np.ascontiguousarray(array).view(np.uint32).reshape(H, W)
    raw = np.empty((H, W + 1), np.uint8)
    palette = np.empty(256, np.uint32)
    n = palette_scanlines(px, raw, palette)
    if n < 0:
        return _pillow_png(array)
    png = _palette_png(raw, palette, n, W, H)
    if H * W <= config.PNG_SMALL_PIXELS:
        # Where the image is tiny, the palette's own bytes can outweigh what it saves: keep the smaller.
        other = _pillow_png(array)
        return other if len(other) < len(png) else png
    return png


def _palette_png(raw, palette, n, W, H) -> bytes:
    pal = palette[:n].view(np.uint8).reshape(n, 4)
    # tRNS gives the alpha of the first entries (the rest are opaque): up to the last translucent one.
    translucent = np.flatnonzero(pal[:, 3] != 255)
    ntrns = int(translucent[-1]) + 1 if len(translucent) else 0
    bits = 1 if n <= 2 else 2 if n <= 4 else 4 if n <= 16 else 8
    if bits < 8:
        packed = np.empty((H, 1 + (W * bits + 7) // 8), np.uint8)
        pack_scanlines(raw, bits, packed)
        raw = packed
    level, strategy = config.PNG_PALETTE_ZLIB
    z = zlib.compressobj(level, zlib.DEFLATED, 15, 9, _STRATEGIES[strategy])
    idat = z.compress(raw.data) + z.flush()
    return b"".join((_PNG_SIGNATURE, _chunk(b"IHDR", struct.pack(">IIBBBBB", W, H, bits, 3, 0, 0, 0)),
                     _chunk(b"PLTE", pal[:, :3].tobytes()),
                     _chunk(b"tRNS", pal[:ntrns, 3].tobytes()) if ntrns else b"",
                     _chunk(b"IDAT", idat), _chunk(b"IEND", b"")))


def srgb_to_linear(v: float) -> float:
    return v / 12.92 if v <= 0.04045 else ((v + 0.055) / 1.055) ** 2.4


class Image:
    """An RGBA image: a (height, width, 4) uint8 array of straight (not premultiplied) alpha.

    >>> img = Image(np.zeros((2, 3, 4), np.uint8))
    >>> img.width, img.height, img.to_png()[:4]
    (3, 2, b'\\x89PNG')
    """

    __slots__ = ("array",)

    def __init__(self, array: np.ndarray):
        array = np.asarray(array)
        if array.dtype != np.uint8 or array.ndim != 3 or array.shape[2] != 4:
            raise ValueError(f"array: expected a (height, width, 4) uint8 array, got {array.dtype} {array.shape}")
        self.array = array

    @property
    def width(self) -> int:
        return int(self.array.shape[1])

    @property
    def height(self) -> int:
        return int(self.array.shape[0])

    def __repr__(self) -> str:
        return f"Image({self.width}x{self.height})"

    def to_pil(self):
        from PIL import Image as PILImage

        return PILImage.fromarray(self.array, "RGBA")

    def encode(self, format: str = "png", **options) -> bytes:
        """Encode as PNG (see :func:`encode_png`; Pillow's encoder where ``options`` are given) or WebP
        (lossless unless ``quality`` is given)."""
        fmt = check_format(format)
        if fmt == "png" and not options:
            return encode_png(self.array)
        buf = io.BytesIO()
        if fmt == "webp":
            options.setdefault("lossless", "quality" not in options)
        self.to_pil().save(buf, format=fmt.upper(), **options)
        return buf.getvalue()

    def to_png(self) -> bytes:
        return self.encode("png")

    def save(self, path) -> None:
        """Write to ``path``; the format follows the extension (.png or .webp)."""
        data = self.encode(format_for_path(path))  # checked before the file is opened
        with open(path, "wb") as f:
            f.write(data)


def check_format(format) -> str:
    """'png' or 'webp' (any case); ValueError naming the field otherwise."""
    fmt = format.lower() if isinstance(format, str) else format
    if fmt not in ("png", "webp"):
        raise ValueError(f"format: got {format!r}, expected 'png' or 'webp'")
    return fmt


def format_for_path(path) -> str:
    """The image format a file name asks for (by its extension; none means PNG), checked."""
    return check_format(os.path.splitext(str(path))[1].lower().lstrip(".") or "png")


class Canvas:
    """A premultiplied float32 RGBA accumulation buffer.

    Blends in sRGB values by default (as tiny-skia, SVG and browsers do);
    ``linear=True`` blends in linear light and encodes back to sRGB at the end.

    >>> c = Canvas(4, 2, background="#fff")
    >>> c.draw_coverage(np.full((2, 4), 0.5, np.float32), "#000")
    >>> c.to_image().array[0, 0].tolist()
    [128, 128, 128, 255]
    """

    def __init__(self, width: int, height: int, background=None, linear: bool = False):
        self.linear = bool(linear)
        self.data = np.zeros((height, width, 4), np.float32)
        if background is not None:
            r, g, b, a = self._space(parse_color(background, "background"))
            self.data[:] = (r * a, g * a, b * a, a)

    def _space(self, rgba):
        r, g, b, a = rgba
        if self.linear:
            r, g, b = srgb_to_linear(r), srgb_to_linear(g), srgb_to_linear(b)
        return r, g, b, a

    def draw_coverage(self, cov: np.ndarray, color, top: int = 0, left: int = 0) -> None:
        """Composite ``color`` with per-pixel ``cov`` (float32 in 0..1), source-over, at (top, left)."""
        r, g, b, a = self._space(parse_color(color))
        over_coverage(self.data, np.ascontiguousarray(cov, np.float32), int(top), int(left), r, g, b, a)

    def to_image(self) -> Image:
        out = np.empty(self.data.shape, np.uint8)
        to_straight_rgba8(self.data, self.linear, out)
        return Image(out)
