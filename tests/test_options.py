"""glyphmask.options: TextOptions (checked once, normalised, hashable) and the keyword functions that take it."""

import numpy as np
import pytest

from glyphmask import layout_text, render_text, text_coverage
from glyphmask.font import default_font, font_dir, resolve_font
from glyphmask.options import CANVAS, COVERAGE, LAYOUT, PAINT, TextOptions


def test_equal_options_are_equal_keys():
    a = TextOptions(
        font="DejaVuSans",
        size=20,
        features={"tnum": True, "liga": False},
        color="#000",
        origin=[4, 22],
        fallback="NotoSansArabic-Regular",
    )
    b = TextOptions(
        font="dejavu sans",
        size=20.0,
        features={"liga": 0, "tnum": 1},
        color=(0, 0, 0, 255),
        origin=(4.0, 22.0),
        fallback=[resolve_font("NotoSansArabic-Regular")],
    )
    assert a == b and hash(a) == hash(b) and len({a, b}) == 1
    assert a.features == (("liga", 0), ("tnum", 1))
    assert a.color == (0.0, 0.0, 0.0, 1.0) and a.origin == (4.0, 22.0) and a.size == 20.0
    assert a.font is default_font() or a.font == default_font()
    assert a != b.replace(size=21) and a != a.replace(color="#001")
    assert a.layout_key == a.replace(color="#123", width=50).layout_key  # paint and canvas: not layout
    assert a.layout_key != a.replace(letter_spacing=1).layout_key


def test_the_checks_accept_their_own_output():
    a = TextOptions(
        size=12,
        features={"kern": False},
        color="#12345678",
        background="#fff",
        origin=(1, 2),
        max_width=100,
        fallback=["NotoSansArabic-Regular"],
        direction="RTL",
        script="arab",
    )
    again = TextOptions(**{n: getattr(a, n) for n in TextOptions.fields()})
    assert again == a and again.color == a.color and again.direction == "rtl" and again.script == "Arab"
    assert a.replace() is a and a.replace(size=12) == a


def test_groups_partition_the_fields():
    groups = [TextOptions.fields(g) for g in (LAYOUT, CANVAS, COVERAGE, PAINT)]
    assert sorted(sum(groups, ())) == sorted(TextOptions.fields())
    assert "color" in TextOptions.fields(PAINT) and "features" in TextOptions.fields(LAYOUT)


@pytest.mark.parametrize(
    "kw, message",
    [
        (dict(size=0), "size: got 0, expected a number of pixels per em, > 0 and <= 2048"),
        (dict(size="12"), "size: got '12', expected a number"),
        (dict(align="middle"), "align: got 'middle', expected one of 'left', 'center', 'right'"),
        (dict(width=0), "width: got 0, expected None or an integer in 1..16384"),
        (dict(padding=True), "padding: got True, expected an integer in 0..16384"),
        (dict(gamma=float("nan")), "gamma: got nan, expected a number in 0.1..10"),
        (dict(samples=32), "samples: got 32, expected one of 16, 64"),
        (dict(color="reddish"), "color: got 'reddish', expected a CSS colour: #rgb"),
        (dict(background=(1, 2)), "background: got (1, 2), expected a CSS colour: #rgb"),
        (dict(origin=(1, float("inf"))), "origin[1]: got inf, expected a finite number (px)"),
        (dict(origin=5), "origin: got 5, expected None or (x, y) in px"),
        (dict(max_width=-1), "max_width: got -1, expected None or a number of px > 0"),
        (dict(line_height=0), "line_height: got 0, expected a multiple of the font's line spacing"),
        (dict(letter_spacing=1e9), "letter_spacing: got 1000000000.0, expected a number of px, -10000..10000"),
        (dict(features={"liga": -1}), "features['liga']: got -1, expected True, False or an integer 0..65535"),
        (dict(direction="ttb"), "direction: got 'ttb', expected None (guess), 'ltr' or 'rtl'"),
        (dict(linear="yes"), "linear: got 'yes', expected True or False"),
    ],
)
def test_messages_name_field_value_and_what_is_allowed(kw, message):
    with pytest.raises(ValueError) as e:
        TextOptions(**kw)
    assert str(e.value).startswith(message)
    with pytest.raises(ValueError) as e2:  # the keyword functions say the same
        render_text("x", **kw)
    assert str(e2.value) == str(e.value)


