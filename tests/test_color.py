"""glyphmask/color.py: every accepted colour form, and every rejected one with its message."""

import math

import numpy as np
import pytest

from glyphmask.color import parse_color

ALLOWED = "expected #rgb, #rgba, #rrggbb, #rrggbbaa or (r, g, b[, a]) with 0..255 channels and alpha in 0..1"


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
        (170, 187, 204, 1),
        (170, 187, 204, 1.0),
        [170.0, 187.0, 204.0, 1],
        (np.float64(170), 187, 204.0),
    ],
)
def test_tuples_and_lists_are_0_to_255_channels_and_0_to_1_alpha(value):
    """Integer-valued channels (int or float), alpha absent or 1 or 1.0: all the opaque #abc."""
    got = parse_color(value)
    assert got == parse_color("#abc") == (170 / 255, 187 / 255, 204 / 255, 1.0)
    assert all(isinstance(v, float) for v in got)


def test_alpha_forms_agree():
    """Alpha 0..1 in a tuple is the same colour as alpha 0..255 in hex, at every hex alpha."""
    for a in range(256):
        assert parse_color((1, 2, 3, a / 255)) == parse_color(f"#010203{a:02x}")
    assert parse_color((0, 0, 0, 0)) == (0.0, 0.0, 0.0, 0.0)
    assert parse_color((255, 255, 255, 0.5))[3] == 0.5


@pytest.mark.parametrize(
    "value",
    [
        "red",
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
        "rgb(1, 2, 3)",
        "#ffff\u0660",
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
        "#fff".encode(),
        {1, 2, 3},
        (256, 0, 0),
        (-1, 0, 0),
        (0, 0, 1.5),
        (0, 0, 254.999),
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


@pytest.mark.parametrize("alpha", [255, 128, 2, 1.0001, -0.5, -1, math.inf])
def test_alpha_outside_0_to_1_says_where_0_to_255_goes(alpha):
    with pytest.raises(ValueError) as e:
        parse_color((10, 20, 30, alpha), "items[3].color")
    if math.isinf(alpha):  # not a finite number at all: the general message
        assert str(e.value) == f"items[3].color: got {(10, 20, 30, alpha)!r}, {ALLOWED}"
    else:
        assert str(e.value) == (
            f"items[3].color: got {(10, 20, 30, alpha)!r}, expected alpha as a number in 0..1 "
            "(0..255 only in hex: #rrggbbaa)"
        )


def test_long_values_are_shown_shortened():
    value = "#" + "f" * 200
    with pytest.raises(ValueError) as e:
        parse_color(value)
    shown = repr(value)[:77] + "..."
    assert str(e.value) == f"color: got {shown}, {ALLOWED}"
    with pytest.raises(ValueError, match=r"^color: got \[1, 1, 1, 1, 1,.*\.\.\., expected "):
        parse_color([1] * 100)
