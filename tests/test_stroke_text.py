"""Outline text (stroke_width / stroke_color): the stroking kernel against its twins, the glyph cache's stroke
entries, and the stroke layer through render_text, the CLI, the service and scenes."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from glyphmask import config, render_text, text_coverage
from glyphmask.cache import GlyphCache
from glyphmask.color import parse_color
from glyphmask.flatten import flatten_batch
from glyphmask.font import default_font
from glyphmask.glyphstroke import stroke_grow, stroke_units, sweep_segments
from glyphmask.layout import layout_text
from glyphmask.scene import polygon_masks
from glyphmask.text import glyphs_coverage
from glyphmask.tiler.stroke import stroke_pieces
from naive import masks_from_inside, outline_distance, shade, shade_layers, stroked_samples, unpack_masks, window_counts

FONT = default_font()

#: Every piece is snapped to 2^-VERTEX_SNAP_BITS px before its masks are computed: a quad corner or a disc
#: centre moves by at most half a step in x and y, so each piece lies within SNAP of the exact one (Hausdorff).
#: Radii are multiples of 1/64 px and snap exactly. A sample whose exact distance to the outline differs from
#: the radius by more than SNAP is therefore decided the same way by the kernel and by the twin.
SNAP = 2.0 ** -(config.VERTEX_SNAP_BITS + 1) * math.sqrt(2.0) + 1e-9


def glyph_segments(font, gid, size, place):
    """The flattened outline of one glyph in its mask image (the cache's own packed outline and matrix)."""
    s = size / font.units_per_em
    pk = font.glyph_outlines([gid])
    left, top = place
    return flatten_batch(pk.verbs, pk.verb_off, pk.points, pk.point_off, np.array([[s, 0.0, 0.0, -s, -left, -top]]))[0]


def assert_agree_off_boundary(masks, inside, dist, radius, samples):
    """masks == the twin's samples everywhere except within SNAP of the stroke's boundary; returns that count."""
    got = unpack_masks(masks, samples)
    near = np.abs(dist - radius) <= SNAP
    bad = (got != inside) & ~near
    assert not bad.any(), f"{int(bad.sum())} samples differ off the boundary, first at {np.argwhere(bad)[0]}"
    return int(near.sum())


# -- the stroking kernel ------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "ch,size,width",
    [("o", 16.0, 1.0), ("A", 16.0, 0.5), ("g", 23.0, 2.25), ("@", 12.0, 3.0), ("W", 40.0, 1.0 + 1 / 64)],
)
def test_stroked_glyph_matches_the_distance_twin(ch, size, width):
    gid = FONT.glyph_id(ch)
    cache = GlyphCache(1 << 24)
    units = stroke_units(width)
    e = cache.get_many(FONT, [gid], size, 16, units)[0]
    r = units / 64
    segs = glyph_segments(FONT, gid, size, (e.left, e.top))
    inside, dist = stroked_samples(segs, e.width, e.height, r)
    near = assert_agree_off_boundary(e.masks, inside, dist, r, 16)
    assert near < 0.01 * inside.sum()  # the band left out is thin
    # the zero border the window kernel relies on
    assert not e.masks[0].any() and not e.masks[-1].any() and not e.masks[:, 0].any() and not e.masks[:, -1].any()


def test_stroked_glyph_64_samples():
    gid = FONT.glyph_id("e")
    e = GlyphCache(1 << 24).get_many(FONT, [gid], 14.0, 64, 80)[0]
    assert e.masks.dtype == np.uint64
    segs = glyph_segments(FONT, gid, 14.0, (e.left, e.top))
    inside, dist = stroked_samples(segs, e.width, e.height, 80 / 64, 64)
    assert_agree_off_boundary(e.masks, inside, dist, 80 / 64, 64)


polygons = st.lists(st.tuples(st.floats(1.0, 19.0), st.floats(1.0, 19.0)), min_size=2, max_size=6)


