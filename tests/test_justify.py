"""Layout for labels: align="justify", max_lines with an ellipsis, fit_size (the largest size in a box)."""

import pytest

import glyphmask as gm
from glyphmask.layout import ELLIPSIS

TEXT = "The quick brown fox jumps over the lazy dog, again and again and again"
ARABIC = "مرحبا بالعالم مرحبا بالعالم مرحبا بالعالم"


def _ends(lay, ln):
    """(left of the line's first glyph's pen, right of its last advance) in drawing order."""
    g = lay.glyphs[ln.glyph_start : ln.glyph_end]
    return float(g["x"][0] - g["x_offset"][0]), float(g["x"][-1] - g["x_offset"][-1] + g["x_advance"][-1])


@pytest.mark.parametrize(
    "text,font", [(TEXT, "DejaVuSans"), (TEXT, "InterVariable"), (ARABIC, "NotoSansArabic-Regular")]
)
def test_justified_lines_fill_the_width_but_the_last(text, font):
    w = 160
    lay = gm.layout_text(text, font=font, size=16, max_width=w, align="justify", origin=(10, 20))
    plain = gm.layout_text(text, font=font, size=16, max_width=w, origin=(10, 20))
    assert len(lay.lines) == len(plain.lines) >= 2
    for ln, pl in zip(lay.lines[:-1], plain.lines):
        assert ln.x == 10 and ln.width == w and _ends(lay, ln) == pytest.approx((10, 10 + w), abs=1e-6)
        spaces = [i for i in range(ln.start, ln.end) if text[i] == " "]
        assert len(spaces) >= 1 and (ln.start, ln.end) == (pl.start, pl.end)  # the same lines, wider gaps
    last = lay.lines[-1]
    assert last.width == plain.lines[-1].width and last.x == 10  # the last line is not stretched


def test_lines_ending_in_a_break_are_not_stretched_and_the_container_is_the_widest_line():
    lay = gm.layout_text("a b c\nthe widest line of all\nx y z w v u t s", size=16, align="justify")
    plain = gm.layout_text("a b c\nthe widest line of all\nx y z w v u t s", size=16)
    assert [ln.width for ln in lay.lines] == [ln.width for ln in plain.lines]
    wrapped = gm.layout_text("one two three four", size=16, align="justify", max_width=90)
    assert wrapped.lines[0].width == 90 and len(wrapped.lines) == 2


def test_a_line_without_word_spaces_is_left_as_it_is():
    lay = gm.layout_text("Supercalifragilistic is long", size=16, max_width=60, align="justify")
    plain = gm.layout_text("Supercalifragilistic is long", size=16, max_width=60)
    assert lay.lines[0].width == plain.lines[0].width > 60  # one word, wider than the box: nothing to share


def _naive_cut(text, max_lines, **kw):
    """The longest cluster-boundary start of text that, ellipsised, takes at most max_lines lines (linear)."""
    best = None
    for c in range(len(text) + 1):
        t = text[:c].rstrip(" ") + ELLIPSIS
        if len(gm.layout_text(t, **kw).lines) <= max_lines:
            best = t
    return best


@pytest.mark.parametrize("max_lines", [1, 2, 3])
@pytest.mark.parametrize("width", [90, 150])
def test_max_lines_cuts_with_an_ellipsis_as_late_as_fits(max_lines, width):
    kw = dict(size=16, max_width=width)
    lay = gm.layout_text(TEXT, max_lines=max_lines, **kw)
    assert len(lay.lines) == max_lines and lay.text.endswith(ELLIPSIS) and lay.missing == ()
    assert all(ln.width <= width for ln in lay.lines)
    assert lay.text == _naive_cut(TEXT, max_lines, **kw)
    img = gm.render_text(TEXT, max_lines=max_lines, **kw)
    assert img.array.shape[0] < gm.render_text(TEXT, **kw).array.shape[0]


def test_max_lines_without_wrapping_and_when_it_fits():
    assert gm.layout_text("a\nb\nc", size=16, max_lines=2).text == "a\nb" + ELLIPSIS
    assert gm.layout_text("a\nb", size=16, max_lines=2).text == "a\nb"  # fits: untouched
    with pytest.raises(ValueError, match=r"max_lines: got 0, expected None or an integer in 1..1000000"):
        gm.layout_text("a", max_lines=0)


@pytest.mark.parametrize(
    "text,box,kw", [("Hello", (100, 40), {}), (TEXT, (200, 80), {"max_width": 200}), ("Hi\nthere", (50, 200), {})]
)
def test_fit_size_is_the_largest_that_fits(text, box, kw):
    s = gm.fit_size(text, *box, **kw)

    def fits(size):
        b = gm.layout_text(text, size=size, **kw).bounds
        return b[2] - b[0] <= box[0] and b[3] - b[1] <= box[1]

    assert fits(s) and not fits(s + 1 / 64) and s * 64 == int(s * 64)
    assert gm.fit_size(text, *box, max_size=5, **kw) == 5.0


def test_fit_size_refuses_what_cannot_fit():
    with pytest.raises(ValueError, match=r"text: got 'Hello', expected text that fits 2 x 40 px at min_size 1"):
        gm.fit_size("Hello", 2, 40)
    with pytest.raises(ValueError, match=r"width: got 0"):
        gm.fit_size("Hello", 0, 40)


def test_cli_justify_and_max_lines(tmp_path):
    from glyphmask.cli import main

    out = tmp_path / "j.png"
    args = ["text", TEXT, "--max-width", "150", "--align", "justify", "--max-lines", "2", "-o", str(out)]
    assert main(args) == 0
    from PIL import Image

    assert main(args[:-4] + ["-o", str(tmp_path / "all.png")]) == 0
    with Image.open(out) as cut, Image.open(tmp_path / "all.png") as full:
        assert cut.height < full.height
