"""Fonts: formats, metrics, variations, outlines in font units, bad input."""

import io
import os
import random
import shutil
import threading

import numpy as np
import pytest
from fontTools.pens.areaPen import AreaPen
from fontTools.pens.boundsPen import BoundsPen
from fontTools.ttLib import TTFont
from fontTools.ttLib.ttCollection import TTCollection
from hypothesis import given, settings
from hypothesis import strategies as st

from glyphmask.font import Font, FontError, default_font, font_dir, list_fonts, resolve_font
from glyphmask.path import CUBIC, QUAD

FONTS = font_dir()
CANTARELL = FONTS / "Cantarell-Regular.otf"
INTER = FONTS / "InterVariable.ttf"
ARABIC = FONTS / "NotoSansArabic-Regular.ttf"
DEVANAGARI = FONTS / "NotoSansDevanagari-Regular.ttf"


def _font_bytes(tt: TTFont, flavor=None) -> bytes:
    tt.flavor = flavor
    buf = io.BytesIO()
    tt.save(buf)
    return buf.getvalue()


def _subset(path, text="Aao", flavor=None) -> bytes:
    from fontTools import subset

    tt = TTFont(path)
    sub = subset.Subsetter(subset.Options(notdef_outline=True))
    sub.populate(text=text)
    sub.subset(tt)
    return _font_bytes(tt, flavor)


def _ink(font: Font, text: str) -> float:
    """Summed absolute signed area of the glyph contours (a raster-free ink measure)."""
    total = 0.0
    for ch in text:
        pen = AreaPen(None)
        font._glyphset[font.glyph_name(font.glyph_id(ch))].draw(pen)
        total += abs(pen.value)
    return total


def test_bundled_fonts_and_licenses():
    names = {i.name for i in list_fonts()}
    assert {
        "DejaVuSans",
        "Cantarell-Regular",
        "InterVariable",
        "NotoSansArabic-Regular",
        "NotoSansDevanagari-Regular",
    } <= names
    total = sum(p.stat().st_size for p in FONTS.iterdir())
    assert total < 10 * 2**20
    readme = (FONTS / "README.md").read_text()
    for p in FONTS.iterdir():
        if p.suffix in (".ttf", ".otf", ".woff2"):
            assert p.name in readme
    assert len(list(FONTS.glob("*LICENSE*"))) >= 4


def test_default_font_metrics():
    f = default_font()
    assert f is default_font()
    assert (f.family, f.units_per_em, f.num_glyphs) == ("DejaVu Sans", 2048, 6253)
    assert (f.ascender, f.descender, f.line_gap) == (1901.0, -483.0, 0.0)
    assert f.line_spacing == 2384.0
    assert f.axes == () and f.location == ()


def test_use_typo_metrics_when_flagged():
    f = Font(INTER)  # Inter sets USE_TYPO_METRICS
    os2 = f._tt["OS/2"]
    assert os2.fsSelection & (1 << 7)
    assert (f.ascender, f.descender) == (os2.sTypoAscender, os2.sTypoDescender)


def test_glyph_path_font_units_y_up_and_cached():
    f = default_font()
    gid = f.glyph_id("A")
    p = f.glyph_path(gid)
    assert p is f.glyph_path(gid)
    x0, y0, x1, y1 = p.bounds()
    assert 0 <= x0 < x1 <= f.advance(gid)
    assert y0 == 0 and 1400 < y1 < f.ascender  # cap height, y up, untransformed
    assert QUAD not in p.verbs or CUBIC not in p.verbs
    assert CUBIC not in p.verbs.tolist()
    with pytest.raises(ValueError):
        p.points[0, 0] = 1.0  # shared, read-only


def test_glyph_bounds_tight():
    f = default_font()
    gid = f.glyph_id("o")
    pen = BoundsPen(None)
    f._glyphset["o"].draw(pen)
    assert f.glyph_bounds(gid) == pytest.approx(pen.bounds)
    assert f.glyph_bounds(f.glyph_id(" ")) is None


