"""render_text / text_coverage: sizing, colours, blending, gamma, samples, bad input."""

import numpy as np
import pytest

import glyphmask as gm
from glyphmask.text import render_text, text_coverage


def test_image_is_ink_box_plus_padding_and_opaque_background():
    img = render_text("Hello", size=24, background="#ffffff", padding=3)
    a = img.array
    assert a.dtype == np.uint8 and a.shape[2] == 4
    assert (a[:3, :, :] == 255).all() and (a[-3:, :, :] == 255).all()  # padding rows are background
    assert (a[:, :, 3] == 255).all()
    assert a[3:-3, 3:-3, 0].min() < 40  # dark ink inside


def test_transparent_background_straight_alpha():
    img = render_text("Wg", size=30, color="#ff0000")
    a = img.array
    inked = a[:, :, 3] > 0
    assert inked.any() and (a[inked][:, 0] == 255).all() and (a[inked][:, 1:3] == 0).all()  # straight alpha
    assert (a[~inked] == 0).all()


def test_explicit_canvas_and_origin():
    cov = text_coverage("A", size=20, width=40, height=30, origin=(10.5, 25.25))
    assert cov.shape == (30, 40)
    ys, xs = np.nonzero(cov)
    assert xs.min() >= 10 and ys.max() <= 25


def test_subpixel_origin_shifts_ink_centroid():
    def centroid(x):
        cov = text_coverage("l", size=24, width=30, height=30, origin=(x, 25))
        return (cov.sum(axis=0) * np.arange(30)).sum() / cov.sum()

    c0, c1 = centroid(8.0), centroid(8.25)
    assert c1 - c0 == pytest.approx(0.25, abs=1 / 16)  # each stem edge moves by whole samples


def test_blending_in_srgb_values_and_linear_option():
    # A 50%-covered pixel of black over white is 127/128 in sRGB blending, brighter in linear.
    srgb = render_text("|", size=40, color="#000", background="#fff")
    lin = render_text("|", size=40, color="#000", background="#fff", linear=True)
    cov = text_coverage("|", size=40)
    i, j = np.argwhere((cov > 0.4) & (cov < 0.6))[0]
    expect = round((1 - cov[i, j]) * 255)
    assert abs(int(srgb.array[i, j, 0]) - expect) <= 1
    assert lin.array[i, j, 0] > srgb.array[i, j, 0] + 20


def test_gamma_thickens():
    thin = text_coverage("Hamburg", size=14)
    thick = text_coverage("Hamburg", size=14, gamma=2.0)
    assert thick.sum() > thin.sum() * 1.1
    assert np.array_equal(thick == 0, thin == 0)


def test_64_samples_close_to_16():
    a = text_coverage("Quartz", size=20, samples=16)
    b = text_coverage("Quartz", size=20, samples=64)
    assert a.shape == b.shape and np.abs(a - b).max() <= 0.25 and abs(a.sum() - b.sum()) < 0.02 * a.sum()


def test_render_is_deterministic_and_warm_path_matches_cold():
    kw = dict(size=16, width=200, height=24, origin=(2.3, 18.6), background="#eee")
    cold = render_text("deterministic output", **kw).array
    gm.cache.default_cache().clear()
    again = render_text("deterministic output", **kw).array
    warm = render_text("deterministic output", **kw).array
    assert np.array_equal(cold, again) and np.array_equal(again, warm)


def test_multiline_wrapped_center_aligned_renders():
    img = render_text("one two three four five six", size=16, max_width=80, align="center", padding=2)
    assert img.width <= 80 + 4 + 2 and img.height > 3 * 16


def test_png_and_save(tmp_path):
    img = render_text("png", size=12)
    assert img.to_png()[:8] == b"\x89PNG\r\n\x1a\n"
    img.save(tmp_path / "x.webp")
    assert (tmp_path / "x.webp").read_bytes()[8:12] == b"WEBP"


