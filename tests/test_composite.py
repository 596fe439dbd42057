"""kernels/composite.py: the shading table and the canvas against exact source-over, rounding and alpha edges.

Exact: sRGB blends computed in rationals (every input is k / 255 or k / N), so the expected byte is known
without rounding error, rounded half up; where the exact value sits on a half (x.5) the kernel's float64 value
may fall on either side of it, so both neighbours are accepted there (and only there). Linear blends
go through the sRGB curve (no rational form): there the twin is tests/naive.py's float64 shade and a byte
may differ only where the twin's value is within 1e-9 of a half.
"""

import math
from fractions import Fraction as F

import numpy as np
import pytest

from glyphmask.image import Canvas, srgb_to_linear
from glyphmask.kernels.composite import over_coverage, shade_lut, to_straight_rgba8
from naive import shade

HALF = F(1, 2)


def premul(c) -> np.ndarray:
    """A straight colour (r, g, b, a) as over_coverage takes it: premultiplied, float64."""
    r, g, b, a = map(float, c)
    return np.array([r * a, g * a, b * a, a])


def byte(v: F) -> int:
    """The channel byte of an exact value in 0..1: half up."""
    return math.floor(min(max(v, F(0)), F(1)) * 255 + HALF)


def bytes_allowed(v: F) -> set[int]:
    """byte(v), and the byte below it too where v x 255 is exactly a half."""
    b = byte(v)
    return {b, b - 1} if min(max(v, F(0)), F(1)) * 255 + HALF == b else {b}


def exact_over(fg, bg, c):
    """Allowed straight RGBA bytes (a set per channel) of fg (straight, exact) at coverage c over bg (straight,
    exact), source-over."""
    sa = fg[3] * c
    k = bg[3] * (1 - sa)
    a = sa + k
    if a == 0:
        return [{0}] * 4
    return [bytes_allowed((fg[ch] * sa + bg[ch] * k) / a) for ch in range(3)] + [bytes_allowed(a)]


def colours(rng, n):
    """Random straight colours on the 1/255 grid, with opaque, transparent and 0/255 channels among them."""
    out = [(0, 0, 0, 255), (255, 255, 255, 255), (255, 0, 128, 0), (10, 200, 30, 1), (0, 0, 0, 0)]
    out += [tuple(int(v) for v in rng.integers(0, 256, 4)) for _ in range(n)]
    return [tuple(F(v, 255) for v in c) for c in out]


@pytest.mark.parametrize("levels", [16, 64])
def test_shade_lut_is_exact_source_over_in_srgb(levels):
    rng = np.random.default_rng(levels)
    cs = colours(rng, 12)
    for fg in cs:
        for bg in cs[::2]:
            lut = shade_lut(np.array(fg, np.float64), np.array(bg, np.float64), 1.0, False, levels)
            assert lut.shape == (levels + 1, 4) and lut.dtype == np.uint8
            for k in range(levels + 1):
                want = exact_over(fg, bg, F(k, levels))
                got = lut[k].tolist()
                assert all(g in w for g, w in zip(got, want)), (fg, bg, k, got, want)


@pytest.mark.parametrize("levels", [16, 64])
@pytest.mark.parametrize("gamma", [1.0, 1.8, 0.6])
def test_shade_lut_in_linear_light_and_with_gamma(levels, gamma):
    """linear: colours given in linear light (as render_text passes them), blended there, sRGB-encoded."""
    rng = np.random.default_rng(int(levels * gamma))
    for _ in range(12):
        fg, bg = [tuple(int(v) / 255 for v in rng.integers(0, 256, 4)) for _ in range(2)]
        for linear in (False, True):
            f, b = (fg, bg) if not linear else [(*map(srgb_to_linear, c[:3]), c[3]) for c in (fg, bg)]
            lut = shade_lut(np.array(f), np.array(b), 1.0 / gamma, linear, levels).astype(int)
            cov = np.arange(levels + 1) / levels
            twin = shade(cov, fg, bg, gamma, linear).astype(int)
            bad = lut != twin
            if bad.any():  # only at a half, where float64 rounding may go either way
                assert np.abs(lut - twin).max() == 1, (fg, bg, linear)
                near = _near_half(cov, fg, bg, gamma, linear)
                assert near[bad].all(), (fg, bg, linear, np.argwhere(bad))


