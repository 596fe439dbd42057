"""Drawing into existing images: draw_text, draw_scene, composite_layer, anchors (Pillow's meaning), Image.origin."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image as PILImage
from PIL import ImageDraw, ImageFont

from glyphmask import GlyphCache, composite_layer, draw_scene, draw_text, font_dir, render_scene, render_text
from glyphmask.color import parse_color
from glyphmask.layout import layout_text
from glyphmask.text import ANCHOR_X, ANCHOR_Y, anchor_point, text_coverage
from naive import over_color, over_premultiplied, over_straight8

ANCHORS = [h + v for h in ANCHOR_X for v in ANCHOR_Y]
TEXT = "Wavy, jumpy AVA"


def photo(shape, seed=0, opaque=True):
    """A noisy target image (every pixel different), opaque or with random alpha."""
    a = np.random.default_rng(seed).integers(0, 256, shape, dtype=np.uint8)
    if shape[2] == 4 and opaque:
        a[..., 3] = 255
    return a


# -- draw_text equals render_text's coverage composited over the target ----------------------------------


@pytest.mark.parametrize("channels,opaque", [(4, True), (4, False), (3, True)])
@pytest.mark.parametrize(
    "kw", [dict(), dict(color=(200, 30, 60, 0.6)), dict(gamma=1.8), dict(linear=True), dict(samples=64, color="#2a5")]
)
@pytest.mark.parametrize("anchor", ["la", "mm", "rd"])
def test_draw_text_is_the_coverage_composited_bit_for_bit(channels, opaque, kw, anchor):
    """draw_text's pixels equal the naive source-over (tests/naive.py) of text_coverage with the same
    placement, bit for bit: an image whose anchor point sits at img.origin, drawn again at that point."""
    target = photo((40, 150, channels), seed=channels + opaque, opaque=opaque)
    size, samples = 17.0, kw.get("samples", 16)
    ref = render_text(TEXT, size=size, width=150, height=40, anchor=anchor, samples=samples)
    cov = text_coverage(TEXT, size=size, width=150, height=40, anchor=anchor, samples=samples)
    fg = parse_color(kw.get("color", "#000000"))
    expected = over_color(target, cov, fg, kw.get("gamma", 1.0), kw.get("linear", False))
    got = draw_text(target.copy(), ref.origin, TEXT, size=size, anchor=anchor, **kw)
    np.testing.assert_array_equal(got, expected)


@pytest.mark.parametrize("channels", [3, 4])
@pytest.mark.parametrize("at,anchor", [((10, 12), "ls"), ((40, 3), "mm"), ((120, 30), "rd"), ((-8, -5), "la")])
def test_draw_text_equals_render_text_pasted_within_one_level(channels, at, anchor):
    """Against what a user would do: render_text (cropped to the ink, transparent) pasted at xy - img.origin
    and composited over the target from its uint8 pixels. render_text rounds alpha to 1/255 (an error of at
    most 0.5/255) and keeps the colour exact (one colour over nothing), so on an opaque target the composite
    is off by at most 0.5/255 * |fg - d| <= 0.5 level before the final rounding: at most one level after it,
    and only where the rounding of alpha mattered."""
    target = photo((40, 150, channels), seed=5)
    img = render_text(TEXT, size=16, color="#1b3c8e", anchor=anchor, samples=16)
    left, top = at  # the image's top-left; its anchor point is then at `at` + origin (a crop moves by whole px)
    xy = (left + img.origin[0], top + img.origin[1])
    expected = over_straight8(target, img.array, top, left)
    got = draw_text(target.copy(), xy, TEXT, size=16, color="#1b3c8e", anchor=anchor)
    diff = np.abs(got.astype(int) - expected.astype(int))
    assert diff.max() <= 1 and (diff > 0).mean() < 0.05
    assert (got != target).any()


def test_draw_text_defaults_to_pillow_la_and_returns_the_target():
    t = np.zeros((30, 80, 4), np.uint8)
    assert draw_text(t, (5, 3), "Hey") is t
    lay = layout_text("Hey", size=16)
    x0, y0, _, _ = lay.bounds
    # "la": the first line's ascender at y = 3, the left of the advance box at x = 5
    ink = np.argwhere(t[..., 3] > 0)
    assert ink[:, 0].min() >= 3 and ink[:, 1].min() >= 5
    np.testing.assert_array_equal(draw_text(np.zeros_like(t), (5, 3), "Hey", anchor="la"), t)
    assert anchor_point(lay, "la") == (x0, y0)


# -- Pillow targets ---------------------------------------------------------------------------------


@pytest.mark.parametrize("mode", ["RGBA", "RGB", "L"])
def test_pillow_targets_are_drawn_in_place(mode):
    base = photo((36, 120, 4), seed=3, opaque=mode != "RGBA")
    im = PILImage.fromarray(base, "RGBA").convert(mode)
    arr = np.array(im.convert("RGB" if mode == "L" else mode))
    kw = dict(size=15, color="#c03", anchor="mm")
    assert draw_text(im, (60, 18), TEXT, **kw) is im
    draw_text(arr, (60, 18), TEXT, **kw)
    want = np.asarray(PILImage.fromarray(arr).convert("L")) if mode == "L" else arr
    np.testing.assert_array_equal(np.asarray(im), want)


# -- clipping ------------------------------------------------------------------------------------------


@pytest.mark.parametrize("xy", [(-20, 10), (100, 10), (30, -4), (30, 30), (-25, -5), (105, 33), (40, 15)])
def test_clipped_at_every_border_exactly(xy):
    """Drawing into a small image equals drawing into a larger one around it and cropping: clipping changes
    no pixel inside, and what is outside is not drawn (a subpixel position moves by whole pixels)."""
    pad = 40
    small = photo((30, 120, 3), seed=9)
    big = np.zeros((30 + 2 * pad, 120 + 2 * pad, 3), np.uint8)
    big[pad : pad + 30, pad : pad + 120] = small
    draw_text(small, (xy[0] + 0.375, xy[1] + 0.5), TEXT, size=18, anchor="lm")
    draw_text(big, (xy[0] + pad + 0.375, xy[1] + pad + 0.5), TEXT, size=18, anchor="lm")
    np.testing.assert_array_equal(small, big[pad : pad + 30, pad : pad + 120])


@pytest.mark.parametrize("xy", [(-2000, 10), (5000, 10), (10, -300), (10, 4000)])
def test_text_outside_the_target_costs_nothing(xy):
    cache = GlyphCache()
    t = photo((20, 50, 4), seed=1)
    before = t.copy()
    draw_text(t, xy, "Nothing to see here " * 3, size=30, cache=cache)
    np.testing.assert_array_equal(t, before)
    assert cache.stats().misses == 0  # not one glyph looked up


def test_only_glyphs_reaching_the_target_are_rasterized():
    cache = GlyphCache()
    t = np.zeros((20, 40, 4), np.uint8)
    draw_text(t, (2, 2), "ab" + "xyz" * 100, size=14, cache=cache)  # the target holds the first few glyphs
    assert 0 < cache.stats().misses <= 6


# -- bad targets and arguments ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    "target,match",
    [
        (np.zeros((4, 4, 4), np.float32), r"target: got a float32 array of shape \(4, 4, 4\), expected a uint8"),
        (np.zeros((4, 4), np.uint8), r"target: .*shape \(4, 4\)"),
        (np.zeros((4, 4, 2), np.uint8), r"target: .*shape \(4, 4, 2\)"),
        ("image.png", r"target: got str, expected a numpy uint8 RGBA/RGB array"),
        ([[0, 0, 0]], r"target: got list"),
        (PILImage.new("P", (4, 4)), r"target: got a Pillow image in mode 'P', expected one of RGBA, RGB, L"),
        (PILImage.new("LA", (4, 4)), r"target: got a Pillow image in mode 'LA'"),
    ],
)
def test_bad_targets_name_the_field(target, match):
    with pytest.raises(ValueError, match=match):
        draw_text(target, (0, 0), "x")


def test_read_only_target_is_refused_and_untouched():
    t = np.zeros((10, 10, 4), np.uint8)
    t.setflags(write=False)
    with pytest.raises(ValueError, match="target: got a read-only array"):
        draw_text(t, (0, 8), "x")
    assert not t.any()


@pytest.mark.parametrize(
    "kw,match",
    [
        (dict(xy=(1,)), r"xy: got \(1,\), expected \(x, y\)"),
        (dict(xy=(float("nan"), 1)), r"xy: .*finite"),
        (dict(xy=None), "xy: got None"),
        (dict(anchor="ms2"), "anchor: got 'ms2', expected None or two letters as Pillow's anchors"),
        (dict(anchor="sa"), "anchor: got 'sa'"),
        (dict(anchor="lx"), "anchor: got 'lx'"),
        (dict(anchor=3), "anchor: got 3"),
        (dict(gamma=0), "gamma: got 0"),
        (dict(color="nope"), "color"),
        (dict(samples=8), "samples"),
    ],
)
def test_bad_arguments_name_the_field(kw, match):
    args = dict(xy=(1, 8))
    args.update(kw)
    with pytest.raises(ValueError, match=match):
        draw_text(np.zeros((10, 10, 4), np.uint8), args.pop("xy"), "x", **args)


def test_render_text_refuses_a_bad_anchor():
    with pytest.raises(ValueError, match="anchor: got 'xx'"):
        render_text("x", anchor="xx")


# -- anchors: Pillow's meaning ----------------------------------------------------------------------------


def pillow_anchor(font, text, anchor):
    """Where Pillow puts the anchor point, relative to the pen origin of the first baseline ("ls"): the shift
    of getbbox between the two anchors (its own placement, integers)."""
    a, b = font.getbbox(text, anchor="ls"), font.getbbox(text, anchor=anchor)
    return a[0] - b[0], a[1] - b[1]


def tolerance(anchor: str, n: int) -> tuple[float, float]:
    """How far Pillow's anchor point may be from the exact one (derived, px).

    x: l is 0 in both. m and r: Pillow rounds the advance sum (HarfBuzz positions in 26.6, each within
    1/128 px) to a whole pixel: 0.5 + n / 128. y: s is 0 in both. a and d: FreeType's size metrics ceil the
    ascender and floor the descender to whole pixels (< 1 px, plus its 16.16 scale, far under 1/64). m:
    Pillow's (ceil ascender + floor descender) / 2, rounded: < 0.5 + 0.5. t and b: the ink box of hinted
    outlines (TrueType hinting snaps an edge at most 0.5 px) rounded to a pixel (0.5): 1.
    """
    tx = 0.0 if anchor[0] == "l" else 0.5 + n / 128
    ty = 0.0 if anchor[1] == "s" else 1.0 + 1 / 64
    return tx, ty


@pytest.mark.parametrize("size", [16, 23.0, 40])
@pytest.mark.parametrize("text", ["Hygx", "Wavy, jumpy AVA", "1.5"])
def test_anchor_points_agree_with_pillow(size, text):
    font = ImageFont.truetype(str(font_dir() / "DejaVuSans.ttf"), size)
    lay = layout_text(text, size=size)
    s = anchor_point(lay, "ls")
    for anchor in ANCHORS:
        x, y = anchor_point(lay, anchor)
        px, py = pillow_anchor(font, text, anchor)
        tx, ty = tolerance(anchor, len(text))
        assert abs((x - s[0]) - px) <= tx + 1e-9 and abs((y - s[1]) - py) <= ty + 1e-9, (anchor, (x, y), (px, py))


def test_multiline_anchors_agree_with_pillow():
    """Pillow's multiline text: horizontal anchors refer to the widest line, a and s to the first line (its
    t and b are refused for multiline text; glyphmask takes the whole ink box)."""
    text = "Wide first line\nnarrow"
    font = ImageFont.truetype(str(font_dir() / "DejaVuSans.ttf"), 20)
    draw = ImageDraw.Draw(PILImage.new("L", (10, 10)))
    lay = layout_text(text, size=20)
    s = anchor_point(lay, "ls")
    ref = draw.multiline_textbbox((0, 0), text, font=font, anchor="ls")
    for anchor in ("la", "ma", "ra", "ls", "ms", "rs"):
        b = draw.multiline_textbbox((0, 0), text, font=font, anchor=anchor)
        x, y = anchor_point(lay, anchor)
        tx, ty = tolerance(anchor, len("Wide first line"))
        assert abs((x - s[0]) - (ref[0] - b[0])) <= tx and abs((y - s[1]) - (ref[1] - b[1])) <= ty, anchor


@pytest.mark.parametrize("anchor", ["la", "mm", "rs", "md", "lt", "rb"])
def test_drawn_ink_lands_where_pillow_draws_it(anchor):
    """The ink drawn with an anchor at a point sits where Pillow's ImageDraw.text puts it: the ink boxes agree
    within the anchor tolerance plus a pixel for the two rasterizers' edges (Pillow hints, glyphmask does not)."""
    font = ImageFont.truetype(str(font_dir() / "DejaVuSans.ttf"), 24)
    pil = PILImage.new("L", (240, 80), 0)
    ImageDraw.Draw(pil).text((120, 40), TEXT, fill=255, font=font, anchor=anchor)
    ours = np.zeros((80, 240, 3), np.uint8)
    draw_text(ours, (120, 40), TEXT, size=24, color="#fff", anchor=anchor)

    def box(a):
        r, c = np.nonzero(a > 127)
        return np.array([c.min(), r.min(), c.max(), r.max()])

    tx, ty = tolerance(anchor, len(TEXT))
    d = np.abs(box(np.asarray(pil)) - box(ours[..., 0]))
    assert d[[0, 2]].max() <= tx + 1 and d[[1, 3]].max() <= ty + 1, (anchor, d)