@pytest.mark.parametrize(
    "kwargs,match",
    [
        (dict(color="reddish"), r"color: got 'reddish', expected a CSS colour: #rgb"),
        (dict(background="#12345"), r"background: got '#12345'"),
        (dict(size=0), r"size: got 0"),
        (dict(size=4096), r"size: got 4096"),
        (dict(samples=8), r"samples: got 8, expected one of 16, 64"),
        (dict(gamma=0), r"gamma: got 0, expected a number in 0\.1\.\.10"),
        (dict(width=0), r"width: got 0, expected None or an integer in 1\.\.16384"),
        (dict(padding=-1), r"padding: got -1"),
        (dict(align="middle"), r"align: got 'middle'"),
    ],
)
def test_bad_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        render_text("x", **kwargs)


def test_too_large_output_rejected():
    with pytest.raises(ValueError, match=r"width x height: got \d+x\d+ px, expected at most \d+ px in all"):
        render_text("W" * 2000, size=2000)


@pytest.mark.parametrize("samples", [16, 64])
@pytest.mark.parametrize(
    "kw",
    [
        dict(color="#203040", background="#f0e8d8"),
        dict(color=(200, 30, 60, 0.6), background=None),
        dict(color="#000", background="#fff", gamma=1.7),
        dict(color="#fff", background="#123", linear=True),
        dict(color="#0a0", background="#fff", letter_spacing=-6.0),  # overlapping glyphs: blended, not looked up
    ],
)
def test_one_pass_painting_equals_coverage_then_shading(kw, samples):
    from glyphmask.color import parse_color
    from naive import shade

    args = dict(size=19.5, width=140, height=30, origin=(2.4, 22.3), samples=samples)
    fg = parse_color(kw["color"])
    bg = (0.0, 0.0, 0.0, 0.0) if kw["background"] is None else parse_color(kw["background"])
    expected = shade(
        text_coverage("Wavy, overlap AVA", **args, letter_spacing=kw.get("letter_spacing", 0.0)),
        fg,
        bg,
        kw.get("gamma", 1.0),
        kw.get("linear", False),
    )
    got = render_text("Wavy, overlap AVA", **args, **kw).array
    diff = np.abs(got.astype(int) - expected.astype(int))
    assert diff.max() <= 1 and (diff > 0).mean() < 0.01  # float32 vs float64 rounding at .5 boundaries


# -- cost bounded by the canvas, not by the glyph instances (issue 14, class 2) ---------------------------

_RSS_SCRIPT = r"""
import resource, sys
from glyphmask import render_text
from glyphmask.font import default_font
f = default_font()
for s in (16, 64):   # compile and warm every kernel first: the bound is on the render, not on numba
    render_text("AW", size=30, samples=s, width=8, height=8, letter_spacing=-20.0)
base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
if sys.argv[1] == "distinct":   # 150 distinct glyphs at 1024 px, 64 samples, on a 1 x 1 image
    cps = [c for c in range(0x21, 0x4FF) if f.glyph_id(c) and chr(c).isalnum()][:150]
    assert len(cps) == 150
    render_text("".join(map(chr, cps)), size=1024, samples=64, width=1, height=1)
else:                           # 1,500 glyphs stacked on one spot
    adv = f.advance(f.glyph_id("W")) * 300 / f.units_per_em
    render_text("W" * 1500, size=300, letter_spacing=-adv, width=200, height=200, origin=(0.0, 230.0))
print((resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - base) // 1024)
"""


@pytest.mark.parametrize(
    "case, bound_mb",
    [
        ("distinct", 120),  # no glyph touches the pixel: none is rasterized (all of them: ~2.5 GB)
        ("stacked", 60),  # blended-pixel queue <= canvas (40,000 px); by instances it was 790 MB
    ],
)
def test_text_memory_bounded_by_the_canvas(case, bound_mb):
    import os
    import subprocess
    import sys

    r = subprocess.run(
        [sys.executable, "-c", _RSS_SCRIPT, case], capture_output=True, text=True, timeout=300, env=os.environ.copy()
    )
    assert r.returncode == 0, r.stderr[-2000:]
    assert int(r.stdout.split()[-1]) < bound_mb


