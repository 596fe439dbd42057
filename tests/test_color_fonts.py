"""Colour fonts: COLR v0/v1, CBDT and sbix, drawn by render_text, checked against independent renderers."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from glyphmask import render_text
from glyphmask.font import Font
from glyphmask.layout import layout_text

DATA = Path(__file__).parent / "data"


@pytest.fixture(scope="module")
def colr0():
    return Font(DATA / "colr0.ttf")


@pytest.fixture(scope="module")
def colr1():
    return Font(DATA / "colr1.ttf")


@pytest.fixture(scope="module")
def sbix():
    return Font(DATA / "sbix.ttf")


# -- issue 15 defect 7: a COLR font rendered blank without a word -------------------------------


def test_colr_glyph_is_drawn_in_colour(colr0):
    """Glyph "A" is a red square, a half-blue disc and a bar in the text colour (its own outline a triangle)."""
    img = render_text("A", colr0, 40, color="#000000", background="#ffffff").array
    red = (img[..., 0] > 200) & (img[..., 1] < 60) & (img[..., 2] < 60)
    assert red.sum() > 40  # the square's corners, outside the disc
    purple = (img[..., 0] > 80) & (img[..., 2] > 80) & (img[..., 1] < 60)
    assert purple.sum() > 100


def test_undrawable_glyph_is_reported_and_drawn_from_its_outline(colr1, sbix):
    lay = layout_text("vw", colr1, 40)
    reasons = {u.gid: u for u in lay.undrawable}
    assert set(reasons) == {colr1.glyph_id("v"), colr1.glyph_id("w")}
    assert "depth" in reasons[colr1.glyph_id("v")].reason and "too_deep" in reasons[colr1.glyph_id("v")].reason
    assert "cycle" in reasons[colr1.glyph_id("w")].reason
    assert all(u.outline for u in lay.undrawable)
    img = render_text("v", colr1, 40, color="#000000", background="#ffffff").array
    assert (img[..., 0] < 50).sum() > 300  # the square outline, in the text colour
    lay = layout_text("P", sbix, 40)
    assert [(u.gid, u.cluster) for u in lay.undrawable] == [(sbix.glyph_id("P"), 0)]
    assert "'pdf '" in lay.undrawable[0].reason


# -- against an independent renderer: blackrenderer (Skia) ---------------------------------------
#
# Tolerances. Coverage: glyphmask counts 16 samples per pixel, so an edge pixel's alpha is off its exact area
# by up to about one step (1/16 = 16 levels) and on average by a third of one; Skia's anti-aliased clip of
# curved outlines (blackrenderer paints a glyph as a clip path) covers about 2% less of a curved shape than
# its area (measured: the ellipse of "translate_scale" at 40 px, 380 px^2 for 386.9 exact, 387.6 here). So
# over pixels that are partial in either image the mean alpha difference is at most two steps (32 levels),
# and the total ink (the sum of alpha) agrees within 3%. Colour: where both images are opaque, both evaluate
# gradients at pixel centres from the same 8-bit palette entries, so they differ by rounding (1-2 levels)
# except on the pixels an inner edge (one layer's outline over another) crosses, which carry the coverage
# difference above, and the pixels whose centre falls on a repeating gradient's wrap (a jump from the last
# stop's colour to the first's, where float rounding picks either side): the median is at most 2 levels
# and 90% of the opaque pixels are within 10.


def _blackrenderer(font_path, name, size, left, top, w, h, palette, fg, dx=0.0, dy=0.0):
    skia = pytest.importorskip("skia")
    br_font = pytest.importorskip("blackrenderer.font")
    from blackrenderer.backends.skia import SkiaPixelSurface

    bf = br_font.BlackRendererFont(str(font_path))
    surface = SkiaPixelSurface()
    with surface.canvas((left, -(top + h), left + w, -top)) as canvas:  # y up: the raster's box
        canvas.translate(dx, -dy)
        canvas.scale(size / bf.unitsPerEm)
        bf.drawGlyph(name, canvas, palette=bf.getPalette(palette), textColor=fg)
    return surface._image.toarray(
        colorType=skia.ColorType.kRGBA_8888_ColorType, alphaType=skia.AlphaType.kPremul_AlphaType
    ).astype(int)


def _agree(ours: np.ndarray, ref: np.ndarray, what: str) -> None:
    a = ours.astype(int)
    oa, ra = a[..., 3], ref[..., 3]
    assert abs(int(oa.sum()) - int(ra.sum())) <= 0.03 * max(int(ra.sum()), 255 * 4), what
    edge = ((oa > 0) & (oa < 255)) | ((ra > 0) & (ra < 255))
    if edge.any():
        assert np.abs(oa - ra)[edge].mean() <= 32, what
    full = (oa == 255) & (ra == 255)
    if full.any():
        dc = np.abs(a[..., :3] - ref[..., :3]).max(axis=-1)[full]
        assert np.median(dc) <= 2 and np.percentile(dc, 90) <= 10, (what, np.median(dc), np.percentile(dc, 90))


def _colour_gids(font):
    from glyphmask.colorfont import ColorGlyphError, color_glyph, color_table

    out = []
    for g in np.flatnonzero(color_table(font)).tolist():
        try:
            color_glyph(font, g)
        except ColorGlyphError:
            continue
        out.append(g)
    return out


@pytest.mark.parametrize("size, phase", [(40.0, (0.0, 0.0)), (37.5, (0.25, 0.5))])
@pytest.mark.parametrize("name", ["colr0", "colr1"])
def test_colr_glyphs_match_blackrenderer(name, size, phase):
    from glyphmask.colorfont import paint_glyph

    path = DATA / f"{name}.ttf"
    font = Font(path)
    fg = (0.2, 0.4, 0.6, 1.0)
    gids = _colour_gids(font)
    assert len(gids) == (2 if name == "colr0" else 21)
    for g in gids:
        r = paint_glyph(font, g, size, dx=phase[0], dy=phase[1], palette=1, foreground=fg)
        h, w = r.rgba.shape[:2]
        ref = _blackrenderer(path, font.glyph_name(g), size, r.left, r.top, w, h, 1, fg, *phase)
        _agree(r.rgba, ref, f"{name} {font.glyph_name(g)} at {size} px")


def test_noto_color_emoji_matches_blackrenderer(tmp_path):
    from glyphmask.colorfont import paint_glyph
    from glyphmask.font import emoji_font

    font = emoji_font()
    sfnt = tmp_path / "noto.ttf"  # HarfBuzz (blackrenderer's outlines) reads sfnt, not WOFF2
    sfnt.write_bytes(font.sfnt_data)
    for ch in "😀🍎👍🌈🔥":
        g = font.glyph_id(ch)
        r = paint_glyph(font, g, 48.0)
        h, w = r.rgba.shape[:2]
        _agree(r.rgba, _blackrenderer(sfnt, font.glyph_name(g), 48.0, r.left, r.top, w, h, 0, (0, 0, 0, 1)), ch)


# -- against resvg: the same gradients written as SVG ----------------------------------------------


def _svg_gradient(node, s, left, top):
    """An SVG paint server for a colorfont linear/radial node (font units, y up) on the raster grid."""

    def px(p):
        return f"{p[0] * s - left:.6f}", f"{-p[1] * s - top:.6f}"

    stops = "".join(
        f'<stop offset="{o}" stop-color="rgb({c[0] * 255:.3f},{c[1] * 255:.3f},{c[2] * 255:.3f})" '
        f'stop-opacity="{c[3]}"/>'
        for o, c in node[1]
    )
    spread = {"pad": "pad", "repeat": "repeat", "reflect": "reflect"}[node[2]]
    if node[0] == "linear":
        (x1, y1), (x2, y2) = px(node[3]), px(node[4])
        return (
            f'<linearGradient id="g" gradientUnits="userSpaceOnUse" spreadMethod="{spread}" x1="{x1}" '
            f'y1="{y1}" x2="{x2}" y2="{y2}">{stops}</linearGradient>'
        )
    (fx, fy), (cx, cy) = px(node[3]), px(node[5])
    return (
        f'<radialGradient id="g" gradientUnits="userSpaceOnUse" spreadMethod="{spread}" cx="{cx}" cy="{cy}" '
        f'r="{node[6] * s:.6f}" fx="{fx}" fy="{fy}" fr="{node[4] * s:.6f}">{stops}</radialGradient>'
    )


@pytest.mark.parametrize("char", "bcdef")  # linear pad, repeat, reflect (skewed p2), radial pad, radial repeat
def test_gradients_match_resvg(colr1, char):
    """Each gradient glyph's fill against resvg drawing the same gradient over the whole raster: equal within
    2 levels of rounding (both evaluate at pixel centres) plus one level per unit of colour change per pixel
    (tiny-skia's pipeline carries positions in lower precision), on every pixel the square fully covers."""
    resvg_py = pytest.importorskip("resvg_py")
    import io

    from PIL import Image as PILImage

    from glyphmask.colorfont import color_glyph, paint_glyph

    g = colr1.glyph_id(char)
    node = color_glyph(colr1, g, 1).paint[2]  # ("glyph", square, gradient)
    size = 40.0
    r = paint_glyph(colr1, g, size, palette=1)
    h, w = r.rgba.shape[:2]
    svg = (
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}"><defs>'
        f"{_svg_gradient(node, size / colr1.units_per_em, r.left, r.top)}</defs>"
        f'<rect width="{w}" height="{h}" fill="url(#g)"/></svg>'
    )
    ref = np.asarray(PILImage.open(io.BytesIO(bytes(resvg_py.svg_to_bytes(svg_string=svg)))).convert("RGBA"))
    ours = r.rgba.astype(int)
    full = ours[..., 3] == 255
    assert full.sum() > 0.6 * w * h
    diff = np.abs(ours[..., :3] - ref[..., :3].astype(int)).max(axis=-1)
    slope = np.zeros_like(diff)
    slope[:, 1:] = np.maximum(slope[:, 1:], np.abs(np.diff(ref[..., :3].astype(int), axis=1)).max(axis=-1))
    slope[1:, :] = np.maximum(slope[1:, :], np.abs(np.diff(ref[..., :3].astype(int), axis=0)).max(axis=-1))
    assert (diff[full] <= 2 + slope[full]).mean() >= 0.99, np.percentile(diff[full], 99)


