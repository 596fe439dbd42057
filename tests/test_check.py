"""glyphmask.check: the one argument vocabulary and message form; the one feature/variation parser and
font look-up, as the library, the CLI and the service use them."""

import re

import numpy as np
import pytest

import glyphmask as gm
from glyphmask import check
from glyphmask.check import ArgumentError
from glyphmask.font import FontIndex, font_dir, list_fonts, norm_name, resolve_font
from glyphmask.options import TextOptions, parse_features, parse_variations
from glyphmask.scene.validate import SceneError

FORM = re.compile(r"^[\w\[\]\.' x/]+: got .+, expected .+")


def test_vocabulary_returns_normalised_values():
    assert check.number(np.float32(2.5), "x", 0, 3) == 2.5 and type(check.number(2, "x")) is float
    assert check.integer(np.int64(3), "n", 0, 5) == 3 and check.integer(None, "n", 0, 5, none_ok=True) is None
    assert check.choice("a", "c", ("a", "b")) == "a" and check.boolean(np.bool_(True), "b") is True
    assert check.text("hi", "t", max_len=2) == "hi" and check.pair([1, 2], "p") == (1, 2)
    assert check.finite(10**400) is None and check.finite(True) is None and check.finite(-3) == -3.0


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: check.number(float("nan"), "gamma", 0.1, 10), "gamma: got nan, expected a finite number in 0.1..10"),
        (lambda: check.number(0, "size", 0, 1, lo_open=True, expected="> 0"), "size: got 0, expected > 0"),
        (lambda: check.integer(True, "padding", 0, 9), "padding: got True, expected an integer in 0..9"),
        (lambda: check.integer(2.0, "w", 1, 9, none_ok=True), "w: got 2.0, expected None or an integer in 1..9"),
        (lambda: check.choice(True, "samples", (1, 16)), "samples: got True, expected one of 1, 16"),
        (lambda: check.choice([1], "mode", {"a"}), "mode: got [1], expected one of 'a'"),
        (lambda: check.boolean(1, "linear"), "linear: got 1, expected True or False"),
        (lambda: check.text(5, "text"), "text: got 5, expected str"),
        (lambda: check.pair(5, "origin"), "origin: got 5, expected (x, y)"),
        (lambda: check.fail("x", "a" * 200, "short"), "x: got '" + "a" * 76 + "..., expected short"),
    ],
)
def test_one_message_form(call, message):
    with pytest.raises(ArgumentError) as e:
        call()
    assert str(e.value) == message and isinstance(e.value, ValueError) and FORM.match(str(e.value))


def test_scene_errors_spell_values_as_json():
    from glyphmask.scene import validate as v

    with pytest.raises(SceneError, match=r"^items\[0\]\.closed: got null, expected true or false$"):
        v.boolean(None, "items[0].closed")
    with pytest.raises(SceneError, match=r"^a: got \[1, NaN\], expected two finite numbers$"):
        v.point([1, float("nan")], "a")
    assert issubclass(SceneError, ArgumentError)


@pytest.mark.parametrize(
    "call",
    [
        lambda: gm.fill("M0 0 H1 V1 Z", 0, 4),
        lambda: gm.fill("M0 0 H1 V1 Z", 4, 4, fill_rule="odd"),
        lambda: gm.fill([np.array([[0, 0], [np.inf, 1], [1, 0]])], 4, 4),
        lambda: gm.raster.fill_batch(["M0 0 H1 V1 Z"], [(2, 2), (2, 2)]),
        lambda: gm.parse_color("#12"),
        lambda: gm.parse_color((1, 2, 3, 256)),
        lambda: gm.layout_text(5),
        lambda: gm.layout_text("x", size=-1),
        lambda: gm.render_text("x", gamma=0),
        lambda: gm.render_text("x", samples=8),
        lambda: gm.render_text("x", features=["liga"]),
        lambda: gm.render_text("x", language="?"),
        lambda: gm.text_coverage("x", fallback=3),
        lambda: gm.render_scene(
            '{"width": 4, "height": 4, "items": [{"type": "line", "from": [0, 0], "to": [1, 1], "cap": 1}]}'
        ),
        lambda: gm.render_scene('{"width": 4, "height": 4, "items": [{"type": "text", "text": "a", "size": -2}]}'),
        lambda: gm.render_scene('{"width": 4, "height": 4, "samples": 3}'),
        lambda: parse_features("liga=yes"),
        lambda: parse_variations("wght=heavy"),
        lambda: parse_variations({"wght": True}),
    ],
)
def test_every_module_uses_the_one_form(call):
    with pytest.raises(ValueError) as e:
        call()
    assert FORM.match(str(e.value)), str(e.value)


def test_scene_text_fields_are_checked_by_text_options():
    with pytest.raises(SceneError, match=r"^items\[0\]\.size: got -2, expected a number of pixels per em"):
        gm.render_scene('{"width": 4, "height": 4, "items": [{"type": "text", "text": "a", "size": -2}]}')
    sc = gm.Scene.from_json(
        {
            "width": 40,
            "height": 20,
            "items": [{"type": "text", "text": "a", "size": 12, "align": "center", "max_width": 30}],
        }
    )
    it = sc.items[0]
    assert it.options == TextOptions(font=it.font_obj, size=12, align="center", max_width=30, origin=(0, 12))