def test_cff_outlines_are_cubic():
    f = Font(CANTARELL)
    assert "CFF " in f._tt
    verbs = f.glyph_path(f.glyph_id("o")).verbs.tolist()
    assert CUBIC in verbs and QUAD not in verbs


def test_cff2_same_outlines_as_cff():
    from fontTools.cffLib.CFFToCFF2 import convertCFFToCFF2

    tt = TTFont(io.BytesIO(_subset(CANTARELL)))
    gid = tt.getGlyphID("a")
    cff = Font(_font_bytes(tt))
    convertCFFToCFF2(tt)
    cff2 = Font(_font_bytes(tt))
    assert "CFF2" in cff2._tt
    assert cff2.glyph_path(gid) == cff.glyph_path(gid)
    assert cff2.advance(gid) == cff.advance(gid)


@pytest.mark.parametrize("flavor", ["woff", "woff2"])
def test_woff_and_woff2(flavor):
    plain = Font(_subset(CANTARELL))
    packed = Font(_subset(CANTARELL, flavor=flavor))
    gid = plain.glyph_id("a")
    assert gid and packed.glyph_id("a") == gid
    assert packed.glyph_path(gid) == plain.glyph_path(gid)
    assert packed.hb_font.get_glyph_h_advance(gid) == plain.advance(gid)


def test_ttc_index():
    c = TTCollection()
    c.fonts = [TTFont(io.BytesIO(_subset(CANTARELL))), TTFont(io.BytesIO(_subset(DEVANAGARI, "क")))]
    buf = io.BytesIO()
    c.save(buf)
    data = buf.getvalue()
    a, b = Font(data, index=0), Font(data, index=1)
    assert (a.family, b.family) == ("Cantarell", "Noto Sans Devanagari")
    assert a.identity != b.identity
    assert b.glyph_id("क") != 0 and b.hb_font.get_nominal_glyph(0x915) == b.glyph_id("क")
    with pytest.raises(ValueError, match=r"index: got 2, expected 0\.\.1"):
        Font(data, index=2)


def test_variable_axes_instances_and_location():
    f = Font(INTER)
    assert [(a.tag, a.min, a.default, a.max, a.name) for a in f.axes] == [("wght", 100, 400, 900, "Weight")]
    assert "Bold" in [i.name for i in f.named_instances]
    assert f.location == ()  # the default location is the empty tuple
    bold = Font(INTER, variations={"wght": 700})
    assert bold.location == (("wght", 9831 / 16384),)  # F2Dot14, as HarfBuzz normalises
    assert bold.style == "Bold"
    assert Font(INTER, variations="bold").key == bold.key
    assert Font(INTER, variations="Semi-Bold").variations == {"wght": 600.0}
    assert bold != f and hash(bold) == hash(Font(INTER, variations={"wght": 700}))


def test_heavier_weight_more_ink_and_advances_match_harfbuzz():
    inks = [_ink(Font(INTER, variations={"wght": w}), "Hamburgefonstiv") for w in (100, 400, 700, 900)]
    assert inks == sorted(inks) and inks[-1] > 1.5 * inks[0]
    for w in (100, 650, 900):
        f = Font(INTER, variations={"wght": w})
        for ch in "aWm":
            g = f.glyph_id(ch)
            assert f.advance(g) == f.hb_font.get_glyph_h_advance(g)
    assert Font(INTER, variations={"wght": 900}).advance(70) > Font(INTER).advance(70)


def test_identity_from_bytes_not_path(tmp_path):
    copy = tmp_path / "copy.ttf"
    shutil.copy(CANTARELL, copy)
    assert Font(copy).identity == Font(CANTARELL).identity == Font(CANTARELL.read_bytes()).identity
    assert Font(copy) == Font(CANTARELL)
    assert Font(CANTARELL).identity != Font(ARABIC).identity