def test_unknown_fonts_and_keywords():
    with pytest.raises(ValueError, match="font: 'NoSuchFont' is neither a font file nor a bundled font"):
        TextOptions(font="NoSuchFont")
    with pytest.raises(ValueError, match=r"fallback\[1\]: font: 'nope'"):
        TextOptions(fallback=["DejaVuSans", "nope"])
    with pytest.raises(TypeError, match="got an unexpected keyword argument 'colour'"):
        TextOptions(colour="#000")
    with pytest.raises(TypeError, match=r"layout_text\(\) got an unexpected keyword argument 'color'"):
        layout_text("x", color="#000")
    with pytest.raises(TypeError, match=r"text_coverage\(\) got an unexpected keyword argument 'background'"):
        text_coverage("x", background="#000")
    with pytest.raises(ValueError, match="options: got 'big', expected None or a TextOptions"):
        render_text("x", options="big")


KW = dict(
    font="DejaVuSans",
    size=17.5,
    color="#1a4d80c0",
    background="#fffff0",
    max_width=90,
    align="center",
    line_height=1.2,
    letter_spacing=0.25,
    padding=3,
    features={"liga": False},
    gamma=1.4,
    linear=True,
    fallback=["NotoSansArabic-Regular"],
)
TEXT = "Hello fi world مرحبا 0123"


@pytest.mark.parametrize("samples", [16, 64])
def test_keywords_and_options_give_the_same_pixels(samples):
    from glyphmask.text import clear_text_caches

    opts = TextOptions(samples=samples, **KW)
    a = render_text(TEXT, samples=samples, **KW).array
    clear_text_caches()  # each image drawn afresh, not replayed from the one before
    b = render_text(TEXT, options=opts).array
    clear_text_caches()
    c = render_text(TEXT, options=TextOptions(samples=samples), **{k: v for k, v in KW.items()}).array
    assert a.dtype == np.uint8 and a.shape == b.shape == c.shape
    assert np.array_equal(a, b) and np.array_equal(a, c)
    cov_kw = {k: v for k, v in KW.items() if k in TextOptions.fields(LAYOUT, CANVAS, COVERAGE)}
    assert np.array_equal(text_coverage(TEXT, samples=samples, **cov_kw), text_coverage(TEXT, options=opts))
    lay = layout_text(TEXT, options=opts)  # a full TextOptions: layout_text reads its layout part
    assert lay is layout_text(TEXT, **{k: v for k, v in KW.items() if k in TextOptions.fields(LAYOUT)})


def test_keywords_override_the_options():
    base = TextOptions(size=30, color="#f00", background="#fff")
    a = render_text("Ag", options=base, size=12, color="#00f").array
    b = render_text("Ag", size=12, color="#00f", background="#fff").array
    assert np.array_equal(a, b)
    # font and size given positionally override too; left out, the options' are kept
    assert render_text("Ag", None, options=base).height == render_text("Ag", size=30).height
    inter = font_dir() / "InterVariable.ttf"
    assert layout_text("Ag", inter, options=base).fonts[0].path == str(inter)


def test_unhashable_keywords_still_replay_one_plan():
    from glyphmask import text as T

    render_text("memo check", features={"liga": False}, origin=[2, 12])
    n = len(T._PLANS)
    render_text("memo check", features={"liga": False}, origin=[2, 12])
    assert len(T._PLANS) == n  # keyed by (text, TextOptions, cache): found, not stored again


def test_signatures_list_every_keyword():
    import inspect

    params = inspect.signature(render_text).parameters
    assert set(TextOptions.fields()) <= set(params) and "options" in params and "cache" in params
    assert set(inspect.signature(layout_text).parameters) == {"text", "options", *TextOptions.fields(LAYOUT)}