# -- features and variations: one parser for the CLI and the service -------------------------------


@pytest.mark.parametrize(
    "text, want",
    [
        ("liga=0,tnum", {"liga": 0, "tnum": 1}),
        (" kern = off , salt=2, smcp=on ,", {"kern": 0, "salt": 2, "smcp": 1}),
        ("dlig=true,liga=false,calt=", {"dlig": 1, "liga": 0, "calt": 1}),
        ("", {}),
        (None, {}),
        ({"liga": False}, {"liga": False}),
    ],
)
def test_parse_features(text, want):
    assert parse_features(text) == want


@pytest.mark.parametrize("text", ["liga=maybe", "liga=-1", "liga=1.5", "liga=٣"])
def test_parse_features_refuses(text):
    with pytest.raises(ArgumentError, match=rf"^features: got '{re.escape(text)}', expected TAG, TAG=0\|1"):
        parse_features(text)


@pytest.mark.parametrize(
    "text, want",
    [
        ("wght=700,wdth=80", {"wght": 700.0, "wdth": 80.0}),
        ("wght = 650.5", {"wght": 650.5}),
        ("Bold", "Bold"),
        (" Semi Bold ", "Semi Bold"),
        ("", None),
        ({}, None),
        ({"wght": 300}, {"wght": 300}),
    ],
)
def test_parse_variations(text, want):
    assert parse_variations(text) == want


@pytest.mark.parametrize(
    "value, match",
    [
        ("wght=inf", r"^variations: got 'wght=inf', expected TAG=NUMBER pairs"),
        ("wght=", r"^variations: got 'wght=', expected TAG=NUMBER pairs"),
        ({"wght": "700"}, r"^variations\['wght'\]: got '700', expected a finite number"),
        (7, r"^variations: got 7, expected a string of TAG=NUMBER"),
    ],
)
def test_parse_variations_refuses(value, match):
    with pytest.raises(ArgumentError, match=match):
        parse_variations(value)


def _service_engine():
    pytest.importorskip("fastapi")
    from glyphmask.service.engine import Engine
    from glyphmask.service.settings import Settings

    return Engine(Settings())


@pytest.mark.parametrize("features", ["liga=0,tnum", "kern=off,salt=2", "smcp"])
def test_cli_and_service_parse_features_alike(tmp_path, features):
    from PIL import Image

    from glyphmask.cli import main
    from glyphmask.service.engine import parse_text_query

    eng = _service_engine()
    p = eng.prepare_text(parse_text_query(f"text=office+fi&size=20&features={features}"))
    assert p.options.features == TextOptions(features=parse_features(features)).features
    out = tmp_path / "a.png"
    assert main(["text", "office fi", "--size", "20", "--features", features, "-o", str(out)]) == 0
    want = gm.render_text("office fi", size=20, features=parse_features(features)).array
    assert np.array_equal(np.asarray(Image.open(out).convert("RGBA")), want)


def test_cli_and_service_refuse_feature_strings_alike(capsys):
    from glyphmask.cli import main
    from glyphmask.service.engine import ServiceError, parse_text_query

    eng = _service_engine()
    with pytest.raises(ServiceError) as e:
        eng.prepare_text(parse_text_query("text=a&features=liga%3Dmaybe"))
    assert main(["text", "a", "--features", "liga=maybe", "-o", "x.png"]) == 2
    err = capsys.readouterr().err
    assert e.value.detail == "features: got 'liga=maybe', expected TAG, TAG=0|1|on|off or TAG=N, e.g. liga=0,tnum"
    assert e.value.detail.partition(": ")[2] in err


# -- fonts: one look-up -----------------------------------------------------------------------------

NAMES = [
    "DejaVuSans",
    "dejavu sans",
    "DEJAVU-SANS",
    "Cantarell",
    "cantarell-regular",
    "Inter Variable",
    "InterVariable",
    "inter",
    "Noto Sans Arabic",
    "notosansdevanagari_regular",
    "Noto Sans Devanagari",
]


def test_font_index_prefers_stems_then_regular_families():
    infos = list_fonts()
    idx = FontIndex(infos)
    for i in infos:
        assert idx.find(i.name) is i and idx.find(i.name.upper()) is i
    assert idx.find("nope") is None and norm_name(" A-b_C ") == "abc"

    class Face:
        def __init__(self, name, family, style):
            self.name, self.family, self.style = name, family, style

    faces = [Face("X-Bold", "X", "Bold"), Face("X-Book", "X", "Book"), Face("X-Regular", "X", "Regular")]
    assert FontIndex(faces).find("x").name == "X-Book"  # the first regular-style face of the family
    assert FontIndex(faces[:1]).find("X").name == "X-Bold"  # no regular one: the family's only face
    assert FontIndex([Face("X", "Y", "Bold"), Face("Z", "X", "Regular")]).find("x").name == "X"  # stem first


def test_library_and_service_resolve_names_alike():
    eng = _service_engine()
    for name in NAMES:
        assert eng.fonts.find(name).path == resolve_font(name).path, name
    assert str(font_dir()) == str(eng.fonts.folder)