def test_only_glyphs_touching_the_canvas_are_rasterized():
    text = "culling: only what the canvas shows"
    kw = dict(size=24, origin=(-60.3, 20.7), background="#fff")
    full = render_text(text, **kw, width=500, height=30, cache=gm.GlyphCache()).array
    cache = gm.GlyphCache()
    part = render_text(text, **kw, width=90, height=30, cache=cache).array
    assert np.array_equal(part, full[:, :90])  # the same pixels, bit for bit
    lay = gm.layout_text(text, size=24, origin=(-60.3, 20.7))
    xs = lay.glyphs["x"]
    near = set(lay.glyphs["gid"][(xs > -30) & (xs < 95)].tolist())  # pens near the 90 px: may touch it
    assert cache.stats().misses <= len(near) < len(set(lay.glyphs["gid"].tolist()))


@pytest.mark.parametrize("samples", [16, 64])
def test_heavily_stacked_glyphs_paint_as_coverage_then_shading(samples):
    from glyphmask.color import parse_color
    from naive import shade

    args = dict(size=21.0, width=40, height=30, origin=(3.2, 23.6), samples=samples, letter_spacing=-12.7)
    expected = shade(text_coverage("W" * 300 + "ok", **args), parse_color("#123"), parse_color("#fed"), 1.0, False)
    got = render_text("W" * 300 + "ok", color="#123", background="#fed", **args).array
    diff = np.abs(got.astype(int) - expected.astype(int))
    assert diff.max() <= 1 and (diff > 0).mean() < 0.01


def test_text_caches_bounded_by_bytes_and_registered():
    from glyphmask import text as T
    from glyphmask.lru import LRUCache, all_caches

    names = {c.name for c in all_caches()}
    assert {"shaping", "layout", "text-plans", "text-runs", "text-atlas"} <= names
    assert all(type(c) is LRUCache for c in (T._PLANS, T._RUNS, T._ATLASES))
    old = T._PLANS.max_bytes
    T._PLANS.resize(max_bytes=20_000, max_entries=T._PLANS.max_entries)
    try:
        for i in range(100):
            render_text(f"plan {i} " * 20, size=10)
        info = T.text_cache_info()["plans"]
        assert 0 < info["bytes"] <= 20_000 and info["entries"] < 100
    finally:
        T._PLANS.resize(max_bytes=old, max_entries=T._PLANS.max_entries)
    assert T.text_cache_info()["atlases"]["bytes"] <= T._ATLASES.max_bytes


def test_atlas_larger_than_its_cache_bound_still_draws():
    """An atlas the text-atlas cache cannot hold is held by the draw itself (regression: AttributeError)."""
    from glyphmask import text as T

    want = render_text("Atlas over its bound", size=40, color="#123456").array.copy()
    old = T._ATLASES.max_bytes
    T.clear_text_caches()
    T._ATLASES.resize(max_bytes=1000, max_entries=T._ATLASES.max_entries)
    try:
        for _ in range(2):  # the second call replays the stored run, whose atlas is pinned to it
            got = render_text("Atlas over its bound", size=40, color="#123456").array
            assert np.array_equal(got, want)
        assert len(T._ATLASES) == 0
    finally:
        T._ATLASES.resize(max_bytes=old, max_entries=T._ATLASES.max_entries)


def test_cancelled_render_stops_between_draw_batches(monkeypatch):
    from glyphmask import config
    from glyphmask.cancel import Cancelled, CancelToken

    monkeypatch.setattr(config, "TEXT_DRAW_BATCH", 8)
    calls = []
    t = CancelToken()
    real = gm.cancel.check

    def check():  # cancel once the draw has started its batches
        calls.append(1)
        if len(calls) == 3:
            t.cancel()
        real()

    monkeypatch.setattr(gm.cancel, "check", check)
    with t, pytest.raises(Cancelled):
        render_text("x" * 100 + " never drawn before", size=12, width=400, height=20)
    assert len(calls) >= 3