@settings(max_examples=40, deadline=None)
@given(polygons, st.integers(1, 320), st.sampled_from([16, 64]))
def test_sweep_is_the_round_join_stroke(points, units, samples):
    """Twice: bit for bit the union of stroke_pieces(round joins, closed) through the scene's polygon masks,
    and the per-sample distance twin away from the snapped boundary."""
    pts = np.array(points)
    segs = np.column_stack([pts, np.roll(pts, -1, axis=0)])
    r = units / 64
    m = sweep_segments(segs, np.array([0, len(segs)]), np.array([[22, 21]]), r, samples)[0]
    polys, discs = stroke_pieces(pts, 2 * r, cap="round", join="round", closed=True)  # round caps: 2 points
    if len(polys) or len(discs):
        ref = polygon_masks(polys, 22, 21, discs=discs, samples=samples)
        np.testing.assert_array_equal(m, ref)
    d = outline_distance(segs, 22, 21, samples)
    assert_agree_off_boundary(m, d < r, d, r, samples)


def test_stacked_batches_equal_one_shape_at_a_time(monkeypatch):
    gids = [FONT.glyph_id(c) for c in "Sphinx"]
    s = 20.0 / FONT.units_per_em
    pk = FONT.glyph_outlines(gids)
    sizes = np.array([[30, 31], [28, 33], [25, 30], [19, 29], [27, 26], [24, 25]])
    mats = np.array([[s, 0, 0, -s, 4.0, 24.0]] * len(gids))
    segs, off = flatten_batch(pk.verbs, pk.verb_off, pk.points, pk.point_off, mats)
    whole = sweep_segments(segs, off, sizes, 1.5)
    monkeypatch.setattr(config, "STROKE_BATCH_PIXELS", 1500)  # about two shapes per canvas
    parts = sweep_segments(segs, off, sizes, 1.5)
    for k in range(len(gids)):
        alone = sweep_segments(segs[off[k] : off[k + 1]], np.array([0, off[k + 1] - off[k]]), sizes[k : k + 1], 1.5)[0]
        np.testing.assert_array_equal(whole[k], alone)
        np.testing.assert_array_equal(parts[k], alone)
        assert whole[k].shape == (sizes[k, 1], sizes[k, 0])


def test_empty_and_zero_radius():
    assert sweep_segments(np.zeros((0, 4)), np.array([0, 0]), np.array([[3, 2]]), 1.0)[0].tolist() == [[0] * 3] * 2
    seg = np.array([[1.0, 1.0, 2.0, 1.0]])
    assert not sweep_segments(seg, np.array([0, 1]), np.array([[3, 3]]), 0.0)[0].any()
    # a zero-length segment (a dot) is a disc
    dot = sweep_segments(np.array([[2.0, 2.0, 2.0, 2.0]]), np.array([0, 1]), np.array([[4, 4]]), 1.0)[0]
    np.testing.assert_array_equal(
        dot, masks_from_inside(outline_distance(np.array([[2.0, 2.0, 2.0, 2.0]]), 4, 4) < 1.0)
    )


# -- widths and the glyph cache ---------------------------------------------------------------------------


@pytest.mark.parametrize("bad", [-1, -0.01, float("nan"), float("inf"), True, "2", None, config.MAX_STROKE_WIDTH + 1])
def test_bad_stroke_width(bad):
    with pytest.raises(ValueError, match=r"stroke_width: got .*expected a number of px in 0\.\.256"):
        stroke_units(bad)


def test_widths_quantise_to_1_64_px():
    assert stroke_units(1.0) == stroke_units(1.0 + 1 / 200) == 64
    assert stroke_units(1 / 64) == 1 and stroke_units(0.004) == 0
    assert stroke_grow(1) == 1 and stroke_grow(64) == 1 and stroke_grow(65) == 2