def test_missing_file():
    with pytest.raises(FileNotFoundError, match="nope.ttf"):
        Font("/no/such/dir/nope.ttf")
    with pytest.raises(FileNotFoundError, match="nope.otf"):
        resolve_font("nope.otf")


@pytest.mark.parametrize(
    "data", [b"", b"hello world", b"\x00\x01\x00\x00", b"OTTO" + bytes(40), b"wOF2" + bytes(100), b"ttcf" + bytes(4)]
)
def test_not_a_font(data):
    with pytest.raises(FontError):
        Font(data)


def test_random_bytes_raise_font_error():
    rng = random.Random(7)
    for i in range(100):
        head = [b"", b"\x00\x01\x00\x00", b"OTTO", b"true"][i % 4]
        data = head + bytes(rng.randrange(256) for _ in range(rng.randrange(0, 600)))
        with pytest.raises(FontError):
            Font(data)


def test_truncated_font():
    data = ARABIC.read_bytes()
    for cut in (3, 11, 200, 5000, len(data) // 2, len(data) - 1):
        with pytest.raises(FontError, match="truncated"):
            Font(data[:cut])


def test_corrupted_font_only_font_errors():
    """Flipped bytes: construction and glyph access raise FontError/ValueError, nothing else."""
    data = _subset(ARABIC, "بيت")
    rng = random.Random(3)
    for _ in range(60):
        b = bytearray(data)
        for _ in range(rng.randrange(1, 12)):
            b[rng.randrange(len(b))] = rng.randrange(256)
        try:
            f = Font(bytes(b))
            for g in range(f.num_glyphs):
                f.glyph_path(g)
                f.glyph_bounds(g)
                f.advance(g)
        except ValueError:  # FontError is a ValueError
            pass


def test_variation_errors():
    with pytest.raises(ValueError, match=r"unknown axis 'wdth'.*wght 100\.\.900"):
        Font(INTER, variations={"wdth": 100})
    with pytest.raises(ValueError, match=r"variations\['wght'\]: got 1000.*100\.\.900"):
        Font(INTER, variations={"wght": 1000})
    with pytest.raises(ValueError, match=r"variations\['wght'\]"):
        Font(INTER, variations={"wght": float("nan")})
    with pytest.raises(ValueError, match="named instance 'Heavy'.*'Bold'"):
        Font(INTER, variations="Heavy")
    with pytest.raises(ValueError, match="not a variable font"):
        Font(CANTARELL, variations={"wght": 700})
    with pytest.raises(ValueError, match="source"):
        Font(12)
    with pytest.raises(ValueError, match="gid"):
        default_font().glyph_path(10**6)


def test_glyph_paths_thread_safe():
    ref = Font(INTER, variations={"wght": 555})
    expected = [ref.glyph_path(g) for g in range(0, 400)]
    f = Font(INTER, variations={"wght": 555})
    results = [None] * 8

    def work(k):
        order = list(range(400))
        random.Random(k).shuffle(order)
        got = {g: f.glyph_path(g) for g in order}
        results[k] = [got[g] for g in range(400)]

    threads = [threading.Thread(target=work, args=(k,)) for k in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert all(r == expected for r in results)


def test_resolve_font_names():
    assert resolve_font("DejaVuSans") is resolve_font("dejavusans")
    assert resolve_font("DejaVu Sans").family == "DejaVu Sans"
    assert resolve_font("noto sans arabic").family == "Noto Sans Arabic"
    assert resolve_font(str(CANTARELL)).family == "Cantarell"
    assert resolve_font("Cantarell-Regular.otf").family == "Cantarell"  # bare bundled file name
    f = Font(CANTARELL)
    assert resolve_font(f) is f
    with pytest.raises(ValueError, match="'Comic Sans'.*DejaVuSans"):
        resolve_font("Comic Sans")


def test_font_dir_env_override(tmp_path, monkeypatch):
    shutil.copy(CANTARELL, tmp_path / "MyFont.otf")
    (tmp_path / "junk.ttf").write_bytes(b"not a font")
    monkeypatch.setenv("GLYPHMASK_FONTS", str(tmp_path))
    assert font_dir() == tmp_path
    infos = list_fonts()
    assert [(i.name, i.family, i.num_glyphs) for i in infos] == [("MyFont", "Cantarell", 1322)]
    assert resolve_font("myfont").family == "Cantarell"


def test_font_set_lists_a_folder_once_and_its_look_ups_share_one_font(tmp_path):
    from glyphmask.font import FontSet, open_font

    shutil.copy(CANTARELL, tmp_path / "A.otf")
    (tmp_path / "junk.ttf").write_bytes(b"not a font")
    fs = FontSet(tmp_path)
    assert [i.name for i in fs.infos] == ["A"]  # the file that does not open is left out
    a = fs.open("A.otf")
    assert fs.find("a") is a and fs.find("Cantarell") is a and open_font(tmp_path / "A.otf") is a
    assert fs.find("nope") is None and fs.fallback() == (a,)


def test_list_fonts_sees_a_font_added_to_the_folder(tmp_path, monkeypatch):
    monkeypatch.setenv("GLYPHMASK_FONTS", str(tmp_path))
    shutil.copy(CANTARELL, tmp_path / "A.otf")
    assert [i.name for i in list_fonts()] == ["A"]
    shutil.copy(CANTARELL, tmp_path / "B.otf")
    os.utime(tmp_path, ns=(0, os.stat(tmp_path).st_mtime_ns + 10**9))  # a coarse clock still sees a change
    assert [i.name for i in list_fonts()] == ["A", "B"] and resolve_font("b").family == "Cantarell"


def test_opened_fonts_are_in_registered_caches_bounded_by_bytes():
    from glyphmask.lru import all_caches

    resolve_font("DejaVuSans")
    caches = {c.name: c for c in all_caches()}
    fonts = caches["fonts"].stats()
    assert fonts.entries > 0 and 0 < fonts.bytes <= fonts.max_bytes  # the service's budget resizes it
    assert caches["font-sets"].stats().entries > 0


def test_the_service_serves_the_library_s_own_fonts():
    """The service lists its folder through the library: the bundled folder's fonts are one set of Fonts."""
    from glyphmask.service.engine import FontSet as ServedFonts

    served = ServedFonts(str(font_dir()), "DejaVuSans", 1 << 20)
    assert [s.name for s in served.fonts] == [i.name for i in list_fonts()]
    assert all(s.font is resolve_font(s.name) for s in served.fonts)
    # ... also once the byte-bounded font cache has let them go (the service's budget shrinks it)
    from glyphmask.font.library import _FONTS

    size = _FONTS.stats().max_bytes
    try:
        _FONTS.resize(max_bytes=1)
        again = ServedFonts(str(font_dir()), "DejaVuSans", 1 << 20)
        assert all(s.font is resolve_font(s.name) for s in again.fonts)
    finally:
        _FONTS.resize(max_bytes=size)


def test_list_fonts_fields():
    inter = next(i for i in list_fonts() if i.name == "InterVariable")
    assert inter.family == "Inter" and inter.axes[0].tag == "wght" and inter.num_glyphs == 2548
    assert os.path.isfile(inter.path)
    assert np.all([i.num_glyphs > 0 for i in list_fonts()])


def test_public_names_exist():
    import glyphmask.font
    import glyphmask.layout
    import glyphmask.shaping

    for mod in (glyphmask.font, glyphmask.shaping, glyphmask.layout):
        assert mod.__all__ and all(hasattr(mod, n) for n in mod.__all__)
        assert mod.__doc__.splitlines()[0].endswith(".")


def _glyf_and_cff_font(version: bytes) -> bytes:
    """One font with both outline tables: glyf draws a square, CFF a triangle; sfnt version ``version``."""
    from fontTools.fontBuilder import FontBuilder
    from fontTools.pens.t2CharStringPen import T2CharStringPen
    from fontTools.pens.ttGlyphPen import TTGlyphPen

    order = [".notdef", "A"]

    def common(fb):
        fb.setupGlyphOrder(order)
        fb.setupCharacterMap({0x41: "A"})
        fb.setupHorizontalMetrics({n: (600, 0) for n in order})
        fb.setupHorizontalHeader(ascent=800, descent=-200)
        fb.setupOS2()
        fb.setupPost()
        fb.setupNameTable({"familyName": "Both", "styleName": "Regular"})

    tt = FontBuilder(1000, isTTF=True)
    common(tt)
    pen = TTGlyphPen(None)
    pen.moveTo((0, 0))
    pen.lineTo((0, 500))
    pen.lineTo((500, 500))
    pen.lineTo((500, 0))
    pen.closePath()
    sq = pen.glyph()
    tt.setupGlyf({".notdef": sq, "A": sq})
    cff = FontBuilder(1000, isTTF=False)
    common(cff)
    t2 = T2CharStringPen(600, None)
    t2.moveTo((0, 0))
    t2.lineTo((250, 700))
    t2.lineTo((500, 0))
    t2.closePath()
    cff.setupCFF("Both", {"FullName": "Both"}, {".notdef": t2.getCharString(), "A": t2.getCharString()}, {})
    font = tt.font
    font["CFF "] = cff.font["CFF "]
    font.sfntVersion = version
    return _font_bytes(font)


@pytest.mark.parametrize("version,ymax", [(b"\x00\x01\x00\x00", 500.0), (b"true", 500.0), (b"OTTO", 700.0)])
def test_sfnt_version_decides_glyf_or_cff(version, ymax):
    data = _glyf_and_cff_font(version)
    tt = TTFont(io.BytesIO(data))
    assert "glyf" in tt and "CFF " in tt and tt.sfntVersion == version.decode("latin-1")
    f = Font(data)
    gid = f.glyph_id("A")
    assert f.glyph_bounds(gid)[3] == ymax
    assert (CUBIC in f.glyph_path(gid).verbs or ymax == 700.0) or QUAD not in f.glyph_path(gid).verbs
    assert len(f.glyph_path(gid).points) == (4 if ymax == 500.0 else 3)


def test_short_axis_tags_are_padded_with_spaces():
    from fontTools.fontBuilder import FontBuilder
    from fontTools.pens.ttGlyphPen import TTGlyphPen

    fb = FontBuilder(1000, isTTF=True)
    fb.setupGlyphOrder([".notdef"])
    fb.setupCharacterMap({})
    pen = TTGlyphPen(None)
    pen.moveTo((0, 0))
    pen.lineTo((0, 500))
    pen.lineTo((500, 0))
    pen.closePath()
    fb.setupGlyf({".notdef": pen.glyph()})
    fb.setupHorizontalMetrics({".notdef": (600, 0)})
    fb.setupHorizontalHeader(ascent=800, descent=-200)
    fb.setupOS2()
    fb.setupPost()
    fb.setupNameTable({"familyName": "Axes", "styleName": "Regular"})
    fb.setupFvar([("M1  ", 0, 0, 100, "Mine"), ("wght", 100, 400, 900, "Weight")], [])
    f = Font(_font_bytes(fb.font), variations={"M1": 50, "wght": 700})
    assert f.variations == {"M1  ": 50.0, "wght": 700.0}
    assert dict(f.location) == pytest.approx({"M1  ": 0.5, "wght": 0.6}, abs=1e-4)
    with pytest.raises(ValueError, match="unknown axis 'M2  '"):
        Font(_font_bytes(fb.font), variations={"M2": 1})


# -- the font API that tools need: metrics from each source, glyph name sources, TrueType points ----------


def test_metrics_from_each_source_and_the_one_used():
    tt = TTFont(FONTS / "DejaVuSans.ttf")
    hhea, os2 = tt["hhea"], tt["OS/2"]
    m = default_font().metrics
    assert m.hhea == (hhea.ascent, hhea.descent, hhea.lineGap) == (1901, -483, 0)
    assert m.typo == (os2.sTypoAscender, os2.sTypoDescender, os2.sTypoLineGap) == (1556, -492, 410)
    assert m.win == (os2.usWinAscent, -os2.usWinDescent, 0)
    assert (m.use_typo_metrics, m.source, m.units_per_em) == (False, "hhea", 2048)
    assert m.used == m.hhea and m.line_spacing == default_font().line_spacing == 2384
    inter = Font(INTER).metrics  # USE_TYPO_METRICS set: the typo values are used
    assert inter.use_typo_metrics and inter.source == "typo" and inter.used == inter.typo


def _with_tables(path, **changes) -> bytes:
    tt = TTFont(path)
    for what, value in changes.items():
        table, field = what.split("__")
        table = {"OS2": "OS/2"}.get(table, table)
        if value is None:
            del tt[table]
        else:
            setattr(tt[table], field, value)
    return _font_bytes(tt)


def test_metrics_fall_back_in_order_typo_then_default():
    data = _with_tables(FONTS / "DejaVuSans.ttf", hhea__ascent=0, hhea__descent=0)
    m = Font(data).metrics
    assert m.source == "typo" and m.used == (1556, -492, 410) and Font(data).ascender == 1556
    data = _with_tables(FONTS / "DejaVuSans.ttf", hhea__ascent=0, hhea__descent=0, OS2__x=None)
    f = Font(data)
    assert f.metrics.typo is None and f.metrics.win is None and f.metrics.source == "default"
    assert f.metrics.used == (0.8 * 2048, -0.2 * 2048, 0) == (f.ascender, f.descender, f.line_gap)
    # a used descender stored positive is made negative; the source record keeps the stored value
    f = Font(_with_tables(FONTS / "DejaVuSans.ttf", hhea__descent=483))
    assert f.metrics.hhea.descender == 483 and f.metrics.used.descender == f.descender == -483


def _post_format_2_with_duplicate(path, gid: int) -> bytes:
    """The font with glyph ``gid``'s post name index replaced by glyph gid - 1's: a duplicate name."""
    data = bytearray(Font(path).sfnt_data)
    tt = TTFont(io.BytesIO(bytes(data)))
    off = next(e.offset for t, e in tt.reader.tables.items() if t == "post")
    base = off + 32 + 2  # header, numGlyphs, then one uint16 name index per glyph
    data[base + 2 * gid : base + 2 * gid + 2] = data[base + 2 * gid - 2 : base + 2 * gid]
    return bytes(data)


def test_glyph_name_sources():
    f = default_font()
    a = f.glyph_id("A")
    assert (f.glyph_name(a), f.glyph_name_source(a)) == ("A", "post")
    assert {f.glyph_name_source(g) for g in range(f.num_glyphs)} == {"post"}
    c = Font(CANTARELL)
    assert (c.glyph_name(c.glyph_id("a")), c.glyph_name_source(c.glyph_id("a"))) == ("a", "cff")
    # post format 3 keeps no names: fontTools makes them up from the cmap and the Adobe Glyph List
    g3 = Font(_with_tables(FONTS / "DejaVuSans.ttf", post__formatType=3.0))
    assert {g3.glyph_name_source(g) for g in range(g3.num_glyphs)} == {"generated"}
    assert g3.glyph_name(a) == "A" and g3.glyph_name(g3.glyph_id("\u0416")) in ("uni0416", "afii10024")
    # a duplicate post name: fontTools renames the second one (a made-up name), the rest stay the font's
    dup = Font(_post_format_2_with_duplicate(FONTS / "DejaVuSans.ttf", a + 1))
    assert dup.glyph_name(a + 1) != f.glyph_name(a + 1) and dup.glyph_name(a + 1).startswith("A")
    assert (dup.glyph_name_source(a + 1), dup.glyph_name_source(a), dup.glyph_name_source(a + 2)) == (
        "generated",
        "post",
        "post",
    )
    # CFF2 has no charset: the names come from post (format 3 here), made up
    from fontTools.cffLib.CFFToCFF2 import convertCFFToCFF2

    tt = TTFont(io.BytesIO(_subset(CANTARELL)))
    convertCFFToCFF2(tt)
    cff2 = Font(_font_bytes(tt))
    assert cff2.glyph_name_source(1) == "generated"
    with pytest.raises(ValueError, match="gid: got 6253, expected 0..6252"):
        f.glyph_name_source(6253)


class _Varied(dict):
    """A glyf table stand-in whose glyphs are fontTools' glyph-set instances at a location (gvar applied),
    so that glyph.getCoordinates(table) flattens composites from varied components as well."""

    def __init__(self, glyphset):
        super().__init__()
        self.glyphset = glyphset

    def __missing__(self, name):
        g = self[name] = self.glyphset[name]._getGlyphAndOffset()[0]
        return g


def _assert_points_match_fonttools(font: Font, path):
    tt = TTFont(path)
    glyf = tt["glyf"]
    table = _Varied(tt.getGlyphSet(location=dict(font.location), normalized=True)) if font.location else glyf
    order = tt.getGlyphOrder()
    composites = 0
    for gid in range(font.num_glyphs):
        p = font.glyph_points(gid)
        g = table[order[gid]]
        coords, ends, flags = g.getCoordinates(table)
        composites += g.isComposite()
        ref = np.array(coords.array, np.float64).reshape(-1, 2)
        assert np.array_equal(p.coordinates, ref), (path.name, gid, order[gid])
        assert p.flags.tolist() == list(flags) and p.end_points.tolist() == list(ends), (path.name, gid)
    return composites


@pytest.mark.parametrize(
    "name", ["DejaVuSans.ttf", "InterVariable.ttf", "NotoSansArabic-Regular.ttf", "NotoSansDevanagari-Regular.ttf"]
)
def test_glyph_points_match_fonttools_on_every_glyph(name):
    composites = _assert_points_match_fonttools(Font(FONTS / name), FONTS / name)
    assert composites > 0 or name.startswith("NotoSansDev")


@pytest.mark.parametrize("wght", [100, 650])
def test_glyph_points_at_a_variation_location(wght):
    f = Font(INTER, variations={"wght": wght})
    assert _assert_points_match_fonttools(f, INTER) > 1000
    a = f.glyph_id("a")
    assert not np.array_equal(f.glyph_points(a).coordinates, Font(INTER).glyph_points(a).coordinates)


def test_glyph_points_are_the_drawn_outline_and_cff_has_none():
    f = default_font()
    gid = f.glyph_id("o")
    p = f.glyph_points(gid)
    assert p.coordinates.dtype == np.float64 and p.flags.dtype == np.uint8 and p.end_points.dtype == np.int64
    assert len(p.end_points) == 2 and p.end_points[-1] == len(p.coordinates) - 1
    on = p.coordinates[(p.flags & 1) == 1]
    path_pts = {tuple(q) for q in f.glyph_path(gid).points.tolist()}
    assert {tuple(q) for q in on.tolist()} <= path_pts  # on-curve points are path points (lsb == xMin)
    assert f.glyph_points(f.glyph_id(" ")).coordinates.shape == (0, 2)
    with pytest.raises(ValueError, match="gid: got 1, but Cantarell has CFF outlines, which have no TrueType points"):
        Font(CANTARELL).glyph_points(1)
    with pytest.raises(ValueError, match="gid: got -1"):
        f.glyph_points(-1)


def test_glyph_points_keep_the_outline_bounds():
    from test_outline import _doubling_composite

    f = Font(_doubling_composite(8))
    p = f.glyph_points(f.num_glyphs - 1)
    assert len(p.coordinates) == 2**8 * 4 and len(p.end_points) == 2**8
    assert p.coordinates[:, 0].max() == 8 + p.coordinates[:4, 0].max()  # offsets 0/1 at each of 8 levels
    for levels, why in ((24, "nests too deep"), (14, "too many components")):
        f = Font(_doubling_composite(levels))
        with pytest.raises(FontError, match=why):
            f.glyph_points(f.num_glyphs - 1)


_NAME_CODECS = [
    (0, 3, 0),
    (1, 0, 0),
    (1, 1, 11),
    (3, 1, 0x409),
    (3, 0, 0x409),
    (3, 10, 0x409),
    (3, 2, 0x409),
    (2, 0, 0),
]


@settings(max_examples=400, deadline=None)
@given(
    st.sampled_from(_NAME_CODECS),
    st.one_of(
        st.binary(max_size=24),
        st.text(max_size=8).map(lambda t: t.encode("utf-16-be")),  # UTF-16, then cut to an odd length below
        st.text("Aa z09\0", max_size=8).map(lambda t: t.encode("utf-16-be").decode("latin-1").encode("utf-16-be")),
    ),
    st.sampled_from(["whole", "drop last", "drop first", "ascii pairs"]),
)
def test_name_strings_decode_as_fonttools_decodes_them(codec, raw, cut):
    """decode_name (without fontTools' name table module) gives NameRecord.toUnicode's string or its error,
    its repairs of odd-length and doubly encoded UTF-16 included."""
    from fontTools.ttLib.tables._n_a_m_e import NameRecord

    from glyphmask.font.names import decode_name

    raw = {"whole": raw, "drop last": raw[:-1], "drop first": raw[1:], "ascii pairs": b"\0" + raw[1::2]}[cut]
    rec = NameRecord()
    rec.platformID, rec.platEncID, rec.langID, rec.nameID = *codec, 1
    rec.string = raw
    try:
        want = rec.toUnicode()
    except UnicodeDecodeError:
        with pytest.raises(UnicodeDecodeError):
            decode_name(*codec, raw)
    else:
        assert decode_name(*codec, raw) == want


def test_every_bundled_name_decodes_as_fonttools_decodes_it():
    from glyphmask.font.names import decode_name

    for info in list_fonts():
        for rec in TTFont(info.path)["name"].names:
            try:
                want = rec.toUnicode()
            except UnicodeDecodeError:
                continue
            assert decode_name(rec.platformID, rec.platEncID, rec.langID, rec.string) == want


def test_woff_files_are_decompressed_once_per_machine(tmp_path, monkeypatch):
    """A WOFF/WOFF2 file's plain sfnt is kept on disk by content hash: a later open (a new process) reads it
    and touches it; a file cut short there is decompressed and written again; the least recently used go past
    config.SFNT_CACHE_FILES. Bytes given directly are not kept."""
    from glyphmask import config

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "home"))
    folder = tmp_path / "home" / "glyphmask" / "sfnt"
    files = []
    for k, (text, flavor) in enumerate((("Aao", "woff2"), ("Ab", "woff"), ("Ac", "woff2"))):
        files.append(tmp_path / f"f{k}.{flavor}")
        files[-1].write_bytes(_subset(CANTARELL, text, flavor))
    first = Font(files[0])
    (kept,) = folder.glob("*.sfnt")
    assert kept.read_bytes() == first._sfnt
    os.utime(kept, (0, 0))
    again = Font(files[0])
    assert again._sfnt == first._sfnt and kept.stat().st_mtime > 0  # read from the file, and touched
    kept.write_bytes(first._sfnt[:100])  # cut short: not trusted
    assert Font(files[0])._sfnt == first._sfnt and kept.read_bytes() == first._sfnt
    Font(files[0].read_bytes())  # bytes: not kept
    assert len(list(folder.glob("*.sfnt"))) == 1
    monkeypatch.setattr(config, "SFNT_CACHE_FILES", 2)
    os.utime(kept, (1, 1))  # the least recently used
    for f in files[1:]:
        assert Font(f).glyph_id("A")
    assert len(list(folder.glob("*.sfnt"))) == 2 and not kept.exists()