def test_gradient_interpolates_premultiplied(colr1):
    """The spec interpolates colour stops premultiplied: between opaque yellow and half-transparent blue the
    midpoint is (0.5, 0.4, 0.25, 0.75) premultiplied, not the straight average (0.375, 0.3, 0.375, 0.75)."""
    from glyphmask.colorfont import paint_glyph

    size = 40.0  # the square spans x 4..36 px; the gradient p0 = 300, p3 = 700 units: 12..28 px
    r = paint_glyph(colr1, colr1.glyph_id("b"), size, palette=0)
    row = r.rgba[16].astype(float) / 255  # an interior row
    col = round(0.75 * 16 + 12 - r.left - 0.5)  # the pixel whose centre is at t = 0.75
    x = r.left + col + 0.5
    t = (x - 12.0) / 16.0
    assert abs(t - 0.75) < 0.04
    u = (t - 0.5) / 0.5  # between stop 0.5 (yellow) and 1 (blue, alpha 0.5)
    want = (1 - u) * np.array([1.0, 0.8, 0.0, 1.0]) + u * np.array([0.0, 0.0, 128 / 255 * 1.0, 128 / 255])
    assert np.abs(row[col] - want).max() <= 1.5 / 255


# -- bitmaps ------------------------------------------------------------------------------------


