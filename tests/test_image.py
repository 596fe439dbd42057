"""PNG and WebP encoding (glyphmask/image.py, kernels/png.py): pixels back exactly, never larger than Pillow's."""

from __future__ import annotations

import io

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from PIL import Image as PILImage

import naive
from glyphmask import config, render_text
from glyphmask.image import Image, encode_png
from glyphmask.kernels.png import pack_scanlines, palette_scanlines

__all__: list[str] = []


def decoded(png: bytes) -> np.ndarray:
    return np.array(PILImage.open(io.BytesIO(png)).convert("RGBA"))


def pillow_png(a: np.ndarray) -> bytes:
    buf = io.BytesIO()
    PILImage.fromarray(a, "RGBA").save(buf, format="PNG")
    return buf.getvalue()


def png_header(png: bytes) -> tuple[int, int]:
    """(bit depth, colour type) from IHDR."""
    return png[24], png[25]


@st.composite
def images(draw):
    """RGBA arrays with few colours (palette) or many (truecolour), opaque, grey or not."""
    h, w = draw(st.integers(1, 40)), draw(st.integers(1, 40))
    n = draw(st.sampled_from([1, 2, 3, 5, 16, 17, 200, 256, 257, 5000]))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    colours = rng.integers(0, 256, (n, 4), dtype=np.uint8)
    if draw(st.booleans()):
        colours[:, 3] = 255
    if draw(st.booleans()):
        colours[:, 1] = colours[:, 2] = colours[:, 0]
    return colours[rng.integers(0, n, (h, w))]


@settings(max_examples=150, deadline=None)
@given(images())
def test_png_decodes_to_the_same_pixels(a):
    png = encode_png(a)
    assert np.array_equal(decoded(png), a)


@settings(max_examples=60, deadline=None)
@given(images())
def test_palette_kernel_matches_its_twin(a):
    px = np.ascontiguousarray(a).view(np.uint32).reshape(a.shape[:2])
    raw = np.empty((a.shape[0], a.shape[1] + 1), np.uint8)
    palette = np.empty(256, np.uint32)
    n = palette_scanlines(px, raw, palette)
    want = naive.palette_scanlines(px)
    if want is None:
        assert n == -1
        return
    values, raw_want = want
    assert n == len(values) and np.array_equal(palette[:n], values) and np.array_equal(raw, raw_want)
    for bits in (1, 2, 4):
        if n <= 1 << bits:
            out = np.empty((a.shape[0], 1 + (a.shape[1] * bits + 7) // 8), np.uint8)
            pack_scanlines(raw, bits, out)
            assert np.array_equal(out, naive.pack_scanlines(raw, bits))


TEXTS = ["a", "Hi", "ii", "MMM", "Wg", "The quick brown fox jumps over the lazy dog", "Hamburgefonstiv 0123456789"]
STYLES = [
    {},
    {"background": "#fff"},
    {"color": "#369", "background": "#fea"},
    {"samples": 64},
    {"color": "#f008", "background": "#00f4"},
]


@pytest.mark.parametrize("style", STYLES, ids=lambda s: ",".join(f"{k}={v}" for k, v in s.items()) or "default")
def test_text_png_is_a_palette_never_larger_than_pillows(style):
    for text in TEXTS:
        for size in (4, 8, 12, 16, 24, 48, 96):
            a = render_text(text, size=size, **style).array
            png = encode_png(a)
            assert np.array_equal(decoded(png), a), (text, size)
            assert len(png) <= len(pillow_png(a)), (text, size, len(png), len(pillow_png(a)))
            if a.shape[0] * a.shape[1] > config.PNG_SMALL_PIXELS:
                assert png_header(png)[1] == 3, (text, size)  # palette


def test_truecolour_uses_the_fewest_channels():
    rng = np.random.default_rng(1)
    grey = np.repeat(rng.integers(0, 256, (60, 60, 1), dtype=np.uint8), 4, axis=2)
    grey[..., 3] = 255
    # (An opaque grey image has at most 256 colours: a palette.)
    cases = {
        (8, 4): grey.copy(),
        (8, 2): rng.integers(0, 256, (60, 60, 4), dtype=np.uint8),
        (8, 6): rng.integers(0, 256, (60, 60, 4), dtype=np.uint8),
    }
    cases[(8, 4)][..., 3] = rng.integers(0, 256, (60, 60))
    cases[(8, 2)][..., 3] = 255
    for (depth, kind), a in cases.items():
        png = encode_png(a)
        assert png_header(png) == (depth, kind) and np.array_equal(decoded(png), a)
        assert len(png) <= len(pillow_png(a))


def test_palette_bit_depths():
    for n, bits in ((1, 1), (2, 1), (3, 2), (4, 2), (5, 4), (16, 4), (17, 8), (256, 8)):
        a = np.zeros((64, 64, 4), np.uint8)
        a[..., 0] = (np.arange(64 * 64) % n).reshape(64, 64)
        a[..., 3] = 255
        png = encode_png(a)
        assert png_header(png) == (bits, 3), n
        assert np.array_equal(decoded(png), a)


def test_webp_and_pillow_options_stay_available():
    img = render_text("Hi", size=20)
    webp = img.encode("webp")
    assert webp[:4] == b"RIFF" and np.array_equal(decoded(webp), img.array)
    assert decoded(img.encode("png", compress_level=9)).shape == img.array.shape
    with pytest.raises(ValueError, match="format: got 'gif'"):
        img.encode("gif")
    assert isinstance(Image(img.array).to_png(), bytes)