def test_cache_entries_by_stroke():
    cache = GlyphCache(1 << 24)
    gid = FONT.glyph_id("R")
    plain = cache.get_many(FONT, [gid], 18.0)[0]
    s1 = cache.get_many(FONT, [gid], 18.0, 16, 64)[0]
    s1b = cache.get_many(FONT, [gid], 18.0, 16, stroke_units(1.003))[0]
    s2 = cache.get_many(FONT, [gid], 18.0, 16, 160)[0]
    same = np.shares_memory  # one raster per key: get_many's CachedGlyphs are views of the cache's storage
    assert same(s1b.masks, s1.masks) and not same(s1.masks, plain.masks) and not same(s2.masks, s1.masks)
    st_ = cache.stats()
    assert (st_.misses, st_.hits, st_.entries) == (3, 1, 3)
    assert st_.bytes >= sum(e.masks.nbytes for e in (plain, s1, s2))
    for e, g in ((s1, 1), (s2, 3)):  # the image grows by ceil(width) on every side
        assert (e.left, e.top, e.width, e.height) == (
            plain.left - g,
            plain.top - g,
            plain.width + 2 * g,
            plain.height + 2 * g,
        )
        inner = e.masks[g : g + plain.height, g : g + plain.width]
        np.testing.assert_array_equal(inner & plain.masks, plain.masks)  # the fill is part of the stroke
    # every sample of the stroke within width of the outline ... and ink beyond the plain image's box
    assert int(np.unpackbits(s2.masks.view(np.uint8)).sum()) > int(np.unpackbits(plain.masks.view(np.uint8)).sum())


def test_empty_glyph_stroked_is_empty():
    e = GlyphCache(1 << 20).get_many(FONT, [FONT.glyph_id(" ")], 16.0, 16, 128)[0]
    assert not e.masks.any() and (e.width, e.height) == (2, 2)


# -- drawing stroked rasters: placement, offsets, culling -------------------------------------------------


@pytest.mark.parametrize("h,v", [(0, 0), (3, 11), (8, 8), (15, 1), (9, 14)])
def test_stroked_glyph_at_subpixel_offsets(h, v):
    cache = GlyphCache(1 << 24)
    gid = FONT.glyph_id("S")
    e = cache.get_many(FONT, [gid], 16.0, 16, 128)[0]
    cov = glyphs_coverage([(FONT, gid, 4 + h / 16, 18 + v / 16)], 16.0, 24, 26, cache=cache, stroke_width=2.0)
    np.testing.assert_array_equal(
        np.rint(cov * 16).astype(int), window_counts(e.masks, 4 + e.left, 18 + e.top, h, v, 24, 26, 16)
    )


def test_stroke_reaching_the_canvas_is_drawn():
    """A glyph whose fill lies off the canvas but whose stroke reaches it (the cull grows by the stroke)."""
    gid = FONT.glyph_id("l")
    full = glyphs_coverage([(FONT, gid, 10.0, 20.0)], 20.0, 30, 30, stroke_width=5.0)
    right = np.nonzero(full.any(axis=0))[0].max()
    x = -(right - 10) + 0.5  # the stroke's last column lands in canvas column 0 ...
    clipped = glyphs_coverage([(FONT, gid, x, 20.0)], 20.0, 6, 30, stroke_width=5.0)
    plain = glyphs_coverage([(FONT, gid, x, 20.0)], 20.0, 6, 30)
    assert not plain.any() and clipped[:, 0].any()  # ... where the fill does not reach
    np.testing.assert_array_equal(
        clipped, glyphs_coverage([(FONT, gid, x + 10, 20.0)], 20.0, 16, 30, stroke_width=5.0)[:, 10:]
    )


# -- render_text / text_coverage ----------------------------------------------------------------------


ARGS = dict(size=21.0, width=150, height=34, origin=(6.3, 25.6))