def _near_half(cov, fg, bg, gamma, linear):
    """Where the twin's unrounded channel value x 255 is within 1e-9 of a half: (levels + 1, 4) bool."""

    def lin(v):
        return v / 12.92 if v <= 0.04045 else ((v + 0.055) / 1.055) ** 2.4

    f, b = list(fg), list(bg)
    if linear:
        f[:3], b[:3] = [lin(v) for v in f[:3]], [lin(v) for v in b[:3]]
    c = np.where(cov > 0, cov ** (1.0 / gamma), 0.0)
    sa = f[3] * c
    k = b[3] * (1 - sa)
    a = sa + k
    vals = []
    for ch in range(3):
        v = np.clip((f[ch] * sa + b[ch] * k) / np.where(a > 0, a, 1), 0, 1)
        if linear:
            v = np.where(v <= 0.0031308, 12.92 * v, 1.055 * v ** (1 / 2.4) - 0.055)
        vals.append(v)
    vals.append(np.minimum(a, 1.0))
    x = np.stack(vals, axis=1) * 255
    return np.abs(x - np.floor(x) - 0.5) < 1e-9


def test_shade_lut_alpha_edges():
    """No colour at zero coverage (the background, exactly); a transparent colour leaves the background; over a
    transparent background the colour keeps its channels (straight alpha) and only alpha grows; nothing over
    nothing is (0, 0, 0, 0)."""
    fg, bg, clear = (
        (F(200, 255), F(30, 255), F(60, 255), F(153, 255)),
        (F(5, 255), F(250, 255), F(9, 255), 1),
        (F(0), F(0), F(0), F(0)),
    )
    arr = [np.array(c, np.float64) for c in (fg, bg, clear)]
    lut = shade_lut(arr[0], arr[1], 1.0, False, 16)
    assert lut[0].tolist() == [5, 250, 9, 255]
    lut = shade_lut(np.array((1.0, 0.0, 0.0, 0.0)), arr[1], 1.0, False, 16)
    assert (lut == [5, 250, 9, 255]).all()
    lut = shade_lut(arr[0], arr[2], 1.0, False, 64)
    assert lut[0].tolist() == [0, 0, 0, 0]
    assert (lut[1:, :3] == [200, 30, 60]).all()
    assert lut[1:, 3].tolist() == [byte(F(153, 255) * F(k, 64)) for k in range(1, 65)]
    assert (shade_lut(arr[2], arr[2], 1.0, True, 16) == 0).all()


def test_rounding_is_half_up():
    """White over black at half coverage is 127.5 / 255 exactly: 128; a premultiplied 0.5 canvas too."""
    lut = shade_lut(np.array((1.0, 1.0, 1.0, 1.0)), np.array((0.0, 0.0, 0.0, 1.0)), 1.0, False, 16)
    assert lut[8].tolist() == [128, 128, 128, 255]
    out = np.empty((1, 1, 4), np.uint8)
    to_straight_rgba8(np.array([[[0.25, 0.5, 0.0, 0.5]]], np.float32), False, out)
    assert out[0, 0].tolist() == [128, 255, 0, 128]


