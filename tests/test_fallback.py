"""Fallback to the bundled fonts by default (library, CLI): no silent tofu."""

import numpy as np
import pytest

import glyphmask as gm
from glyphmask.cli import main
from glyphmask.font import bundled_fallback, emoji_font, resolve_font

PARTY = "Party \U0001f389"


def test_the_default_chain_is_the_bundled_fonts_emoji_first():
    chain = bundled_fallback()
    assert chain[0] is emoji_font() and len(chain) == len(gm.list_fonts())
    opts = gm.TextOptions(font="DejaVuSans")
    assert opts.fallback == chain and opts.fonts.count(resolve_font("DejaVuSans")) == 1  # the primary once
    assert gm.TextOptions(fallback=None).fallback == gm.TextOptions(fallback=[]).fallback == ()


def test_emoji_falls_back_in_colour_by_default():
    lay = gm.layout_text(PARTY, size=24)
    assert lay.missing == () and lay.fonts[int(lay.glyphs["font"][-1])] is emoji_font()
    img = gm.render_text(PARTY, size=24).array
    rgb = img[..., :3].astype(int)
    assert (np.abs(rgb - rgb.mean(axis=-1, keepdims=True)).max(axis=-1)[img[..., 3] > 200] > 40).any()  # colour
    off = gm.layout_text(PARTY, size=24, fallback=None)
    assert off.missing == (0x1F389,) and gm.layout_text(PARTY, size=24, fallback=[]).missing == (0x1F389,)
    assert gm.shape(PARTY).missing == () and gm.shape(PARTY, fallback=None).missing == (0x1F389,)


def test_a_font_without_latin_falls_back_to_a_bundled_text_font():
    lay = gm.layout_text("linethree", font="NotoSansArabic-Regular", size=20)
    assert lay.missing == () and {lay.fonts[int(f)].family for f in lay.glyphs["font"]} == {"Cantarell"}
    assert gm.text_length("line", font="NotoSansArabic-Regular", size=20) == pytest.approx(
        gm.text_length("line", font="Cantarell-Regular", size=20)
    )


def test_cli_reports_missing_glyphs_on_stderr(tmp_path, capsys):
    out = str(tmp_path / "t.png")
    assert main(["text", PARTY, "-o", out]) == 0
    assert "no glyph" not in capsys.readouterr().err
    assert main(["text", "Hi \u4e2d", "-o", out]) == 0  # no bundled font has CJK
    err = capsys.readouterr().err
    assert "warning: no glyph for '\u4e2d' (U+4E2D) in DejaVu Sans, Noto Color Emoji" in err and "boxes" in err
    assert main(["text", PARTY, "--fallback", "none", "-o", out]) == 0
    assert "(U+1F389) in DejaVu Sans; drawn as boxes" in capsys.readouterr().err


# -- scene text items: fallback and anchor ------------------------------------------------------------


def _text_scene(**item):
    return {"width": 120, "height": 40, "items": [{"type": "text", "text": "line three", "size": 16, **item}]}


def test_scene_text_falls_back_by_default_and_takes_fallback():
    sc = gm.Scene.from_json(_text_scene(font="NotoSansArabic-Regular"))
    it = sc.items[0]
    assert it.layout().missing == () and [f.family for f in it.svg_fonts()] == ["Noto Sans Arabic", "Cantarell"]
    assert sorted(sc.font_files()) == sorted(
        str(gm.font_dir() / f) for f in ("NotoSansArabic-Regular.ttf", "Cantarell-Regular.otf")
    )
    assert 'font-family="Noto Sans Arabic, Cantarell"' in sc.to_svg()
    off = gm.Scene.from_json(_text_scene(font="NotoSansArabic-Regular", fallback=[]))
    assert len(off.items[0].layout().missing) == 7 and off.items[0].to_json()["fallback"] == []
    named = gm.Scene.from_json(_text_scene(font="NotoSansArabic-Regular", fallback=["InterVariable"]))
    assert [f.family for f in named.items[0].svg_fonts()] == ["Noto Sans Arabic", "Inter"]
    again = gm.Scene.from_json(named.to_json()).items[0]
    assert [f.family for f in again.svg_fonts()] == ["Noto Sans Arabic", "Inter"]
    assert gm.Scene.from_json(_text_scene(fallback=None)).items[0].fallback == ()  # null: none


