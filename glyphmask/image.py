"""Images: the RGBA result type, the canvas that composites coverage into it, and the images drawn into in place
(draw targets: numpy RGBA/RGB arrays, Pillow images) with the layer compositing they share."""

from __future__ import annotations

import io
import os
import struct
import zlib
from collections.abc import Sequence
from typing import Any, TypeVar, cast

import numpy as np

from . import config
from .color import parse_color
from .kernels.composite import decode_table, over_coverage, over_layer, srgb_to_linear, to_straight_rgba8
from .kernels.png import pack_scanlines, palette_scanlines

_T = TypeVar("_T")  # composite_layer returns the target it drew into

__all__ = ["Canvas", "Image", "Target", "composite_layer", "encode_png", "srgb_to_linear"]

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
    PILImage.fromarray(np.ascontiguousarray(data), mode).save(
        buf, format="PNG", compress_level=config.PNG_TRUECOLOR_LEVEL
    )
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


def _palette_png(raw: np.ndarray, palette: np.ndarray, n: int, W: int, H: int) -> bytes:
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
    return b"".join(
        (
            _PNG_SIGNATURE,
            _chunk(b"IHDR", struct.pack(">IIBBBBB", W, H, bits, 3, 0, 0, 0)),
            _chunk(b"PLTE", pal[:, :3].tobytes()),
            _chunk(b"tRNS", pal[:ntrns, 3].tobytes()) if ntrns else b"",
            _chunk(b"IDAT", idat),
            _chunk(b"IEND", b""),
        )
    )


class Image:
    """An RGBA image: a (height, width, 4) uint8 array of straight (not premultiplied) alpha.

    ``origin`` is where the image sits: the pixel position (x, y), in this
    image, of the point it was placed by. For render_text that is the text's
    anchor point (the pen origin of the first baseline unless an ``anchor`` is
    given), so a cropped render keeps its placement: drawn with its top-left
    at P - origin, the anchor lands on P. Scenes and plain arrays: (0, 0).

    >>> img = Image(np.zeros((2, 3, 4), np.uint8))
    >>> img.width, img.height, img.origin, img.to_png()[:4]
    (3, 2, (0.0, 0.0), b'\\x89PNG')
    """

    __slots__ = ("array", "origin")

    def __init__(self, array: np.ndarray, origin: tuple[float, float] = (0.0, 0.0)) -> None:
        array = np.asarray(array)
        if array.dtype != np.uint8 or array.ndim != 3 or array.shape[2] != 4:
            raise ValueError(f"array: expected a (height, width, 4) uint8 array, got {array.dtype} {array.shape}")
        self.array = array
        self.origin = (float(origin[0]), float(origin[1]))

    @property
    def width(self) -> int:
        return int(self.array.shape[1])

    @property
    def height(self) -> int:
        return int(self.array.shape[0])

    def __repr__(self) -> str:
        return f"Image({self.width}x{self.height})"

    def composite(self, layer: np.ndarray, top: int = 0, left: int = 0, *, linear: bool = False) -> None:
        """Source-over of a premultiplied RGBA ``layer`` onto this image at (top, left), in place (see
        :func:`composite_layer`)."""
        composite_layer(self.array, layer, top, left, linear=linear)

    def to_pil(self) -> Any:  # a PIL.Image.Image (Pillow loads on first use)
        from PIL import Image as PILImage

        return PILImage.fromarray(self.array, "RGBA")

    def encode(self, format: str = "png", **options: Any) -> bytes:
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

    def save(self, path: str | os.PathLike) -> None:
        """Write to ``path``; the format follows the extension (.png or .webp)."""
        data = self.encode(format_for_path(path))  # checked before the file is opened
        with open(path, "wb") as f:
            f.write(data)


def check_format(format: object) -> str:
    """'png' or 'webp' (any case); ValueError naming the field otherwise."""
    fmt = format.lower() if isinstance(format, str) else format
    if fmt not in ("png", "webp"):
        raise ValueError(f"format: got {format!r}, expected 'png' or 'webp'")
    return fmt


def format_for_path(path: str | os.PathLike) -> str:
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

    def __init__(self, width: int, height: int, background: Any = None, linear: bool = False) -> None:
        self.linear = bool(linear)
        self.data = np.zeros((height, width, 4), np.float32)
        if background is not None:
            r, g, b, a = self._space(parse_color(background, "background"))
            self.data[:] = (r * a, g * a, b * a, a)

    def _space(self, rgba: Sequence[float]) -> tuple[float, float, float, float]:
        r, g, b, a = rgba
        if self.linear:
            r, g, b = srgb_to_linear(r), srgb_to_linear(g), srgb_to_linear(b)
        return r, g, b, a

    def draw_coverage(self, cov: np.ndarray, color: Any, top: int = 0, left: int = 0) -> None:
        """Composite ``color`` with per-pixel ``cov`` (float32 in 0..1), source-over, at (top, left)."""
        r, g, b, a = self._space(parse_color(color))
        over_coverage(
            self.data, np.ascontiguousarray(cov, np.float32), int(top), int(left), np.array([r * a, g * a, b * a, a])
        )

    def to_image(self) -> Image:
        out = np.empty(self.data.shape, np.uint8)
        to_straight_rgba8(self.data, self.linear, out)
        return Image(out)


# -- drawing into existing images -----------------------------------------------------------------------

_TARGET_MODES = ("RGBA", "RGB", "L")


