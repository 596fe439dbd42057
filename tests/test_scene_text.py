"""Text items in scenes: validation, drawing through the glyph cache, SVG export for resvg."""

import numpy as np
import pytest

import glyphmask as gm
from glyphmask.scene import Scene, SceneError, render_scene


def scene(*items, **kw):
    return {"width": 160, "height": 50, "background": "#ffffff", "items": list(items), **kw}


def test_text_item_matches_render_text():
    item = {"type": "text", "text": "Scene text", "size": 18, "at": [4.5, 30.25], "color": "#224466"}
    img = render_scene(scene(item)).array.astype(int)
    ref = gm.render_text(
        "Scene text", size=18, width=160, height=50, origin=(4.5, 30.25), color="#224466", background="#fff"
    ).array.astype(int)
    assert np.abs(img - ref).max() <= 1  # float canvas vs lookup table rounding


@pytest.mark.parametrize("samples", [16, 64])
def test_text_item_composites_in_order_with_shapes(samples):
    items = [
        {"type": "triangle", "points": [[0, 0], [160, 0], [0, 50]], "color": "#ff0000"},
        {"type": "text", "text": "over", "size": 30, "at": [10, 35], "color": "#0000ff"},
    ]
    a = render_scene(scene(*items, samples=samples)).array
    blue = (a[:, :, 2] > 200) & (a[:, :, 0] < 50)
    assert blue.sum() > 50  # text drawn over the red triangle


def test_text_item_defaults_wrap_and_fonts():
    sc = Scene.from_json(
        scene(
            {
                "type": "text",
                "text": "wrap these words please",
                "font": "cantarell",
                "size": 14,
                "at": [2, 14],
                "max_width": 70,
                "align": "center",
            }
        )
    )
    it = sc.items[0]
    assert len(it.layout().lines) >= 3
    assert sc.font_files()[0].endswith("Cantarell-Regular.otf")
    svg = sc.to_svg()
    assert svg.count("<tspan") == len(it.layout().lines) and 'font-family="Cantarell"' in svg
    assert Scene.from_json(sc.to_json()).to_json() == sc.to_json()


def test_text_item_svg_escapes_markup():
    svg = Scene.from_json(scene({"type": "text", "text": 'a<b & "c"', "at": [1, 20]})).to_svg()
    assert "a&lt;b &amp;" in svg


@pytest.mark.parametrize(
    "item,match",
    [
        ({"type": "text"}, r"items\[0\]\.text: got null, expected a string"),
        ({"type": "text", "text": "x", "font": "NoSuchFont"}, r"items\[0\]\.font: font: 'NoSuchFont' is neither"),
        (
            {"type": "text", "text": "x", "font": "/etc/passwd"},
            r"items\[0\]\.font: got \"/etc/passwd\", expected a bundled font name",
        ),
        ({"type": "text", "text": "x", "size": 0}, r"items\[0\]\.size"),
        ({"type": "text", "text": "x", "at": [1, float("nan")]}, r"items\[0\]\.at"),
        ({"type": "text", "text": "x", "align": "middle"}, r"items\[0\]\.align"),
        ({"type": "text", "text": "x", "colour": "#000"}, r"items\[0\]"),
        ({"type": "text", "text": "x", "fallback": "DejaVuSans"}, r"items\[0\]\.fallback: got \"DejaVuSans\""),
        ({"type": "text", "text": "x", "fallback": ["a"] * 17}, r"items\[0\]\.fallback: .*at most 16"),
        ({"type": "text", "text": "x", "fallback": ["/etc/passwd"]}, r"items\[0\]\.fallback\[0\]: got \"/etc/passwd\""),
        ({"type": "text", "text": "x", "fallback": ["DejaVuSans", 3]}, r"items\[0\]\.fallback\[1\]: got 3"),
        ({"type": "text", "text": "x", "fallback": ["NoSuchFont"]}, r"items\[0\]\.fallback\[0\]: font: 'NoSuchFont'"),
    ],
)
def test_text_item_validation(item, match):
    with pytest.raises(SceneError, match=match):
        Scene.from_json(scene(item))


def test_text_item_fallback_draws_what_the_font_lacks_and_the_svg_names_the_chain():
    """Noto Sans Arabic has no Latin: "fallback" draws it with DejaVu Sans, as render_text's fallback does, and
    the SVG's font-family names both (so resvg is not left to pick a font for it)."""
    text = "\u0645\u0631\u062d\u0628\u0627 Latin"
    item = {"type": "text", "text": text, "font": "NotoSansArabic-Regular", "size": 18, "at": [4, 30]}
    bare = Scene.from_json(scene(dict(item, fallback=[])))
    sc = Scene.from_json(scene(dict(item, fallback=["DejaVuSans"])))
    assert bare.items[0].layout().missing and sc.items[0].layout().missing == ()
    ref = gm.render_text(
        text,
        "NotoSansArabic-Regular",
        18,
        fallback=["DejaVuSans"],
        width=160,
        height=50,
        origin=(4, 30),
        background="#fff",
    ).array.astype(int)
    d = np.abs(render_scene(sc).array.astype(int) - ref).max(axis=-1)
    # where the Arabic joins overlap, the scene's union of glyph masks and render_text's differ by a few levels
    # (as without the fallback: 4 pixels, 7 levels); everything else is equal to within the rounding
    assert d.max() <= 8 and (d > 1).sum() <= 8, (d.max(), (d > 1).sum())
    assert 'font-family="Noto Sans Arabic, DejaVu Sans"' in sc.to_svg()
    assert [f.rsplit("/", 1)[-1] for f in sc.font_files()] == ["NotoSansArabic-Regular.ttf", "DejaVuSans.ttf"]
    assert sc.to_json()["items"][0]["fallback"] == ["DejaVuSans"]
    assert Scene.from_json(sc.to_json()).to_json() == sc.to_json()