@pytest.mark.parametrize("kw", [dict(), dict(gamma=1.8), dict(linear=True), dict(samples=64)])
def test_two_colours_are_stroke_then_fill(kw):
    text = "Wavy, AVA fj"
    img = render_text(text, **ARGS, color="#fff8", stroke_width=1.75, stroke_color="#c02010", background="#123", **kw)
    samples = kw.get("samples", 16)
    stroke = text_coverage(text, **ARGS, stroke_width=1.75, samples=samples)
    fill = text_coverage(text, **ARGS, samples=samples)
    expected = shade_layers(
        [(stroke, parse_color("#c02010")), (fill, parse_color("#fff8"))],
        parse_color("#123"),
        kw.get("gamma", 1.0),
        kw.get("linear", False),
    )
    assert np.abs(img.array.astype(int) - expected).max() <= 1
    assert (stroke >= fill).all()  # the stroked glyphs hold the plain ones


def test_one_colour_is_the_stroked_glyphs_only():
    a = render_text("Hi there", size=30, color="#2468", stroke_width=2.5, background="#fff")
    b = render_text("Hi there", size=30, color="#2468", stroke_width=2.5, stroke_color="#22446688", background="#fff")
    np.testing.assert_array_equal(a.array, b.array)
    cov = text_coverage("Hi there", size=30, stroke_width=2.5)
    assert np.abs(a.array.astype(int) - shade(cov, parse_color("#2468"), parse_color("#fff"))).max() <= 1


def test_zero_width_is_plain_text():
    a = render_text("plain", size=18, color="#000", stroke_width=0, stroke_color="#f00")
    np.testing.assert_array_equal(a.array, render_text("plain", size=18, color="#000").array)
    np.testing.assert_array_equal(text_coverage("plain", stroke_width=0.0), text_coverage("plain"))


@pytest.mark.parametrize("width", [1.0, 2.3, 7.0])
def test_the_image_grows_by_the_width(width):
    lay = layout_text("Grow", None, 24.0)
    x0, y0, x1, y1 = lay.ink_bounds
    cov = text_coverage("Grow", size=24, stroke_width=width, padding=1)
    r = stroke_units(width) / 64
    assert cov.shape == (math.ceil(y1 + r) - math.floor(y0 - r) + 2, math.ceil(x1 + r) - math.floor(x0 - r) + 2)
    assert cov[0].max() == 0 and cov[:, 0].max() == 0 and cov[-1].max() == 0 and cov[:, -1].max() == 0
    assert cov[1].max() > 0 and cov[:, 1].max() > 0 and cov[-2].max() > 0 and cov[:, -2].max() > 0


def test_plans_differ_by_stroke():
    a = render_text("memo", stroke_width=1, stroke_color="#f00", background="#fff")
    b = render_text("memo", stroke_width=1, stroke_color="#00f", background="#fff")
    c = render_text("memo", stroke_width=2, stroke_color="#00f", background="#fff")
    assert (a.array != b.array).any() and a.array.shape == b.array.shape and c.array.shape != b.array.shape
    np.testing.assert_array_equal(
        render_text("memo", stroke_width=1, stroke_color="#f00", background="#fff").array, a.array
    )


@pytest.mark.parametrize(
    "kw,msg",
    [
        (dict(stroke_width=-2), "stroke_width: got -2"),
        (dict(stroke_width="3"), "stroke_width: got '3'"),
        (dict(stroke_width=1e9), "stroke_width: got 1000000000.0"),
        (dict(stroke_width=1, stroke_color="#ggg"), "stroke_color"),
    ],
)
def test_bad_stroke_arguments(kw, msg):
    with pytest.raises(ValueError, match=msg):
        render_text("x", **kw)
    if "stroke_color" not in kw:
        with pytest.raises(ValueError, match=msg):
            text_coverage("x", **kw)


# -- against Pillow (FreeType's stroker) ---------------------------------------------------------------