def test_no_ink_anchors_at_the_baseline():
    lay = layout_text("   ", size=16)
    assert anchor_point(lay, "lt")[1] == anchor_point(lay, "ls")[1] == anchor_point(lay, "lb")[1]


# -- render_text: anchors and where the image sits (Image.origin) -------------------------------------------


def test_render_text_origin_is_the_anchor_point_in_the_image():
    img = render_text("Hello", size=20)  # no anchor: the pen origin of the first baseline
    lay = layout_text("Hello", size=20)
    x0, y0 = np.floor(lay.ink_bounds[0]), np.floor(lay.ink_bounds[1])
    assert img.origin == (lay.origin[0] - x0, lay.origin[1] - y0)
    fixed = render_text("Hello", size=20, width=100, height=40, origin=(10.5, 30))
    assert fixed.origin == (10.5, 30.0)
    for anchor in ANCHORS:
        a = render_text("Hello", size=20, width=100, height=40, origin=(50, 20), anchor=anchor)
        assert a.origin == pytest.approx((50.0, 20.0), abs=1e-9)
        crop = render_text("Hello", size=20, anchor=anchor)
        ax, ay = anchor_point(lay, anchor)
        assert crop.origin == pytest.approx((ax - x0, ay - y0), abs=1e-9)


def test_render_text_without_anchor_keeps_its_placement():
    """anchor=None is the old meaning of origin (the first baseline's pen), and "ls" the same place."""
    kw = dict(size=18, width=120, height=30, origin=(3.25, 21.5), background="#fff")
    np.testing.assert_array_equal(render_text(TEXT, **kw).array, render_text(TEXT, anchor="ls", **kw).array)