def test_threads_share_atlases_and_draw_identically():
    import threading

    texts = [f"thread {i} shares the atlas: {'xyzw'[i % 4] * (i % 7)} AV" for i in range(24)]
    cache = gm.GlyphCache()
    ref = [render_text(t, size=17, background="#fff", cache=gm.GlyphCache()).array for t in texts]
    out = {}

    def work(k):
        out[k] = [render_text(t, size=17, background="#fff", cache=cache).array for t in texts[k::3] + texts]

    threads = [threading.Thread(target=work, args=(k,)) for k in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for k in range(3):
        assert all(np.array_equal(a, b) for a, b in zip(out[k], [ref[i] for i in range(k, 24, 3)] + ref))


# -- text_bbox / text_length: Pillow's textbbox and getlength ----------------------------------------------

_PIL_TEXTS = {
    "DejaVuSans.ttf": ["Hello", "Wavy, jumpy AVA", "gj, f", "-", "1.5", "  x  "],
    "InterVariable.ttf": ["Hello", "Wavy, jumpy AVA", "-"],
    "Cantarell-Regular.otf": ["Hello", "gj, f"],
    "NotoSansArabic-Regular.ttf": ["مرحبا بالعالم"],
    "NotoSansDevanagari-Regular.ttf": ["नमस्ते दुनिया"],
}
_ANCHORS = [h + v for h in "lmr" for v in "atmsbd"]


def _pillow_bbox_errors(bbox, pil_bbox, cases):
    """|glyphmask - Pillow| of every box edge over ``cases`` of (font file, size, text, anchor, kw)."""
    from PIL import Image, ImageDraw, ImageFont

    draw = ImageDraw.Draw(Image.new("L", (1, 1)))
    errs = []
    for fn, size, text, anchor, kw in cases:
        pil = ImageFont.truetype(str(gm.font_dir() / fn), size)
        want = pil_bbox(draw, pil, text, anchor, kw)
        got = bbox(fn, size, text, anchor, kw)
        errs.append(np.abs(np.array(got) - np.array(want)))
    return np.concatenate(errs)


def _cases(sizes=(12, 16, 24, 40, 64), anchors=_ANCHORS):
    return [(fn, s, t, a, {}) for fn, texts in _PIL_TEXTS.items() for s in sizes for t in texts for a in anchors]


def test_text_bbox_is_pillows_textbbox():
    """Every edge of Pillow's ImageDraw.textbbox (raqm layout) against glyphmask's, over the bundled text fonts,
    five sizes, all 18 anchors, at a fractional xy. Pillow's boxes are whole pixels of hinted glyphs placed
    with metrics rounded up to whole pixels (its ascender); glyphmask's are exact, so the two differ by
    that rounding: within 1 px for 95% of the edges, within 1.8 px for all (measured: 97.4%, 1.78 px)."""
    xy = (100.25, 100.5)
    errs = _pillow_bbox_errors(
        lambda fn, size, text, anchor, kw: gm.text_bbox(xy, text, font=fn, size=size, anchor=anchor),
        lambda draw, pil, text, anchor, kw: draw.textbbox(xy, text, font=pil, anchor=anchor),
        _cases(),
    )
    assert (errs <= 1).mean() >= 0.95 and errs.max() <= 1.8, ((errs <= 1).mean(), errs.max())
    base = _pillow_bbox_errors(  # on the baseline (no metric rounding): within 1 px but for Pillow's hinting
        lambda fn, size, text, anchor, kw: gm.text_bbox(xy, text, font=fn, size=size, anchor=anchor),
        lambda draw, pil, text, anchor, kw: draw.textbbox(xy, text, font=pil, anchor=anchor),
        _cases(sizes=(24, 40, 64), anchors=("ls", "ms", "rs")),
    )
    assert (base <= 1).mean() >= 0.97 and base.max() <= 1.5, ((base <= 1).mean(), base.max())


def test_text_bbox_of_multiline_text_and_outlines_is_pillows():
    """Multiline text (Pillow's line spacing is its ascender + 4 px: glyphmask's line_height gives the same)
    and stroke_width (the box grows by it on every side)."""
    from PIL import Image, ImageDraw, ImageFont

    draw = ImageDraw.Draw(Image.new("L", (1, 1)))
    font = gm.resolve_font("DejaVuSans")
    for size in (16, 24, 40):
        pil = ImageFont.truetype(font.path, size)
        lh = (pil.getmetrics()[0] + 4) / (font.line_spacing * size / font.units_per_em)
        for text in ("Wide first line\nnarrow", "a\n\nbb  ", "x\nHello\ny"):
            for anchor in ("la", "ma", "ra", "ls", "ms", "rs", "lm", "md"):
                want = draw.multiline_textbbox((50, 60), text, font=pil, anchor=anchor)
                got = gm.text_bbox((50, 60), text, font=font, size=size, anchor=anchor, line_height=lh)
                tol = 1.0 if anchor[1] == "s" else 2.0  # + Pillow's whole-pixel ascender (up to 1 px)
                assert np.abs(np.array(got) - want).max() <= tol, (size, text, anchor, got, want)
        for w in (1, 3):
            want = draw.textbbox((0, 0), "Hello", font=pil, anchor="ls", stroke_width=w)
            got = gm.text_bbox((0, 0), "Hello", font=font, size=size, anchor="ls", stroke_width=w)
            assert np.abs(np.array(got) - want).max() <= 1.5, (size, w, got, want)


def test_text_bbox_holds_the_drawn_ink_and_the_pen_line():
    im = np.zeros((60, 200, 4), np.uint8)
    box = gm.text_bbox((20.5, 40), "Wavy jumps", size=24)
    gm.draw_text(im, (20.5, 40), "Wavy jumps", size=24)
    r, c = np.nonzero(im[..., 3])
    assert box[0] <= c.min() and c.max() + 1 <= box[2] + 1 and box[1] <= r.min() + 1 and r.max() <= box[3]
    lay = gm.layout_text("Wavy jumps", size=24)
    ink, ln = lay.ink_bounds, lay.lines[0]
    assert box[2] - box[0] == pytest.approx(max(ink[2], ln.x + ln.advance_width) - min(ink[0], ln.x))
    assert gm.text_bbox((0, 0), "-", size=20, anchor="ls")[3] == 0.0  # the pen line on the baseline
    assert gm.text_bbox((3, 4), "", size=20, anchor="ls") == (3.0, 4.0, 3.0, 4.0)
    assert gm.text_bbox((0, 0), "Hi", size=20, options=gm.TextOptions(size=20, color="red")) == gm.text_bbox(
        (0, 0), "Hi", size=20
    )  # a full TextOptions is read for its layout


def test_text_length_is_pillows_getlength():
    from PIL import ImageFont

    for fn, texts in _PIL_TEXTS.items():
        for size in (12, 23.5, 40):
            pil = ImageFont.truetype(str(gm.font_dir() / fn), size)
            for t in texts:
                assert gm.text_length(t, font=fn, size=size) == pytest.approx(pil.getlength(t), abs=0.1), (fn, t)
    assert gm.text_length("ab\nlonger line", size=20) == gm.text_length("longer line", size=20)
    assert gm.text_length("ab", size=20, letter_spacing=3) == pytest.approx(gm.text_length("ab", size=20) + 6)


@pytest.mark.parametrize(
    "call,match",
    [
        (lambda: gm.text_bbox((0, "a"), "x"), r"xy: got \(0, 'a'\), expected \(x, y\) in px"),
        (lambda: gm.text_bbox((0, 0), "x", anchor="xx"), r"anchor: got 'xx'"),
        (lambda: gm.text_bbox((0, 0), "x", width=3), r"text_bbox\(\) got an unexpected keyword argument 'width'"),
        (lambda: gm.text_length(5), r"text: got int, expected str"),
    ],
)
def test_measuring_refuses_bad_input_by_name(call, match):
    with pytest.raises((ValueError, TypeError), match=match):
        call()


def test_anchor_point_is_exported():
    lay = gm.layout_text("Hello", size=20)
    assert gm.anchor_point(lay, "ls") == lay.origin and "anchor_point" in gm.__all__


@pytest.mark.parametrize(
    "kw",
    [
        {},
        {"padding": 2},
        {"stroke_width": 1.5},
        {"width": 100},
        {"height": 40, "padding": 3},
        {"anchor": "mm", "origin": (10.3, 5.7)},
        {"anchor": "rs", "origin": (3.3, 4.4), "padding": 1, "stroke_width": 0.5},
    ],
)
def test_canvas_size_is_the_size_render_text_gives_its_image(kw):
    """The one canvas sizing (the service refuses oversized output by it before drawing)."""
    from glyphmask.options import TextOptions
    from glyphmask.text import canvas_size

    opts = TextOptions(size=20, **kw)
    img = render_text("Hi gy\nfj", options=opts)
    assert canvas_size(gm.layout_text("Hi gy\nfj", options=opts), opts) == (img.width, img.height)