def test_cbdt_and_sbix_draw_alike(sbix):
    """The same PNG in a CBDT strike and an sbix strike (tools/gen_color_fonts.py) paints the same raster."""
    from glyphmask.colorfont import paint_glyph

    cbdt = Font(DATA / "cbdt.ttf")
    for ch in "😀🍎":
        a = paint_glyph(cbdt, cbdt.glyph_id(ch), 23.0, dx=0.375, dy=0.5)
        b = paint_glyph(sbix, sbix.glyph_id(ch), 23.0, dx=0.375, dy=0.5)
        assert (a.left, a.top) == (b.left, b.top) and np.array_equal(a.rgba, b.rgba)
    d = paint_glyph(sbix, sbix.glyph_id("D"), 23.0)  # 'dupe': the apple's bitmap
    assert np.array_equal(d.rgba, paint_glyph(sbix, sbix.glyph_id("🍎"), 23.0).rgba)


@pytest.mark.parametrize("size", [12.0, 27.25, 80.0, 200.0])
def test_bitmap_scaling_keeps_area_and_position(size):
    """Resampling preserves the image's total alpha (area scales by k^2, k = size / 109 ppem) within 1.5%, and
    the raster covers the bitmap's scaled box at the pen's subpixel position."""
    import io

    from PIL import Image as PILImage

    from glyphmask.colorfont import color_glyph, paint_glyph

    cbdt = Font(DATA / "cbdt.ttf")
    g = cbdt.glyph_id("😀")
    bm = color_glyph(cbdt, g, size=size).bitmap
    src = np.asarray(PILImage.open(io.BytesIO(bm.png)).convert("RGBA"))[..., 3].astype(float).sum()
    k = size / bm.ppem
    r = paint_glyph(cbdt, g, size, dx=0.25)
    assert abs(r.rgba[..., 3].astype(float).sum() - src * k * k) <= 0.015 * src * k * k
    assert r.left == int(np.floor(0.25 + bm.x0 * k)) and r.top == int(np.floor(bm.y0 * k))
    assert r.rgba.shape[1] == int(np.ceil(0.25 + (bm.x0 + bm.width) * k)) - r.left
    assert (r.rgba[..., :3] <= r.rgba[..., 3:]).all()  # premultiplied: Lanczos overshoot clamped