def test_render_text_anchor_moves_the_text_to_origin():
    kw = dict(size=18, width=200, height=60, background="#fff")
    mm = render_text("Centre", origin=(100, 30), anchor="mm", **kw).array
    r, c = np.nonzero(mm[..., 0] < 128)
    assert abs((c.min() + c.max()) / 2 - 100) <= 1.5 and abs((r.min() + r.max()) / 2 - 30) <= 3


# -- composite_layer and draw_scene -------------------------------------------------------------------


@pytest.mark.parametrize("channels", [3, 4])
@pytest.mark.parametrize("dtype", [np.float32, np.uint8])
@pytest.mark.parametrize("linear", [False, True])
def test_composite_layer_is_premultiplied_source_over(channels, dtype, linear):
    rng = np.random.default_rng(7)
    target = photo((12, 15, channels), seed=2, opaque=False)
    a = rng.random((5, 6, 1))
    a[0, 0] = 0.0
    layer = np.concatenate([rng.random((5, 6, 3)) * a, a], axis=2)
    if dtype == np.uint8:
        layer = np.round(layer * 255).astype(np.uint8)
    src = np.zeros((12, 15, 4))
    src[4:9, 10:15] = layer[:, :5] / (255.0 if dtype == np.uint8 else 1.0)  # clipped at the right edge
    got = composite_layer(target.copy(), layer.astype(dtype), 4, 10, linear=linear)
    np.testing.assert_array_equal(
        got,
        over_premultiplied(
            target, src.astype(np.float64) if dtype == np.uint8 else src.astype(np.float32).astype(np.float64), linear
        ),
    )