@pytest.mark.parametrize("size", [16, 32, 64])
def test_ink_area_and_box_match_pillow(size):
    """Pillow's ImageDraw.text(stroke_width=w, stroke_fill) with the same font, size and pen, stroke and fill
    in one colour (all the ink), against text_coverage(stroke_width=w).

    The renderers differ before any stroke: Pillow hints the outlines (stems and heights snap to pixels)
    and uses exact-area coverage, glyphmask draws the unhinted outline with 16 samples. That difference
    is measured on the plain text (d0). The stroke adds FreeType's own: its stroker offsets the outline
    in 26.6 fixed point (1/64 px along a perimeter P, estimated as the added area / w) and approximates
    arcs by Beziers, where glyphmask sweeps the flattened outline (1/128 px) with exact discs. So
    |area - Pillow's| <= |d0| + P / 64 + 1, and each side of the ink box within 1 px of Pillow's.
    """
    from PIL import Image as PILImage
    from PIL import ImageDraw, ImageFont

    text = "Hamburgefonstiv"
    pf = ImageFont.truetype(str(FONT.path), size)
    W, H, origin = size * 10, size * 2, (20.0, size * 1.4)

    def pillow(w):
        im = PILImage.new("L", (W, H), 0)
        ImageDraw.Draw(im).text(origin, text, font=pf, fill=255, anchor="ls", stroke_width=w, stroke_fill=255)
        return np.asarray(im) / 255.0

    def ours(w):
        return text_coverage(text, size=size, width=W, height=H, origin=origin, stroke_width=w)

    def box(a):
        ys, xs = np.nonzero(a > 0)
        return np.array([xs.min(), ys.min(), xs.max() + 1, ys.max() + 1])

    d0 = ours(0).sum() - pillow(0).sum()
    for w in (1, 2, 3.5):
        a, p = ours(w), pillow(w)
        perimeter = (a.sum() - ours(0).sum()) / w
        assert abs(a.sum() - p.sum()) <= abs(d0) + perimeter / 64 + 1, (w, a.sum(), p.sum(), d0)
        assert np.abs(box(a) - box(p)).max() <= 1, (w, box(a), box(p))
        # and no ink beyond the layout's ink box grown by the width (what the canvas is sized for)
        x0, y0, x1, y1 = layout_text(text, None, size, origin=origin).ink_bounds
        bx0, by0, bx1, by1 = box(a)
        assert bx0 >= math.floor(x0 - w) and by0 >= math.floor(y0 - w), (box(a), x0, y0)
        assert bx1 <= math.ceil(x1 + w) and by1 <= math.ceil(y1 + w), (box(a), x1, y1)


# -- CLI, service ------------------------------------------------------------------------------------------


def test_cli_stroke_options(tmp_path):
    from PIL import Image as PILImage

    from glyphmask.cli import main

    out = tmp_path / "o.png"
    assert (
        main(
            [
                "text",
                "Outline",
                "--size",
                "30",
                "--color",
                "#fff",
                "--stroke-width",
                "2.5",
                "--stroke-color",
                "#c02010",
                "--background",
                "#000",
                "-o",
                str(out),
            ]
        )
        == 0
    )
    want = render_text("Outline", size=30, color="#fff", stroke_width=2.5, stroke_color="#c02010", background="#000")
    np.testing.assert_array_equal(np.asarray(PILImage.open(out).convert("RGBA")), want.array)


