"""Images: the RGBA result type, and the canvas that composites coverage into it."""

from __future__ import annotations

import io
import os

import numpy as np

from .color import parse_color
from .kernels.composite import over_coverage, to_straight_rgba8

__all__ = ["Image", "Canvas", "srgb_to_linear"]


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
        """Encode as PNG or WebP (lossless unless ``quality`` is given)."""
        fmt = format.lower()
        if fmt not in ("png", "webp"):
            raise ValueError(f"format: got {format!r}, expected 'png' or 'webp'")
        buf = io.BytesIO()
        if fmt == "webp":
            options.setdefault("lossless", "quality" not in options)
        self.to_pil().save(buf, format=fmt.upper(), **options)
        return buf.getvalue()

    def to_png(self) -> bytes:
        return self.encode("png")

    def save(self, path) -> None:
        """Write to ``path``; the format follows the extension (.png or .webp)."""
        ext = os.path.splitext(str(path))[1].lower().lstrip(".") or "png"
        with open(path, "wb") as f:
            f.write(self.encode(ext))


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