def test_composite_layer_refuses_bad_layers():
    with pytest.raises(ValueError, match=r"layer: got a int32 array of shape \(2, 2, 4\)"):
        composite_layer(np.zeros((2, 2, 4), np.uint8), np.zeros((2, 2, 4), np.int32))
    with pytest.raises(ValueError, match="target"):
        composite_layer(np.zeros((2, 2), np.uint8), np.zeros((2, 2, 4), np.float32))


SCENE = {
    "width": 40,
    "height": 30,
    "items": [
        {"type": "triangle", "points": [[2, 2], [38, 5], [10, 28]], "color": [200, 40, 20, 0.7]},
        {"type": "line", "from": [0, 15], "to": [40, 12], "width": 3, "cap": "round", "color": "#123"},
        {"type": "text", "text": "Hi", "at": [20, 25], "size": 14, "color": "#fff"},
    ],
}


@pytest.mark.parametrize("xy", [(0, 0), (25, 7), (-10, -6), (70, 40), (80, -40)])
def test_draw_scene_equals_render_scene_composited_within_one_level(xy):
    """draw_scene composites the premultiplied float canvas; render_scene rounds colour and alpha to 1/255
    (0.5/255 each), so compositing its uint8 output is off by at most (0.5 a + 0.5 |c - d|)/255 < 1 level on
    an opaque target before the final rounding: at most one level after it."""
    target = photo((50, 80, 3), seed=4)
    expected = over_straight8(target, render_scene(SCENE).array, xy[1], xy[0])
    got = draw_scene(target.copy(), SCENE, xy)
    diff = np.abs(got.astype(int) - expected.astype(int))
    assert diff.max() <= 1
    if xy == (80, -40):
        np.testing.assert_array_equal(got, target)  # entirely outside