@pytest.mark.parametrize(
    "argv,needle",
    [
        (["--stroke-width", "-1"], "stroke_width: got -1.0"),
        (["--stroke-width", "2", "--stroke-color", "reddish"], "stroke_color: got 'reddish'"),
        (["--stroke-width", "x"], "invalid float value: 'x'"),
    ],
)
def test_cli_bad_stroke_is_one_line_and_exit_2(argv, needle, tmp_path, capsys):
    from glyphmask.cli import main

    assert main(["text", "x", "-o", str(tmp_path / "x.png"), *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert needle in err and "\n" not in err


@pytest.fixture(scope="module")
def client():
    pytest.importorskip("fastapi")
    from fastapi.testclient import TestClient

    from glyphmask.service.app import create_app
    from glyphmask.service.settings import Settings

    with TestClient(create_app(Settings())) as c:
        yield c


def _decode(r):
    import io

    from PIL import Image as PILImage

    assert r.status_code == 200, r.text
    return np.asarray(PILImage.open(io.BytesIO(r.content)).convert("RGBA"))


def test_service_stroke_fields(client):
    q = {
        "text": "Served",
        "size": 26,
        "color": "#ffffff",
        "background": "#102030",
        "stroke_width": 1.5,
        "stroke_color": "#e0a000",
    }
    got = _decode(client.get("/v1/text", params=q))
    want = render_text(
        "Served",
        size=26,
        color="#ffffff",
        background="#102030",
        stroke_width=1.5,
        stroke_color="#e0a000",
        cache=GlyphCache(1 << 22),
    )
    np.testing.assert_array_equal(got, want.array)
    post = client.post("/v1/text", json=q)
    assert post.content == client.get("/v1/text", params=q).content
    # the colour is normalised in the ETag: "#e0a000" and "#e0a000ff" are one image; another colour is another
    e1 = client.get("/v1/text", params=q).headers["etag"]
    assert client.get("/v1/text", params={**q, "stroke_color": "#e0a000ff"}).headers["etag"] == e1
    assert client.get("/v1/text", params={**q, "stroke_color": "#00a0e0"}).headers["etag"] != e1
    plain = _decode(client.get("/v1/text", params={k: v for k, v in q.items() if not k.startswith("stroke")}))
    assert plain.shape[0] + 4 <= got.shape[0]  # grown by 1.5 px on every side (pixel rounding)


@pytest.mark.parametrize(
    "extra,needle",
    [
        ({"stroke_width": -1}, "stroke_width: got -1"),
        ({"stroke_width": 1e6}, "stroke_width: got 1e+06"),
        ({"stroke_width": "wide"}, "stroke_width: got 'wide'"),
        ({"stroke_width": 1, "stroke_color": "#12"}, "stroke_color"),
    ],
)
def test_service_bad_stroke_fields(client, extra, needle):
    for r in (
        client.get("/v1/text", params={"text": "x", **extra}),
        client.post("/v1/text", json={"text": "x", **extra}),
    ):
        assert r.status_code == 422, r.text
        assert needle in r.json()["detail"], r.json()


# -- scene text items -------------------------------------------------------------------------------------


STROKED_ITEM = {
    "type": "text",
    "text": "Scene Wg",
    "size": 27,
    "at": [5.25, 31.5],
    "color": "#fff",
    "stroke_width": 2.25,
    "stroke_color": "#204080",
}


def test_scene_text_item_stroke_matches_render_text():
    """Within 8 levels: a scene item's coverage becomes sample masks of round(coverage x 16) samples, and where
    neighbouring glyphs' strokes overlap (a + b (1 - a)) that is not a multiple of 1/16: half a step is 255 / 32."""
    from glyphmask.scene import load_scene, render_scene

    sc = load_scene({"width": 140, "height": 44, "background": "#f0e0d0", "items": [STROKED_ITEM]})
    got = render_scene(sc).array.astype(int)
    want = render_text(
        "Scene Wg",
        size=27,
        origin=(5.25, 31.5),
        width=140,
        height=44,
        color="#fff",
        stroke_width=2.25,
        stroke_color="#204080",
        background="#f0e0d0",
    ).array.astype(int)
    assert np.abs(got - want).max() <= 8 and np.abs(got - want).mean() < 0.05
    one = dict(STROKED_ITEM, stroke_color=None)
    got1 = render_scene(load_scene({"width": 140, "height": 44, "items": [one]})).array
    want1 = render_text(
        "Scene Wg", size=27, origin=(5.25, 31.5), width=140, height=44, color="#fff", stroke_width=2.25
    ).array
    assert np.abs(got1.astype(int) - want1.astype(int)).max() <= 8


def test_scene_text_item_stroke_json_svg_and_bounds():
    from glyphmask.scene import load_scene

    sc = load_scene({"width": 140, "height": 44, "items": [STROKED_ITEM]})
    it = sc.items[0]
    assert it.stroke_width == 2.25 and it.stroke_color == pytest.approx((0x20 / 255, 0x40 / 255, 0x80 / 255, 1.0))
    js = it.to_json()
    assert js["stroke_width"] == 2.25 and js["stroke_color"] == "#204080"
    assert load_scene({"width": 140, "height": 44, "items": [js]}).items[0] == it
    svg = sc.to_svg()
    assert 'stroke="#204080" stroke-width="4.5" stroke-linejoin="round" paint-order="stroke"' in svg
    ink = it.layout().ink_bounds
    assert it.bounds() == pytest.approx((ink[0] - 2.25, ink[1] - 2.25, ink[2] + 2.25, ink[3] + 2.25))
    plain = load_scene({"width": 140, "height": 44, "items": [dict(STROKED_ITEM, stroke_width=0)]}).items[0]
    assert it.raster_work(140, 44, 16) > 5 * plain.raster_work(140, 44, 16)
    assert "stroke" not in plain.svg(str) and "stroke_width" not in plain.to_json()


@pytest.mark.parametrize(
    "extra,needle",
    [
        ({"stroke_width": -1}, "items[0].stroke_width: "),
        ({"stroke_width": "2"}, "items[0].stroke_width: "),
        ({"stroke_width": 1e9}, "items[0].stroke_width: "),
        ({"stroke_color": "#12"}, "items[0].stroke_color"),
    ],
)
def test_scene_text_item_bad_stroke(extra, needle):
    from glyphmask.scene import SceneError, load_scene

    with pytest.raises(SceneError) as e:
        load_scene({"width": 10, "height": 10, "items": [dict(STROKED_ITEM, **extra)]})
    assert needle in str(e.value)


def test_service_budget_counts_the_stroke(client):
    """A 256 px stroke around a 1024 px glyph is about 4e9 sample-pixels of sweep (1.3 s measured), over the
    default budget of 2^31; the same glyph plain, or with a 16 px stroke, is within it."""
    from glyphmask.service.engine import text_work

    assert text_work("O", 1024, 16, None, None, 256) > 2**31 > text_work("O", 1024, 16, None, None, 16)
    r = client.get("/v1/text", params={"text": "O", "size": 1024, "stroke_width": 256})
    assert r.status_code == 422 and r.json()["error"] == "over_budget", r.text
    assert "text x size x samples x stroke_width" in r.json()["detail"] and "a thinner stroke" in r.json()["detail"]


def test_draw_text_stroke_equals_render_text():
    """draw_text composites each layer into the uint8 target (rounded once per layer); render_text shades both
    layers from their coverages: within 2 levels (two roundings of half a level, and 8-bit stroke colour)."""
    from glyphmask import draw_text

    target = np.empty((40, 150, 4), np.uint8)
    target[...] = (240, 224, 208, 255)
    draw_text(
        target, (5.25, 29.5), "Drawn Wg", size=27, anchor="ls", color="#fff", stroke_width=2.25, stroke_color="#204080"
    )
    want = render_text(
        "Drawn Wg",
        size=27,
        origin=(5.25, 29.5),
        width=150,
        height=40,
        color="#fff",
        stroke_width=2.25,
        stroke_color="#204080",
        background="#f0e0d0",
    ).array
    d = np.abs(target.astype(int) - want.astype(int))
    assert d.max() <= 2 and (d > 0).mean() < 0.05
    plain = target.copy()
    plain[...] = (240, 224, 208, 255)
    draw_text(plain, (5.25, 29.5), "Drawn Wg", size=27, anchor="ls", color="#fff")
    assert (plain != target).any()