def test_bitmap_only_font_opens_and_draws():
    cbdt = Font(DATA / "cbdt.ttf")  # CBDT/CBLC and no glyf: every outline is empty
    assert cbdt.glyph_bounds(cbdt.glyph_id("😀")) is None
    img = render_text("😀", cbdt, 30, background="#ffffff").array
    assert img.shape[1] >= 30 and ((img[..., 0] > 200) & (img[..., 2] < 100)).sum() > 100  # yellow face
    assert layout_text("😀", cbdt, 30).ink_bounds is not None


# -- palettes, foreground, options ---------------------------------------------------------------


def test_palette_choice(colr0):
    a = render_text("A", colr0, 30, palette=0).array
    b = render_text("A", colr0, 30, palette=1).array
    assert not np.array_equal(a, b)
    assert np.array_equal(render_text("A", colr0, 30, palette=7).array, a)  # a palette the font lacks: 0, as CSS
    with pytest.raises(ValueError, match="palette: got -1"):
        render_text("A", colr0, 30, palette=-1)


def test_foreground_is_the_text_colour(colr1):
    img = render_text("u", colr1, 40, color="#2040a0", background="#ffffff").array  # triangle, text colour x 0.5
    h, w = img.shape[:2]
    px = img[h * 2 // 3, w // 2].astype(int)
    want = np.rint(0.5 * np.array([0x20, 0x40, 0xA0]) + 0.5 * 255).astype(int)
    assert np.abs(px[:3] - want).max() <= 1 and px[3] == 255


def test_linear_blending_and_coverage(colr0):
    from glyphmask import text_coverage

    srgb = render_text("A", colr0, 31, background="#ffffff").array
    lin = render_text("A", colr0, 31, background="#ffffff", linear=True).array
    assert srgb.shape == lin.shape and not np.array_equal(srgb, lin)  # the square's partial edge pixels
    opaque = (srgb[..., 0] == 255) & (srgb[..., 1] == 0)  # the red square's corners
    assert opaque.any() and (lin[opaque][:, :3] == (255, 0, 0)).all()
    cov = text_coverage("A", colr0, 31)
    assert cov.shape == srgb.shape[:2] and cov.mean() > 0.9  # the colour square's alpha; its outline (a triangle) ~0.5


# -- bounds -----------------------------------------------------------------------------------


def test_work_bounds_name_the_glyph(colr1, monkeypatch):
    from glyphmask import config
    from glyphmask.colorfont import ColorGlyphError
    from glyphmask.colorfont import glyphs as colorglyphs
    from glyphmask.font import FontError

    monkeypatch.setattr(config, "COLOR_MAX_PAINTS", 4)
    colorglyphs._GLYPHS.clear()
    with pytest.raises(ColorGlyphError, match=r"colour glyph 'colr_glyph' \(gid \d+\): more than 4 paints") as e:
        colorglyphs.color_glyph(colr1, colr1.glyph_id("s"))
    assert isinstance(e.value, FontError) and isinstance(e.value, ValueError)
    monkeypatch.setattr(config, "COLOR_MAX_PAINTS", 4096)
    monkeypatch.setattr(config, "COLOR_MAX_RASTER_PIXELS", 400)
    colorglyphs._GLYPHS.clear()
    lay = layout_text("a", colr1, 40)  # 33 x 33 px: over 400 pixels, drawn from its outline (a triangle)
    assert len(lay.undrawable) == 1 and "COLOR_MAX_RASTER_PIXELS" in lay.undrawable[0].reason
    img = render_text("a", colr1, 40, color="#000000", background="#ffffff").array
    assert (img[..., 0] < 50).sum() > 200 and ((img[..., 0] > 200) & (img[..., 1] < 50)).sum() == 0
    colorglyphs._GLYPHS.clear()


def test_caches_are_bounded_by_bytes(colr1):
    from glyphmask.colorfont.glyphs import _GLYPHS
    from glyphmask.colorfont.paint import _RASTERS, paint_glyph

    for g in _colour_gids(colr1):
        paint_glyph(colr1, g, 30.0)
    for c in (_GLYPHS, _RASTERS):
        st = c.stats()
        assert st.max_bytes and 0 < st.bytes <= st.max_bytes


# -- composite modes ------------------------------------------------------------------------------


def test_composite_modes():
    from glyphmask.colorfont import COMPOSITE_MODES, composite

    rng = np.random.default_rng(5)
    a = rng.uniform(0, 1, (64, 1))
    s = np.concatenate([rng.uniform(0, 1, (64, 3)) * a, a], axis=1)
    b = rng.uniform(0, 1, (64, 1))
    d = np.concatenate([rng.uniform(0, 1, (64, 3)) * b, b], axis=1)
    for mode in COMPOSITE_MODES:
        out = composite(mode, s, d)
        assert out.shape == s.shape and (out >= -1e-9).all() and (out[:, :3] <= out[:, 3:] + 1e-9).all(), mode
    np.testing.assert_allclose(composite("src_over", s, d), s + d * (1 - s[:, 3:]))
    np.testing.assert_allclose(composite("dest_in", s, d), d * s[:, 3:])
    white = np.ones_like(d)
    np.testing.assert_allclose(composite("multiply", s, white), composite("src_over", s, white))  # B(s, 1) = s
    np.testing.assert_allclose(
        composite("screen", s, np.array([[0, 0, 0, 1.0]])), composite("src_over", s, np.array([[0, 0, 0, 1.0]]))
    )
    grey = np.array([[0.5, 0.5, 0.5, 1.0]])
    np.testing.assert_allclose(composite("luminosity", grey, grey), grey)
    blend_alpha = s[:, 3:] + d[:, 3:] - s[:, 3:] * d[:, 3:]
    for mode in ("multiply", "overlay", "hue", "luminosity", "soft_light", "color_burn"):
        np.testing.assert_allclose(composite(mode, s, d)[:, 3:], blend_alpha)


# -- the service: the emoji font is the first fallback ------------------------------------------


def test_service_draws_emoji_in_colour():
    pytest.importorskip("fastapi")
    import io

    from fastapi.testclient import TestClient
    from PIL import Image as PILImage

    from glyphmask.service.app import create_app
    from glyphmask.service.settings import Settings

    with TestClient(create_app(Settings())) as c:
        r = c.get("/v1/text", params={"text": "ok 🍎", "size": 32, "background": "#ffffff"})
    assert r.status_code == 200
    img = np.asarray(PILImage.open(io.BytesIO(r.content)).convert("RGBA")).astype(int)
    assert ((img[..., 0] > 180) & (img[..., 1] < 90) & (img[..., 2] < 90)).sum() > 50  # the red apple


# -- emoji presentation steers fallback (UTS #51) -----------------------------------------------


def test_emoji_presentation_prefers_the_colour_font():
    """DejaVu Sans maps a monochrome U+1F600 and U+2764; with the emoji font in the chain, U+1F600
    (Emoji_Presentation=Yes) and U+2764 U+FE0F come from it in colour, U+2764 alone and U+2764 U+FE0E
    (text presentation) stay DejaVu's."""
    from glyphmask.font import default_font, emoji_font

    dv, em = default_font(), emoji_font()
    for text, want in (("😀", em), ("❤\ufe0f", em), ("❤", dv), ("❤\ufe0e", dv), ("a😀b", None)):
        lay = layout_text(text, dv, 32, fallback=[em])
        fonts = [lay.fonts[f] for f in lay.glyphs["font"].tolist()]
        if want is None:
            assert fonts == [dv, em, dv]
        else:
            assert fonts[0] is want, text
        assert lay.missing == () and lay.undrawable == ()
    assert [lay.fonts[f] for f in layout_text("😀", dv, 32, fallback=None).glyphs["font"].tolist()] == [dv]  # none


def test_corrupt_colour_tables_draw_outlines_and_say_so(tmp_path):
    """A COLR table fontTools cannot read: the layout and render still work, every glyph of the font is
    listed as undrawable with the reason, and drawn from its outline; the API functions raise FontError."""
    from fontTools.ttLib import TTFont

    from glyphmask.colorfont import color_glyph
    from glyphmask.font import FontError

    tt = TTFont(DATA / "colr0.ttf")
    path = tmp_path / "bad.ttf"
    tt.save(path)
    data = bytearray(path.read_bytes())
    tag = data.find(b"COLR", 12)
    off = int.from_bytes(data[tag + 8 : tag + 12], "big")
    data[off + 2 : off + 14] = b"\xff" * 12  # record counts and offsets far past the table
    path.write_bytes(bytes(data))
    bad = Font(path)
    lay = layout_text("AB", bad, 30)
    assert [u.gid for u in lay.undrawable] == [bad.glyph_id("A"), bad.glyph_id("B")]
    assert all("colour tables unreadable" in u.reason and u.outline for u in lay.undrawable)
    img = render_text("AB", bad, 30, color="#000000", background="#ffffff").array  # the two triangles
    assert (img[..., 0] < 60).sum() > 150 and ((img[..., 0] > 200) & (img[..., 1] < 60)).sum() == 0
    with pytest.raises(FontError):
        color_glyph(bad, bad.glyph_id("A"))


def test_palette_from_the_cli_and_the_service(tmp_path):
    """--palette and the service's palette field pick the CPAL palette (the service serves a folder with the
    COLR v0 test font); a palette out of range is refused naming the field."""
    pytest.importorskip("fastapi")
    import io
    import shutil

    from fastapi.testclient import TestClient
    from PIL import Image as PILImage

    from glyphmask.cli import main as cli_main
    from glyphmask.service.app import create_app
    from glyphmask.service.settings import Settings

    want = {p: render_text("A", Font(DATA / "colr0.ttf"), 30, palette=p).array for p in (0, 1)}
    assert (
        cli_main(
            [
                "text",
                "A",
                "--font",
                str(DATA / "colr0.ttf"),
                "--size",
                "30",
                "--palette",
                "1",
                "-o",
                str(tmp_path / "a.png"),
            ]
        )
        == 0
    )
    assert np.array_equal(np.asarray(PILImage.open(tmp_path / "a.png").convert("RGBA")), want[1])
    fonts = tmp_path / "fonts"
    fonts.mkdir()
    shutil.copy(DATA / "colr0.ttf", fonts / "colr0.ttf")
    with TestClient(create_app(Settings(fonts=str(fonts), default_font="colr0"))) as c:
        for p in (0, 1):
            r = c.get("/v1/text", params={"text": "A", "size": 30, "palette": p})
            assert r.status_code == 200
            assert np.array_equal(np.asarray(PILImage.open(io.BytesIO(r.content)).convert("RGBA")), want[p])
        r = c.get("/v1/text", params={"text": "A", "size": 30, "palette": -1})
        assert r.status_code == 422 and "palette" in r.text


EMOJI_40 = "".join(chr(c) for c in range(0x1F600, 0x1F628))  # 40 distinct COLR v1 faces of Noto Color Emoji


def test_colour_glyphs_of_a_text_are_counted_by_their_paint_work(monkeypatch):
    """A text's colour glyphs cost their paint work where they reach the canvas (colorfont.color_work: paint
    nodes + colour stops x pixels, per phase painted, plus each composite), checked before the first is
    painted: 40 distinct emoji at 200 px on 1200x1200 are refused (ValueError naming the bound, nothing
    painted), 40 letters at the same size are drawn, and so are the emoji on a canvas that clips them."""
    from glyphmask import config, text
    from glyphmask.colorfont import color_work
    from glyphmask.colorfont import paint as colour_paint
    from glyphmask.font import emoji_font
    from glyphmask.options import text_options

    em = emoji_font()

    def work(w, h):
        opts = text_options(font=em, size=200, max_width=1200, width=w, height=h)
        return color_work(text._prepared(EMOJI_40, opts, None, keep=False)[0][0].color, 200.0, 0, w, h)

    heavy, clipped = work(1200, 1200), work(300, 200)
    assert heavy > 4 * clipped > 0  # 36 faces reach the big canvas, one and a bit the small one
    monkeypatch.setattr(config, "COLOR_MAX_TEXT_WORK", heavy - 1)
    painted = []
    monkeypatch.setattr(colour_paint, "paint_description", lambda *a, **k: painted.append(a) or None)
    with pytest.raises(ValueError, match="COLOR_MAX_TEXT_WORK") as e:
        render_text(EMOJI_40, em, 200, max_width=1200, width=1200, height=1200)
    assert str(e.value).startswith("text: got 40 colour glyphs costing about") and painted == []
    monkeypatch.undo()
    monkeypatch.setattr(config, "COLOR_MAX_TEXT_WORK", heavy - 1)
    letters = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmn"
    assert render_text(letters, size=200, max_width=1200, width=1200, height=1200).array[..., 3].any()
    small = render_text(EMOJI_40, em, 200, max_width=1200, width=300, height=200)
    assert small.array[..., 3].any()
