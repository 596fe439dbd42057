"""glyphmask/color.py: every accepted colour form, and every rejected one with its message."""

import math

import numpy as np
import pytest

from glyphmask.color import NAMED_COLORS, parse_color

ALLOWED = (
    "expected a CSS colour: #rgb, #rgba, #rrggbb, #rrggbbaa, a name (red, transparent, ...), rgb(r, g, b[, a]), "
    "rgb(r g b [/ a]), hsl(h, s%, l%[, a]) or hsl(h s% l% [/ a]), or (r, g, b[, a]) with integers 0..255 "
    "or floats 0..1"
)


def test_every_hex_length_and_case():
    """Digits are channels in order (one digit doubled, two as they are), alpha last and optional (opaque);
    upper and lower case alike, whitespace around the string ignored."""
    rng = np.random.default_rng(0)
    for _ in range(50):
        r, g, b, a = (int(v) for v in rng.integers(0, 256, 4))
        want = (r / 255, g / 255, b / 255, a / 255)
        assert parse_color(f"#{r:02x}{g:02x}{b:02x}{a:02x}") == want
        assert parse_color(f"#{r:02X}{g:02X}{b:02X}") == want[:3] + (1.0,)
        r, g, b, a = (v // 17 for v in (r, g, b, a))  # one hex digit each
        short = (17 * r / 255, 17 * g / 255, 17 * b / 255, 17 * a / 255)
        assert parse_color(f"#{r:x}{g:x}{b:x}{a:x}") == short
        assert parse_color(f"  #{r:X}{g:x}{b:X}\t\n") == short[:3] + (1.0,)
    assert parse_color("#f80") == (1.0, 0x88 / 255, 0.0, 1.0)
    assert parse_color("#FFFFFF00") == (1.0, 1.0, 1.0, 0.0)


@pytest.mark.parametrize(
    "value",
    [
        (170, 187, 204),
        [170, 187, 204],
        (170, 187, 204, 255),
        (170, 187, 204, 1.0),
        (np.int64(170), np.uint8(187), 204),
        np.array([170, 187, 204]),
        (170 / 255, 187 / 255, 204 / 255),
        (np.float32(170 / 255), 187 / 255, 204 / 255, 255),
    ],
)
def test_tuples_are_integers_0_to_255_and_floats_0_to_1(value):
    """Pillow's integer tuples, fractions as floats, alpha of either kind: all the opaque #abc."""
    got = parse_color(value)
    assert got == pytest.approx(parse_color("#abc")) and got[3] == 1.0
    assert all(isinstance(v, float) for v in got)


def test_alpha_forms_agree():
    """Alpha 0..255 as an integer (Pillow), 0..1 as a float, and hex alpha: one colour at every level."""
    for a in range(256):
        want = parse_color(f"#010203{a:02x}")
        assert parse_color((1, 2, 3, a)) == want == parse_color((1, 2, 3, a / 255))
        assert parse_color(f"rgb(1 2 3 / {a / 255!r})") == want
    assert parse_color((0, 0, 0, 0)) == (0.0, 0.0, 0.0, 0.0)
    assert parse_color((255, 0, 0, 128)) == (1.0, 0.0, 0.0, 128 / 255)  # Pillow's half-transparent red
    assert parse_color((255, 255, 255, 0.5))[3] == 0.5
    assert parse_color((255, 0, 0, 1))[3] == 1 / 255  # an integer: Pillow's meaning, not opaque


def test_pillow_reads_the_tuples_alike():
    """Pillow draws an integer RGBA tuple with the alpha glyphmask reads from it."""
    from PIL import Image

    for rgba in [(255, 0, 0, 128), (10, 20, 30, 1), (0, 255, 0)]:
        px = Image.new("RGBA", (1, 1), rgba).getpixel((0, 0))
        assert tuple(round(c * 255) for c in parse_color(rgba)) == tuple(px)


def test_the_css_names_are_pillows():
    """The 148 CSS Color 4 names, each what Pillow's ImageColor gives it; any case; transparent apart."""
    from PIL import ImageColor

    assert len(NAMED_COLORS) == 148 and set(NAMED_COLORS) == set(ImageColor.colormap)
    for name in NAMED_COLORS:
        want = tuple(c / 255 for c in ImageColor.getrgb(name)) + (1.0,)
        assert parse_color(name) == want == parse_color(name.upper()) == parse_color(f" {name.title()} ")
    assert parse_color("transparent") == (0.0, 0.0, 0.0, 0.0)
    assert parse_color("rebeccapurple") == parse_color("#639")


@pytest.mark.parametrize(
    "text,want",
    [
        ("rgb(255, 0, 0)", (255, 0, 0, 255)),
        ("rgb(255,128,0)", (255, 128, 0, 255)),
        ("rgba(255, 128, 0, 0.5)", (255, 128, 0, 128)),
        ("rgb(255 128 0 / 50%)", (255, 128, 0, 128)),
        ("RGBA( 100% 50% 0% )", (255, 128, 0, 255)),
        ("rgb(100%, 0%, 0%, 25%)", (255, 0, 0, 64)),
        ("rgb(12.75 0 0)", (13, 0, 0, 255)),
        ("hsl(0, 100%, 50%)", (255, 0, 0, 255)),
        ("hsl(120 100% 25%)", (0, 128, 0, 255)),
        ("hsla(240deg, 100%, 50%, .2)", (0, 0, 255, 51)),
        ("hsl(0.5turn 100% 50% / 40%)", (0, 255, 255, 102)),
        ("hsl(3.14159265rad 100% 50%)", (0, 255, 255, 255)),
        ("hsl(200grad 100% 50%)", (0, 255, 255, 255)),
        ("hsl(-120 100% 50%)", (0, 0, 255, 255)),
        ("hsl(480, 100%, 50%)", (0, 255, 0, 255)),
        ("hsl(0 0% 100%)", (255, 255, 255, 255)),
    ],
)
def test_css_functions(text, want):
    """Comma and space syntax, percentages, alpha as a number or a percentage, hue units; as Pillow's
    ImageColor reads the forms it knows (it takes no alpha in hsl() and no space syntax)."""
    from PIL import ImageColor

    got = parse_color(text)
    assert tuple(round(c * 255) for c in got) == want
    try:
        pil = ImageColor.getcolor(text, "RGBA")
    except ValueError:
        return
    assert all(abs(a - b) <= 1 for a, b in zip(pil, want)), pil


@pytest.mark.parametrize(
    "text",
    [
        "rgb(256, 0, 0)",
        "rgb(-1, 0, 0)",
        "rgb(1, 2)",
        "rgb(1, 2, 3, 4, 5)",
        "rgb(1 2 3 4)",
        "rgb(1, 2, 3 / 0.5)",
        "rgb(1 2 3 / 2)",
        "rgb(1 2 3 / 101%)",
        "rgb(1 2 3 /)",
        "rgb(a, b, c)",
        "rgb(1e999, 0, 0)",
        "rgb(101%, 0%, 0%)",
        "hsl(0, 100, 50)",
        "hsl(0 100% 150%)",
        "hsl(0px 100% 50%)",
        "hsl(nan 100% 50%)",
    ],
)
def test_bad_css_functions_say_the_function_form(text):
    with pytest.raises(ValueError) as e:
        parse_color(text, "stroke_color")
    msg = str(e.value)
    assert msg.startswith(f"stroke_color: got {text!r}, expected {text[:3].lower()}(")
    assert "0%..100%" in msg


@pytest.mark.parametrize(
    "value,expected",
    [
        ((256, 0, 0), "r in 0..255 as an integer (or 0..1 as a float)"),
        ((0, 0, 0, 300), "alpha in 0..255 as an integer (or 0..1 as a float)"),
        ((0, 0, 0, -1), "alpha in 0..255 as an integer (or 0..1 as a float)"),
        ((0, 1.5, 0.0), "r, g and b all integers 0..255 or all floats 0..1 (Pillow's tuples are integers)"),
        ((1.0, 0.5, 2.0), "b in 0..1 as a float (or 0..255 as an integer, as in Pillow)"),
        ((255.0, 0.0, 0.0), "r in 0..1 as a float (or 0..255 as an integer, as in Pillow)"),
        ((0, 0, 0, 1.5), "alpha in 0..1 as a float (or 0..255 as an integer, as in Pillow)"),
        ((255, 0.0, 0), "r, g and b all integers 0..255 or all floats 0..1 (Pillow's tuples are integers)"),
    ],
)
def test_tuple_ranges_name_the_channel(value, expected):
    with pytest.raises(ValueError) as e:
        parse_color(value, "fill")
    assert str(e.value) == f"fill: got {value!r}, expected {expected}"


@pytest.mark.parametrize(
    "value",
    [
        "redd",
        "",
        "#",
        "fff",
        "##fff",
        "#ff",
        "#fffff",
        "#fffffff",
        "#fffffffff",
        "#ggg",
        "#12 34 56",
        "# fff",
        "#fff;",
        "#0x12ab",
        "rgb[1, 2, 3]",
        "cmyk(1, 2, 3, 4)",
        "rgb(1, 2, 3",
        "#ffff\u0660",
        "rgb(\u0661, 2, 3)",
    ],
)
def test_bad_strings_name_the_field_the_value_and_the_forms(value):
    with pytest.raises(ValueError) as e:
        parse_color(value, "background")
    assert str(e.value) == f"background: got {value!r}, {ALLOWED}"


@pytest.mark.parametrize(
    "value",
    [
        None,
        0xFF0000,
        1.5,
        b"#fff",
        {"r": 1},
        (1, 2),
        (1, 2, 3, 4, 5),
        [],
        b"#fff",
        {1, 2, 3},
        (math.nan, 0, 0),
        (0, math.inf, 0),
        (0, 0, -math.inf),
        (True, 0, 0),
        (0, False, 0),
        ("255", 0, 0),
        (None, 0, 0),
        ((1,), 0, 0),
        (0, 0, 0, math.nan),
        (0, 0, 0, True),
        (0, 0, 0, "1"),
        (0, 0, 0, None),
    ],
)
def test_bad_values_name_the_field_the_value_and_the_forms(value):
    with pytest.raises(ValueError) as e:
        parse_color(value)
    assert str(e.value) == f"color: got {value!r}, {ALLOWED}"


def test_long_values_are_shown_shortened():
    value = "#" + "f" * 200
    with pytest.raises(ValueError) as e:
        parse_color(value)
    shown = repr(value)[:77] + "..."
    assert str(e.value) == f"color: got {shown}, {ALLOWED}"
    with pytest.raises(ValueError, match=r"^color: got \[1, 1, 1, 1, 1,.*\.\.\., expected "):
        parse_color([1] * 100)