def test_text_item_svg_writes_a_right_to_left_paragraph_embedded():
    """An SVG renderer takes each text chunk as a left-to-right paragraph: a right-to-left paragraph's lines are
    written inside RLE ... PDF (which gives every character the level the paragraph gives it), left-to-right
    ones as they are."""
    heb, arab = "\u05e9\u05dc\u05d5\u05dd (abc 1)", "abc \u0645\u0631\u062d\u0628\u0627"
    svg = Scene.from_json(scene({"type": "text", "text": heb + "\n" + arab, "at": [2, 20]})).to_svg()
    assert f">\u202b{heb}\u202c</tspan>" in svg and f">{arab}</tspan>" in svg and svg.count("\u202b") == 1


def test_text_item_against_resvg_placement():
    resvg_py = pytest.importorskip("resvg_py")
    import io

    from PIL import Image

    sc = Scene.from_json(scene({"type": "text", "text": "Placement", "size": 24, "at": [6, 34], "color": "#000"}))
    png = resvg_py.svg_to_bytes(svg_string=sc.to_svg(), font_files=sc.font_files(), skip_system_fonts=True)
    ref = 255 - np.asarray(Image.open(io.BytesIO(bytes(png))).convert("L")).astype(float)
    ours = 255 - np.asarray(render_scene(sc).to_pil().convert("L")).astype(float)
    # Same shaping and placement: ink totals within 5 %, the same ink box, and the column and row
    # profiles line up best without a shift (tiny-skia's quarter-pixel edges move centroids a little).
    assert abs(ours.sum() - ref.sum()) < 0.05 * ref.sum()
    for axis in (0, 1):
        a, b = ours.sum(axis=axis), ref.sum(axis=axis)
        assert np.nonzero(a)[0][[0, -1]].tolist() == np.nonzero(b)[0][[0, -1]].tolist()
        best = max(range(-2, 3), key=lambda k: float(np.dot(np.roll(a, k), b)))
        assert best == 0


def test_text_items_take_fonts_from_the_resolver_passed_in(tmp_path):
    """A service's own font set: names it knows resolve, its default serves items without a font."""
    own = {"house": gm.resolve_font("cantarell")}

    def fonts(name):
        if name is None:
            return own["house"]
        if name not in own:
            raise ValueError(f"font: got {name!r}, expected one of 'house'")
        return own[name]

    named = Scene.from_json(scene({"type": "text", "text": "x", "font": "house"}), fonts=fonts)
    default = Scene.from_json(scene({"type": "text", "text": "x"}), fonts=fonts)
    assert named.font_files() == default.font_files() == [own["house"].path]
    assert 'font-family="Cantarell"' in default.to_svg()
    with pytest.raises(SceneError, match=r"items\[0\]\.font: font: got 'DejaVuSans', expected one of 'house'"):
        Scene.from_json(scene({"type": "text", "text": "x", "font": "DejaVuSans"}), fonts=fonts)
    # render_scene takes the resolver for unloaded scenes; the library default stays DejaVu Sans
    a = render_scene(scene({"type": "text", "text": "Hi", "size": 30, "at": [2, 40]}), fonts=fonts).array
    b = render_scene(scene({"type": "text", "text": "Hi", "size": 30, "at": [2, 40], "font": "cantarell"})).array
    c = render_scene(scene({"type": "text", "text": "Hi", "size": 30, "at": [2, 40]})).array
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    assert Scene.from_json(scene({"type": "text", "text": "x"})).font_files()[0].endswith("DejaVuSans.ttf")


def test_colour_glyphs_are_drawn_in_colour_as_a_layer():
    """Text with a colour glyph is drawn by render_text as a layer in the item's place: the emoji in its
    colours, the rest of the text as the one-shape path draws it, items before it under it, items after
    over it (source-over and samples compositing)."""
    base = {"type": "text", "size": 24, "at": [4, 30], "color": "#000"}
    plain = render_scene(scene({**base, "text": "hi"}, background="#ffffff")).array.astype(int)
    for comp in ("source-over", "samples"):
        sc = scene(
            {"type": "rect", "x": 0, "y": 0, "width": 64, "height": 40, "color": "#0000ff40"},
            {**base, "text": "hi \U0001f600", "font": "DejaVuSans", "fallback": ["NotoColorEmoji"]},
            {"type": "line", "from": [0, 36], "to": [64, 36], "width": 2, "color": "#ff0000"},
            background="#ffffff",
            compositing=comp,
        )
        a = render_scene(Scene.from_json(sc)).array.astype(int)
        emoji = a[:, 30:60, :3]
        assert ((emoji.max(-1) - emoji.min(-1)) > 80).sum() > 50, comp  # saturated colours, not one colour
        assert (a[36, :64, 0] > 200).all() and (a[36, :64, 1] < 60).all(), comp  # the line after it, over it
        tint = render_scene(Scene.from_json(scene(sc["items"][0], background="#ffffff"))).array.astype(int)
        assert np.array_equal(a[:20, 70:], tint[:20, 70:]), comp  # the rect before it, under it
    only = render_scene(Scene.from_json(scene({**base, "text": "hi \U0001f600"}, background="#ffffff"))).array
    assert np.abs(only[:, :28].astype(int) - plain[:, :28]).max() <= 1  # "hi" as the one-shape path draws it
    # A monochrome emoji glyph (DejaVu Sans has one) is a shape like any other.
    mono = {"type": "text", "text": "\U0001f600", "size": 16, "at": [2, 14], "fallback": []}
    img = render_scene(Scene.from_json(scene(mono)))
    assert img.array[..., 3].max() > 0