def test_canvas_source_over_equals_exact_within_float32():
    """Canvas layers (over_coverage in float32, premultiplied) then to_straight_rgba8, against the exact blend of
    each layer in turn: equal to a byte, and equal exactly for coverage 0 (untouched) and opaque full cover."""
    rng = np.random.default_rng(1)
    H, W = 6, 7
    bgc = (F(30, 255), F(60, 255), F(90, 255), F(200, 255))
    layers = [
        (tuple(F(int(v), 255) for v in rng.integers(0, 256, 4)), (rng.integers(0, 17, (H, W)) / 16).astype(np.float32))
        for _ in range(3)
    ]
    canvas = np.zeros((H, W, 4), np.float32)
    canvas[:] = [float(bgc[0] * bgc[3]), float(bgc[1] * bgc[3]), float(bgc[2] * bgc[3]), float(bgc[3])]
    for c, cov in layers:
        over_coverage(canvas, cov, 0, 0, premul(c))
    out = np.empty((H, W, 4), np.uint8)
    to_straight_rgba8(canvas, False, out)
    for i in range(H):
        for j in range(W):
            px = bgc
            for c, cov in layers:
                px = _over_straight(c, F(float(cov[i, j])), px)
            want = [byte(px[ch]) for ch in range(3)] + [byte(px[3])] if px[3] else [0, 0, 0, 0]
            assert np.abs(out[i, j].astype(int) - want).max() <= 1, (i, j)
    untouched = Canvas(3, 1, background="#1e3c5a")
    before = untouched.data.copy()
    untouched.draw_coverage(np.array([[0.0, -0.5, 0.0]], np.float32), "#fff")
    assert np.array_equal(untouched.data, before)
    full = Canvas(2, 1, background="#1e3c5a80")
    full.draw_coverage(np.ones((1, 2), np.float32), (12, 34, 56))
    assert full.to_image().array.tolist() == [[[12, 34, 56, 255]] * 2]


def _over_straight(c, cov, px):
    """Straight colour c at coverage cov over straight px: straight result (exact)."""
    sa = c[3] * cov
    a = sa + px[3] * (1 - sa)
    if a == 0:
        return (F(0),) * 4
    return tuple((c[ch] * sa + px[ch] * px[3] * (1 - sa)) / a for ch in range(3)) + (a,)


@pytest.mark.parametrize("top, left", [(0, 0), (-2, -3), (3, 4), (5, 6), (-9, 0), (0, 20)])
def test_over_coverage_clips_to_the_canvas(top, left):
    """The window lands at (top, left) and only its part on the canvas is composited."""
    rng = np.random.default_rng(abs(top * 31 + left))
    cov = rng.random((4, 5)).astype(np.float32)
    canvas = np.zeros((6, 7, 4), np.float32)
    over_coverage(canvas, cov, top, left, premul((0.2, 0.4, 0.6, 0.5)))
    big = np.zeros((6 + 2 * 9, 7 + 2 * 20, 4), np.float32)  # the same draw on a canvas with room around it
    over_coverage(big, cov, top + 9, left + 20, premul((0.2, 0.4, 0.6, 0.5)))
    np.testing.assert_array_equal(canvas, big[9:15, 20:27])


def test_straight_rgba8_edges_and_linear_encoding():
    """Alpha 0 is (0, 0, 0, 0) whatever the colour; channels clamp to 0..255; the sRGB curve maps 0 and 1 to
    0 and 255, is the linear segment below 0.0031308 and rises monotonically."""
    c = np.array([[[0.7, 0.1, 0.2, 0.0], [2.0, -1.0, 0.5, 1.0], [0.6, 0.6, 0.6, 1.5]]], np.float32)
    out = np.empty((1, 3, 4), np.uint8)
    to_straight_rgba8(c, False, out)
    assert out.tolist() == [[[0, 0, 0, 0], [255, 0, 128, 255], [102, 102, 102, 255]]]
    v = np.linspace(0, 1, 1001, dtype=np.float32)
    ramp = np.stack([v, v, v, np.ones_like(v)], axis=1)[None]
    out = np.empty(ramp.shape, np.uint8)
    to_straight_rgba8(ramp, True, out)
    r = out[0, :, 0].astype(int)
    assert r[0] == 0 and r[-1] == 255 and (np.diff(r) >= 0).all()
    small = v[v <= 0.0031308].astype(np.float64)
    assert (r[: len(small)] == np.floor(12.92 * small * 255 + 0.5)).all()
    x = v[200].astype(np.float64)
    assert r[200] == math.floor((1.055 * x ** (1 / 2.4) - 0.055) * 255 + 0.5)