def test_draw_scene_into_pillow_and_bad_xy():
    im = PILImage.new("RGB", (50, 40), "white")
    draw_scene(im, SCENE, (5, 5))
    arr = np.full((40, 50, 3), 255, np.uint8)
    draw_scene(arr, SCENE, (5, 5))
    np.testing.assert_array_equal(np.asarray(im), arr)
    with pytest.raises(ValueError, match=r"xy: expected \(x, y\) integer pixels, got"):
        draw_scene(arr, SCENE, (0.5, 1))
    assert render_scene(SCENE).origin == (0.0, 0.0)


def test_colour_glyphs_are_drawn_in_their_colours():
    """Colour glyphs (the bundled COLR v1 emoji font as fallback) composite over the target as render_text
    composites them over its own image: pasting render_text's output agrees within two levels (both round
    the monochrome layer, then the colour raster, to uint8)."""
    from glyphmask import emoji_font

    kw = dict(size=24, fallback=[emoji_font()], anchor="la")
    target = np.full((40, 120, 3), 255, np.uint8)
    img = render_text("A🍎", **kw)
    draw_text(target, (10 + img.origin[0], 5 + img.origin[1]), "A🍎", **kw)
    expected = over_straight8(np.full((40, 120, 3), 255, np.uint8), img.array, 5, 10)
    assert np.abs(target.astype(int) - expected.astype(int)).max() <= 2
    rgb = target.astype(int)
    assert (np.abs(rgb[..., 0] - rgb[..., 1]) > 60).any()  # a red apple, not a grey outline
