"""glyphmask.pillow: Pillow's text calls (ImageDraw.Draw.text / textbbox / textlength) against Pillow itself."""

import numpy as np
import pytest
from PIL import Image, ImageDraw, ImageFont

import glyphmask as gm
from glyphmask import pillow

TEXTS = {
    "DejaVuSans.ttf": ["Hello", "Wavy, jumpy AVA", "gj, f"],
    "InterVariable.ttf": ["Hello", "Wavy, jumpy AVA"],
    "Cantarell-Regular.otf": ["Hello", "gj, f"],
}
ANCHORS = [h + v for h in "lmr" for v in "atmsbd"]


def _pil(fn, size):
    return ImageFont.truetype(str(gm.font_dir() / fn), size)


def test_textbbox_and_textlength_are_pillows():
    """The same calls, the same FreeTypeFont: Pillow's hinted whole-pixel boxes against glyphmask's exact ones
    (as tests/test_text.py's text_bbox test: within 1 px for 95% of the edges, 1.8 px for all)."""
    draw = ImageDraw.Draw(Image.new("RGB", (1, 1)))
    ours = pillow.Draw(np.zeros((1, 1, 3), np.uint8))
    errs = []
    for fn, texts in TEXTS.items():
        for size in (16, 24, 40):
            font = _pil(fn, size)
            for t in texts:
                # Pillow sums advances in 26.6 fixed point (each within 1/128 px)
                assert abs(ours.textlength(t, font=font) - draw.textlength(t, font=font)) <= len(t) / 128
                for a in ANCHORS:
                    want = draw.textbbox((50.5, 60), t, font=font, anchor=a)
                    errs.append(np.abs(np.array(ours.textbbox((50.5, 60), t, font=font, anchor=a)) - want))
    errs = np.concatenate(errs)
    assert (errs <= 1).mean() >= 0.95 and errs.max() <= 1.8, ((errs <= 1).mean(), errs.max())


@pytest.mark.parametrize("spacing", [4, 0, 10])
@pytest.mark.parametrize("align", ["left", "center", "right"])
def test_multiline_spacing_and_align_are_pillows(spacing, align):
    draw = ImageDraw.Draw(Image.new("RGB", (1, 1)))
    for size in (16, 30):
        font = _pil("DejaVuSans.ttf", size)
        for anchor in ("la", "ls", "ms", "rd"):
            text = "Wide first line\nnarrow\nmid line"
            want = draw.multiline_textbbox((100, 50), text, font=font, anchor=anchor, spacing=spacing, align=align)
            got = pillow.textbbox((100, 50), text, font=font, anchor=anchor, spacing=spacing, align=align)
            tol = 1.0 if anchor[1] == "s" else 2.0  # + Pillow's whole-pixel ascender (as test_text.py)
            assert np.abs(np.array(got) - want).max() <= tol, (size, anchor, got, want)


@pytest.mark.parametrize("anchor", ["la", "mm", "rs"])
def test_text_draws_where_pillow_draws(anchor):
    font = _pil("DejaVuSans.ttf", 24)
    theirs, ours = Image.new("L", (240, 90)), Image.new("L", (240, 90))
    kw = dict(fill=255, font=font, anchor=anchor, stroke_width=2, stroke_fill=128)
    ImageDraw.Draw(theirs).text((120, 45), "Sphinx\nof quartz", **kw)
    pillow.Draw(ours).text((120, 45), "Sphinx\nof quartz", **kw)

    def box(im):
        r, c = np.nonzero(np.asarray(im) > 100)
        return np.array([c.min(), r.min(), c.max(), r.max()])

    assert np.abs(box(theirs) - box(ours)).max() <= 2, (box(theirs), box(ours))
    a = np.asarray(ours)
    assert a.max() == 255 and (a == 128).sum() > 50  # the fill over a stroke in stroke_fill


def test_defaults_are_pillows_white_text_and_variation():
    im = np.zeros((30, 80, 4), np.uint8)
    pillow.text(im, (2, 2), "Hi", font_size=20)  # fill None: white, as Pillow
    assert (im[..., :3][im[..., 3] == 255] == 255).all() and (im[..., 3] == 255).any()
    font = _pil("InterVariable.ttf", 30)
    bold = pillow.textlength("Bold", font=font, variation={"wght": 800})
    font.set_variation_by_axes([800, 14])
    assert bold == pytest.approx(ImageDraw.Draw(Image.new("L", (1, 1))).textlength("Bold", font=font), abs=0.1)


def test_refuses_what_it_cannot_read_by_name():
    with pytest.raises(ValueError, match=r"font: got .*expected a FreeTypeFont \(ImageFont.truetype\)"):
        pillow.textbbox((0, 0), "x", font=ImageFont.load_default_imagefont())
    with pytest.raises(ValueError, match=r"fill: got 300, expected an integer in 0..255"):
        pillow.text(np.zeros((4, 4, 3), np.uint8), (0, 0), "x", fill=300)
