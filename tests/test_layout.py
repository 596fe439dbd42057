"""Layout: lines, wrapping, alignment, spacing, origin, bounds, bidi order, bad input."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from glyphmask.font import Font, default_font, font_dir, resolve_font
from glyphmask.layout import Layout, clear_layout_cache, layout_cache_info, layout_text
from glyphmask.shaping import shape

DEJAVU = default_font()
ARABIC = resolve_font("NotoSansArabic-Regular")
S16 = 16 / 2048
PARAGRAPH = (
    "Coverage masks hold one bit per sample point; sixteen inside tests fit in one word, "
    "and AND, OR and popcount combine them in bulk. Extraordinarily-long-hyphenated-words "
    "wrap after hyphens too."
)


def line_texts(lay):
    return [lay.text[ln.start : ln.end] for ln in lay.lines]


def natural_width(text, size=16.0, font=DEJAVU):
    return shape(text, font).advance * size


def test_single_line_positions_and_default_origin():
    lay = layout_text("Hello", size=16)
    assert isinstance(lay, Layout) and len(lay) == 5
    (line,) = lay.lines
    assert line.baseline == pytest.approx(DEJAVU.ascender * S16)  # first baseline at the ascender
    assert lay.origin == (0.0, line.baseline)
    assert lay.glyphs["x"][0] == 0.0 and all(lay.glyphs["y"] == line.baseline)
    adv = shape("Hello", DEJAVU).glyphs["x_advance"] * 16
    assert lay.glyphs["x"][1:].tolist() == pytest.approx(adv.cumsum()[:-1].tolist())
    assert line.width == pytest.approx(natural_width("Hello"))
    x0, y0, x1, y1 = lay.ink_bounds
    assert 0 < y0 < 4 and line.baseline <= y1 < line.baseline + 0.5  # ink starts near the top; o, e overshoot
    assert lay.bounds == pytest.approx((0, 0, line.width, (DEJAVU.ascender - DEJAVU.descender) * S16))


def test_ink_bounds_follow_the_convention():
    lay = layout_text("g", size=40, origin=(10.5, 100.25))
    gid = DEJAVU.glyph_id("g")
    u0, v0, u1, v1 = DEJAVU.glyph_bounds(gid)
    s = 40 / 2048
    assert lay.ink_bounds == pytest.approx((10.5 + u0 * s, 100.25 - v1 * s, 10.5 + u1 * s, 100.25 - v0 * s))
    assert v0 < 0 and lay.ink_bounds[3] > 100.25  # descender below the baseline (y down)


def test_origin_is_first_baseline_pen():
    lay = layout_text("ab\ncd", size=20, origin=(7, 30))
    assert (lay.glyphs["x"][0], lay.glyphs["y"][0]) == (7, 30)
    assert lay.lines[0].baseline == 30 and lay.lines[1].x == 7


def test_newlines():
    assert line_texts(layout_text("a\nb\r\nc\n")) == ["a", "b", "c", ""]
    assert len(layout_text("").lines) == 1 and layout_text("").ink_bounds is None
    lay = layout_text("x\n\ny")
    assert [ln.glyph_end - ln.glyph_start for ln in lay.lines] == [1, 0, 1]


@pytest.mark.parametrize("line_height", [1.0, 1.5, 0.8])
def test_line_height(line_height):
    lay = layout_text("one\ntwo\nthree", size=13.5, line_height=line_height)
    step = DEJAVU.line_spacing * 13.5 / 2048 * line_height
    gaps = [b.baseline - a.baseline for a, b in zip(lay.lines, lay.lines[1:])]
    assert gaps == pytest.approx([step, step]) and lay.line_spacing == pytest.approx(step)


@pytest.mark.parametrize("max_width", [40, 75, 120, 200, 333.3, 800])
def test_wrapping_never_exceeds_max_width_unless_one_word(max_width):
    lay = layout_text(PARAGRAPH, size=14, max_width=max_width)
    assert "".join(t.replace(" ", "") for t in line_texts(lay)) == PARAGRAPH.replace(" ", "")
    for line, text in zip(lay.lines, line_texts(lay)):
        if line.width > max_width + 1e-9:
            assert " " not in text and "-" not in text.rstrip("-")  # an unbreakable word alone
    # Greedy: the next line's first word would not have fitted.
    for a, b in zip(lay.lines, lay.lines[1:]):
        first = lay.text[b.start : b.end].split(" ")[0]
        assert natural_width(lay.text[a.start : a.end] + " " + first, 14) > max_width - 1e-6 or "-" in first


def test_long_word_overflows_on_its_own_line():
    lay = layout_text("a supercalifragilistic b", size=16, max_width=50)
    assert line_texts(lay) == ["a", "supercalifragilistic", "b"]
    assert lay.lines[1].width > 50 and lay.lines[0].width <= 50


def test_hyphen_break():
    lay = layout_text("well-known", size=16, max_width=natural_width("well-") + 1)
    assert line_texts(lay) == ["well-", "known"]


def test_cjk_breaks_between_ideographs():
    text = "\u4e2d\u6587\u6587\u672c\u6d4b\u8bd5\u3002\u4e2d"  # 中文文本测试。中
    lay = layout_text(text, size=20, max_width=50)
    assert len(lay.lines) > 1 and all(ln.width <= 50 for ln in lay.lines)
    assert all(not t.startswith("\u3002") for t in line_texts(lay))  # no line starts with 。
    assert lay.missing == tuple(sorted(set(map(ord, text))))  # DejaVu has no CJK


def test_trailing_spaces_not_measured():
    lay = layout_text("ab   cd", size=16, max_width=natural_width("ab  c") - 1)
    assert line_texts(lay) == ["ab", "cd"]
    assert lay.lines[0].width == pytest.approx(natural_width("ab"))


@pytest.mark.parametrize("align", ["left", "center", "right"])
def test_alignment_with_max_width(align):
    lay = layout_text("short\na much longer line", size=16, max_width=300, align=align, origin=(10, 20))
    for line in lay.lines:
        expect = {"left": 10, "center": 10 + (300 - line.width) / 2, "right": 10 + 300 - line.width}[align]
        assert line.x == pytest.approx(expect)
        assert lay.glyphs["x"][line.glyph_start] == pytest.approx(line.x)


def test_alignment_without_max_width_uses_widest_line():
    lay = layout_text("ab\nabcdef", size=16, align="right")
    a, b = lay.lines
    assert a.x + a.width == pytest.approx(b.x + b.width) and b.x == 0
    lay = layout_text("ab\nabcdef", size=16, align="center")
    assert lay.lines[0].x == pytest.approx((lay.lines[1].width - lay.lines[0].width) / 2)


@pytest.mark.parametrize("spacing", [1.5, -0.75, 3])
def test_letter_spacing_changes_width_by_clusters(spacing):
    text = "Hello, fi!"  # "fi" is one ligature cluster
    n_clusters = len(set(shape(text, DEJAVU).glyphs["cluster"].tolist()))
    assert n_clusters == len(text) - 1
    base = layout_text(text, size=16).lines[0].width
    lay = layout_text(text, size=16, letter_spacing=spacing)
    assert lay.lines[0].width == pytest.approx(base + n_clusters * spacing)
    assert lay.glyphs["x"][1] - lay.glyphs["x"][0] == pytest.approx(
        shape(text, DEJAVU).glyphs["x_advance"][0] * 16 + spacing
    )


def test_fractional_size_scales_linearly():
    a = layout_text("Fractional AV", size=10.5)
    b = layout_text("Fractional AV", size=21)
    assert a.lines[0].width * 2 == pytest.approx(b.lines[0].width)
    assert (a.glyphs["x"] * 2).tolist() == pytest.approx(b.glyphs["x"].tolist())


def test_rtl_paragraph_draws_first_letter_rightmost():
    lay = layout_text("\u0628\u064a\u062a", ARABIC, size=20)
    xs = lay.glyphs["x"].tolist()
    assert xs == sorted(xs)  # drawing order is left to right
    assert lay.glyphs["cluster"].tolist() == [2, 1, 0]  # first logical letter at the right


def test_rtl_run_inside_ltr_text_is_reversed():
    text = "ab \u0628\u064a\u062a cd"
    lay = layout_text(text, size=20, fallback=[ARABIC])
    order = lay.glyphs["cluster"].tolist()
    assert order == [0, 1, 2, 5, 4, 3, 6, 7, 8]
    assert set(lay.glyphs["font"][3:6].tolist()) <= {0, 1}


def test_missing_reported_and_fallback_used():
    lay = layout_text("a\u0915\u4e2d", size=16, fallback=[resolve_font("NotoSansDevanagari-Regular")])
    assert lay.missing == (0x4E2D,)
    assert lay.glyphs["font"].tolist() == [0, 1, 0] and lay.glyphs["gid"][2] == 0
    assert [g.font for g in lay.glyph_list()][1].family == "Noto Sans Devanagari"


def test_variable_font_layout_wider_when_bold():
    inter = font_dir() / "InterVariable.ttf"
    thin = layout_text("Weight", Font(inter, variations={"wght": 100}), size=20)
    black = layout_text("Weight", Font(inter, variations={"wght": 900}), size=20)
    assert black.lines[0].width > thin.lines[0].width


def test_layout_cache():
    clear_layout_cache()
    a = layout_text("cached layout", size=15)
    assert layout_text("cached layout", size=15) is a
    assert layout_text("cached layout", size=15.5) is not a
    assert layout_cache_info()["hits"] == 1
    with pytest.raises(ValueError):
        a.glyphs["x"][0] = 5.0


def test_font_by_name_and_path():
    a = layout_text("x", "Cantarell")
    b = layout_text("x", str(font_dir() / "Cantarell-Regular.otf"))
    assert a.fonts[0] == b.fonts[0] and a.fonts[0].family == "Cantarell"


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"size": 0}, "size"),
        ({"size": -3}, "size"),
        ({"size": 2049}, "size"),
        ({"size": math.nan}, "size"),
        ({"size": "16"}, "size"),
        ({"size": True}, "size"),
        ({"align": "middle"}, "align"),
        ({"line_height": 0}, "line_height"),
        ({"line_height": math.inf}, "line_height"),
        ({"max_width": 0}, "max_width"),
        ({"max_width": -5}, "max_width"),
        ({"origin": (1,)}, "origin"),
        ({"origin": (0, math.nan)}, "origin[1]"),
        ({"origin": "top"}, "origin"),
        ({"letter_spacing": math.inf}, "letter_spacing"),
        ({"features": {"liga": "no"}}, "features"),
        ({"direction": "up"}, "direction"),
        ({"script": "Arabic"}, "script"),
        ({"language": ""}, "language"),
        ({"fallback": 3}, "fallback"),
        ({"font": 3}, "font"),
        ({"font": "No Such Font"}, "font"),
    ],
)
def test_bad_arguments(kwargs, field):
    with pytest.raises(ValueError) as e:
        layout_text("abc", **kwargs)
    msg = str(e.value)
    assert msg.startswith(field) and "got" in msg or msg.startswith("font:")


def test_bad_text_and_size_limit_message():
    with pytest.raises(ValueError, match="text"):
        layout_text(None)
    with pytest.raises(ValueError, match=r"size: got 0, expected .*> 0 and <= 2048"):
        layout_text("a", size=0)
    assert layout_text("a", size=2048).size == 2048


# -- arrays instead of per-glyph Python (issue 11): the scalar rules they replaced, as references ---------

_REF_SPACES = frozenset(" \t\u1680\u2000\u2001\u2002\u2003\u2004\u2005\u2006\u2008\u2009\u200a\u205f\u3000")


def _ref_is_cjk(c):
    o = ord(c)
    return (
        (0x2E80 <= o <= 0x9FFF and o != 0x3000)
        or 0xF900 <= o <= 0xFAFF
        or 0xFF00 <= o <= 0xFFEF
        or 0x20000 <= o <= 0x3FFFF
    )


def _ref_break_opportunities(t):
    """The character-by-character rules layout used before it went to arrays."""
    from glyphmask.layout import _HYPHENS, _NO_END, _NO_START

    out = []
    for k in range(1, len(t)):
        p, c = t[k - 1], t[k]
        if c in _REF_SPACES:
            continue
        if p in _REF_SPACES or p == "\u200b":
            out.append(k)
        elif p in _HYPHENS:
            if k >= 2 and t[k - 2].isalnum() and c.isalnum():
                out.append(k)
        elif (_ref_is_cjk(p) or _ref_is_cjk(c)) and c not in _NO_START and p not in _NO_END:
            out.append(k)
    return out


def _ref_wrap(ptext, cl, w, max_width):
    cw = np.concatenate(([0.0], np.cumsum(w)))

    def width(a, b):
        return float(cw[np.searchsorted(cl, b)] - cw[np.searchsorted(cl, a)])

    def rstrip(a, b):
        while b > a and ptext[b - 1] in _REF_SPACES:
            b -= 1
        return b

    starts = set(cl.tolist())
    bounds = [0] + [k for k in _ref_break_opportunities(ptext) if k in starts] + [len(ptext)]
    ranges, la = [], 0
    for a, b in zip(bounds[:-1], bounds[1:]):
        if a > la and width(la, rstrip(la, b)) > max_width + 1e-9:
            ranges.append((la, a))
            la = a
    ranges.append((la, len(ptext)))
    return ranges


_ALPHABET = "ab -\u00ad\u2010x1 \u3000\u4e2d\u6587\u3002\uff08\u300c\u3041\u200b\t\u2003\u0628"


@settings(max_examples=300, deadline=None)
@given(st.text(alphabet=_ALPHABET, max_size=40))
def test_break_opportunities_match_the_scalar_rules(t):
    from glyphmask.layout import _break_opportunities

    assert _break_opportunities(t).tolist() == _ref_break_opportunities(t)


@settings(max_examples=200, deadline=None)
@given(st.text(alphabet=_ALPHABET, min_size=1, max_size=60), st.floats(5, 200), st.floats(-3, 3))
def test_greedy_wrap_matches_the_scalar_loop(t, max_width, ls):
    from glyphmask.layout import _wrap

    g = shape(t, DEJAVU).glyphs
    cl = g["cluster"]
    cend = np.ones(len(g), dtype=bool)
    cend[:-1] = cl[1:] != cl[:-1]
    w = g["x_advance"] * 16 + ls * cend
    assert _wrap(t, cl, w, max_width) == _ref_wrap(t, cl, w, max_width)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(-1e6, 1e6), max_size=700))
def test_line_widths_sum_as_numpy_does(xs):
    from glyphmask.layout import _pairwise_sum

    a = np.array(xs, np.float64)
    assert _pairwise_sum(a, 0, a.size) == a.sum()


def test_layout_cache_keys_and_reports_the_variations_asked_for():
    inter = font_dir() / "InterVariable.ttf"
    a, b = Font(inter, variations={"wght": 400}), Font(inter, variations={"wght": 400.001})
    assert a.location == b.location  # the same normalized location (F2Dot14)
    la, lb = layout_text("same place", a, 20), layout_text("same place", b, 20)
    assert la.fonts[0].variations["wght"] == 400 and lb.fonts[0].variations["wght"] == 400.001
    assert np.array_equal(la.glyphs, lb.glyphs)


def test_layout_cache_bounded_by_bytes():
    import glyphmask.layout as L

    old = L._CACHE.max_bytes
    L._CACHE.resize(max_bytes=100_000, max_entries=L._CACHE.max_entries)
    try:
        for i in range(200):
            layout_text(f"bounded layout {i} " * 10, size=12)
        info = layout_cache_info()
        assert 0 < info["bytes"] <= 100_000 and info["entries"] < 200 and info["evictions"] > 0
    finally:
        L._CACHE.resize(max_bytes=old, max_entries=L._CACHE.max_entries)


def test_cancelled_layout_stops():
    from glyphmask.cancel import Cancelled, CancelToken

    t = CancelToken()
    t.cancel()
    with t, pytest.raises(Cancelled):
        layout_text("paragraph\n" * 50 + "never laid out before", size=12)


# -- the layout API that tools need: HarfBuzz's advances and offsets per glyph, three widths per line --------


def test_glyphs_carry_harfbuzz_advances_offsets_and_the_pen():
    lay = layout_text("AVo", size=32, letter_spacing=1.5, origin=(3, 40))
    sh = shape("AVo", DEJAVU).glyphs
    g = lay.glyphs
    assert g["x_advance"].tolist() == (sh["x_advance"] * 32).tolist()  # HarfBuzz's (kerned), no spacing
    assert g["y_advance"].tolist() == g["y_offset"].tolist() == g["x_offset"].tolist() == [0, 0, 0]
    assert g["x"].tolist() == pytest.approx([3, 3 + g["x_advance"][0] + 1.5, 3 + g["x_advance"][:2].sum() + 3])
    assert set(g["y"].tolist()) == {40.0}
    assert lay.lines[0].width == pytest.approx(g["x_advance"].sum() + 3 * 1.5)
    rec = lay.glyph_list()[2]
    assert (rec.font, rec.gid, rec.x, rec.cluster, rec.line, rec.x_advance) == (
        DEJAVU,
        DEJAVU.glyph_id("o"),
        g["x"][2],
        2,
        0,
        g["x_advance"][2],
    )


def test_mark_offsets_move_the_glyph_from_its_pen():
    deva = resolve_font("NotoSansDevanagari-Regular")
    text = "\u0915\u093f\u0930\u094d\u0915\u0947"  # marks and a reph: HarfBuzz gives offsets
    lay = layout_text(text, deva, size=40, origin=(5, 50))
    g = lay.glyphs
    assert np.any(g["x_offset"] != 0) or np.any(g["y_offset"] != 0)
    pen_x, pen_y = g["x"] - g["x_offset"], g["y"] + g["y_offset"]  # HarfBuzz's offsets are y up
    sh = shape(text, deva).glyphs
    assert sorted(g["x_offset"].tolist()) == sorted((sh["x_offset"] * 40).tolist())
    assert sorted(g["y_offset"].tolist()) == sorted((sh["y_offset"] * 40).tolist())
    np.testing.assert_allclose(np.diff(pen_x), g["x_advance"][:-1], rtol=0, atol=1e-9)  # pens advance by x_advance
    np.testing.assert_allclose(pen_x[0], 5, atol=1e-12)
    np.testing.assert_allclose(pen_y, 50, atol=1e-12)


def test_line_widths_with_and_without_trailing_spaces_and_ink():
    text = "ab   cd  "
    lay = layout_text(text, size=16, max_width=natural_width("ab  c") - 1, letter_spacing=0.5)
    first, last = lay.lines
    assert line_texts(lay) == ["ab", "cd"] and (first.end, first.end_with_spaces, last.end_with_spaces) == (2, 5, 9)
    assert first.width == first.visible_width == pytest.approx(natural_width("ab") + 2 * 0.5)
    assert first.advance_width == pytest.approx(natural_width("ab   ") + 5 * 0.5)
    assert last.advance_width == pytest.approx(natural_width("cd  ") + 4 * 0.5) and last.advance_width > last.width
    x0, y0, x1, y1 = first.ink_bounds
    assert first.ink_width == x1 - x0 and 0 < x0 < 2 and x1 < first.width
    assert lay.ink_bounds == (
        min(first.ink_bounds[0], last.ink_bounds[0]),
        first.ink_bounds[1],
        max(first.ink_bounds[2], last.ink_bounds[2]),
        last.ink_bounds[3],
    )
    blank = layout_text("a\n   \n\u0628 ", size=16, fallback=[ARABIC]).lines
    assert blank[1].ink_bounds is None and blank[1].ink_width == 0.0 and blank[1].width == 0.0
    assert blank[1].advance_width == pytest.approx(natural_width("   "))
    assert blank[2].advance_width == pytest.approx(blank[2].width + natural_width(" "))  # RTL line, trailing space
    one = layout_text("no wrap", size=16).lines[0]
    assert one.advance_width == one.width and one.end_with_spaces == one.end == 7


@pytest.mark.parametrize("direction", ["ttb", "btt", "TTB"])
def test_vertical_text_is_refused_everywhere_saying_so(direction):
    from glyphmask.text import render_text, text_coverage

    want = f"direction: got {direction!r}, expected None (guess), 'ltr' or 'rtl' (vertical text is not supported)"
    for call in (layout_text, shape, render_text, text_coverage):
        with pytest.raises(ValueError) as e:
            call("abc", direction=direction)
        assert str(e.value) == want, call