class Target:
    """An image drawn into in place: a numpy uint8 (H, W, 4) RGBA or (H, W, 3) RGB array (straight alpha), a
    glyphmask Image, or a Pillow image in mode RGBA, RGB or L. Bad targets raise ValueError naming ``field``.

    ``region(x0, y0, x1, y1)`` gives the uint8 array a kernel composites into and the offset of the box in
    it: for arrays the array itself (no copy); for Pillow images a copy of the box only (L as RGB), written
    back by ``commit``. Work is bounded by the box, never the whole image.

    >>> t = Target(np.zeros((4, 5, 3), np.uint8))
    >>> t.width, t.height, t.channels
    (5, 4, 3)
    """

    def __init__(self, target: Any, field: str = "target") -> None:
        self.field = field
        self.pil = None
        self.array: np.ndarray | None  # None for a Pillow target (drawn through region/commit)
        if isinstance(target, Image):
            target = target.array
        if isinstance(target, np.ndarray):
            if target.dtype != np.uint8 or target.ndim != 3 or target.shape[2] not in (3, 4):
                raise ValueError(
                    f"{field}: got a {target.dtype} array of shape {target.shape}, expected a uint8 "
                    "(height, width, 4) RGBA or (height, width, 3) RGB array"
                )
            if not target.flags.writeable:
                raise ValueError(
                    f"{field}: got a read-only array, expected a writeable one (it is drawn into in place; pass a copy)"
                )
            self.array = target
            self.height, self.width, self.channels = target.shape
            return
        mode = getattr(target, "mode", None)
        if mode is None or not hasattr(target, "paste") or not hasattr(target, "crop"):
            raise ValueError(
                f"{field}: got {type(target).__name__}, expected a numpy uint8 RGBA/RGB array, a "
                "glyphmask Image or a Pillow image"
            )
        if mode not in _TARGET_MODES:
            raise ValueError(
                f"{field}: got a Pillow image in mode {mode!r}, expected one of {', '.join(_TARGET_MODES)}"
            )
        if getattr(target, "readonly", 0):
            target.load()
        self.pil = target
        self.array = None
        self.width, self.height = target.size
        self.channels = {"RGBA": 4, "RGB": 3, "L": 3}[mode]

    def clip(self, x0: int, y0: int, x1: int, y1: int) -> tuple[int, int, int, int] | None:
        """The box [x0, x1) x [y0, y1) clipped to the image, or None when nothing of it is inside."""
        x0, y0, x1, y1 = max(x0, 0), max(y0, 0), min(x1, self.width), min(y1, self.height)
        return (x0, y0, x1, y1) if x0 < x1 and y0 < y1 else None

    def region(self, box: tuple[int, int, int, int]) -> tuple[np.ndarray, int, int]:
        """(array, top, left): where box (a clip() result) is drawn, and its offset in that array."""
        x0, y0, x1, y1 = box
        if self.pil is None:
            return cast(np.ndarray, self.array), y0, x0  # an array target
        crop = self.pil.crop(box)
        if crop.mode == "L":
            crop = crop.convert("RGB")
        return np.array(crop), 0, 0

    def commit(self, box: tuple[int, int, int, int], array: np.ndarray) -> None:
        """Write a Pillow target's drawn box back (arrays were drawn in place)."""
        if self.pil is None:
            return
        from PIL import Image as PILImage

        im = PILImage.fromarray(array, "RGBA" if array.shape[2] == 4 else "RGB")
        self.pil.paste(im.convert(self.pil.mode) if self.pil.mode == "L" else im, box[:2])


def composite_layer(target: _T, layer: np.ndarray, top: int = 0, left: int = 0, *, linear: bool = False) -> _T:
    """Source-over of a premultiplied RGBA ``layer`` (h, w, 4), float in 0..1 or uint8, onto ``target`` (a
    Target's kinds: numpy RGBA/RGB, Image, Pillow RGBA/RGB/L) with its top-left at pixel (top, left), in
    place; clipped to the target. ``layer`` is in the blending space: sRGB values, or linear light when
    ``linear`` (the target's pixels are decoded, the result encoded back). Returns the target.

    This is how extra layers (a stroke under the fill, colour glyphs) reach an image: kernels.composite's
    over_layer, the one blend that writes uint8 pixels.

    >>> img = Image(np.zeros((1, 2, 4), np.uint8))
    >>> _ = composite_layer(img, np.array([[[0.5, 0.0, 0.0, 0.5]]], np.float32), 0, 1)
    >>> img.array[0].tolist()
    [[0, 0, 0, 0], [255, 0, 0, 128]]
    """
    t = Target(target)
    layer = np.asarray(layer)
    if layer.ndim != 3 or layer.shape[2] != 4 or layer.dtype not in (np.float32, np.float64, np.uint8):
        raise ValueError(
            f"layer: got a {layer.dtype} array of shape {layer.shape}, expected (height, width, 4) "
            "premultiplied RGBA, float32/float64 in 0..1 or uint8"
        )
    top, left = int(top), int(left)
    box = t.clip(left, top, left + layer.shape[1], top + layer.shape[0])
    if box is not None:
        arr, oy, ox = t.region(box)
        part = layer[box[1] - top : box[3] - top, box[0] - left : box[2] - left]
        over_layer(
            arr,
            np.ascontiguousarray(part),
            oy,
            ox,
            bool(linear),
            decode_table(linear),
            1.0 / 255.0 if part.dtype == np.uint8 else 1.0,
        )
        t.commit(box, arr)
    return target