def test_scene_colour_glyphs_fall_back_and_draw_in_colour():
    sc = gm.Scene.from_json(_text_scene(text=PARTY))
    assert sc.items[0].has_colour and not sc.items[0].layout().missing
    img = gm.render_scene(sc).array.astype(int)
    assert ((img[..., :3].max(-1) - img[..., :3].min(-1)) > 80).sum() > 20  # the emoji in its colours


@pytest.mark.parametrize(
    "item,match",
    [
        (
            {"fallback": "DejaVuSans"},
            r'items\[0\]\.fallback: got "DejaVuSans", expected a list of at most 16 bundled font',
        ),
        ({"fallback": ["nope"]}, r"items\[0\]\.fallback\[0\]: font: 'nope' is neither"),
        ({"fallback": [3]}, r"items\[0\]\.fallback\[0\]: got 3, expected a bundled font name"),
        ({"anchor": "zz"}, r"items\[0\]\.anchor: got 'zz'"),
    ],
)
def test_scene_text_refuses_bad_fallback_and_anchor_by_name(item, match):
    with pytest.raises(gm.SceneError, match=match):
        gm.Scene.from_json(_text_scene(**item))


@pytest.mark.parametrize("anchor", ["la", "mm", "rs", "md"])
def test_scene_text_anchor_places_that_point_at_at(anchor):
    it = gm.Scene.from_json(_text_scene(at=[60, 20], anchor=anchor)).items[0]
    assert gm.anchor_point(it.layout(), anchor) == pytest.approx((60, 20), abs=1e-9)
    img = gm.render_scene(_text_scene(at=[60, 20], anchor=anchor, color="#fff"))
    ref = np.zeros((40, 120, 4), np.uint8)
    gm.draw_text(ref, (60, 20), "line three", size=16, color="#fff", anchor=anchor)
    assert np.abs(img.array[..., 3].astype(int) - ref[..., 3]).max() <= 2  # where draw_text draws it


def test_scene_cli_reports_missing_glyphs(tmp_path, capsys):
    import json

    p = tmp_path / "s.json"
    p.write_text(json.dumps(_text_scene(text="Hi \u4e2d")))
    assert main(["scene", str(p), "-o", str(tmp_path / "s.png")]) == 0
    assert "items[0].text: no glyph for '\u4e2d' (U+4E2D); drawn as boxes" in capsys.readouterr().err


def test_kernels_reading_per_font_tables_compile_one_signature():
    """Layout and the atlas look-up read per-font tables (ink boxes, atlas slots) gathered per glyph
    (fonttables.by_font): chains of 1, 2 and 3 fonts, plain and colour glyphs, reach the kernels already
    compiled. A tuple of the tables compiled each kernel again per length of chain (on the path of a first
    emoji request)."""
    from glyphmask.kernels.window import instance_rows
    from glyphmask.layout import _place

    emoji = emoji_font()
    gm.render_text("Hi", size=20, fallback=[])  # the warm-up: one font
    gm.layout_text("Hi\nthere", size=20, fallback=[])  # two paragraphs: glyphs concatenated
    before = instance_rows.signatures[:], _place.signatures[:]
    gm.render_text("\U0001f600", size=20, fallback=[emoji])  # the emoji font only
    gm.render_text("Hi \U0001f600\nthere", size=20, fallback=[emoji])
    gm.render_text("Hi \u0645\u0631\u062d\u0628\u0627 \U0001f600", size=20, fallback=["NotoSansArabic-Regular", emoji])
    gm.render_text("Hi", size=20)  # the bundled chain
    assert (instance_rows.signatures, _place.signatures) == before
