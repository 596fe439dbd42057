"""CFF2 variable fonts read completely: Top DICT vstore, FDArray/FDSelect, Private DICT vsindex and blend,
charstring vsindex/blend at non-zero scalars, HVAR advances.

Oracles: fontTools' glyph set at the same normalized location (outlines point for point, exactly), fontTools'
HVAR widths rounded as HarfBuzz rounds them, and FreeType. Fonts: Adobe's Source Sans 3 VF (tests/data,
SIL OFL; avar-mapped) and fonts built here by fontTools.varLib from CFF masters made with fontBuilder
(two axes, sparse masters so glyphs carry vsindex, blended Private DICTs, avar), one of them split into
two font dicts with FDSelect, local and global subroutines.
"""

import copy
import io
import math
from pathlib import Path

import freetype
import numpy as np
import pytest
from fontTools import varLib
from fontTools.cffLib import FDSelect, SubrsIndex
from fontTools.designspaceLib import AxisDescriptor, DesignSpaceDocument, SourceDescriptor
from fontTools.fontBuilder import FontBuilder
from fontTools.misc.psCharStrings import T2CharString
from fontTools.pens.t2CharStringPen import T2CharStringPen
from fontTools.ttLib import TTFont

from glyphmask.font import Font, FontError
from test_outline import _assert_matches_fonttools

SOURCE_SANS = Path(__file__).parent / "data" / "SourceSans3VF-Upright.otf"
ORDER = [".notdef", "a", "b", "c"]


def _master(wt: float, wd: float, sparse: bool) -> TTFont:
    """A CFF master: ``wt`` toward the heavy master, ``wd`` toward the narrow one; a sparse one lacks "c"."""
    fb = FontBuilder(1000, isTTF=False)
    order = [g for g in ORDER if not (sparse and g == "c")]
    fb.setupGlyphOrder(order)
    fb.setupCharacterMap({ord(g): g for g in order if len(g) == 1})
    charstrings, metrics = {}, {}
    for k, g in enumerate(order):
        w = 500 + 200 * wt - 150 * wd + 10 * k
        s = 40 + 120 * wt
        pen = T2CharStringPen(w, None)
        pen.moveTo((50, 0))
        pen.lineTo((50 + s, 0))
        pen.lineTo((50 + s, 700))
        pen.lineTo((50, 700 + 30 * wd))
        pen.closePath()
        pen.moveTo((w - 100 - 60 * wd, 100))
        pen.curveTo((w - 40, 150 + 50 * wt), (w - 30 * wt, 400), (w - 100, 500 + 13 * k))
        pen.closePath()
        if g == "b":
            pen.moveTo((200, 200))
            pen.qCurveTo((300 + 77 * wt, 250), (260, 330 - 40 * wd))
            pen.closePath()
        charstrings[g] = pen.getCharString()
        metrics[g] = (round(w), 50)
    private = {"BlueValues": [-12, 0, round(500 + 20 * wt), round(512 + 20 * wt)], "StdVW": round(40 + 120 * wt)}
    fb.setupCFF("Test", {"FullName": "Test"}, charstrings, private)
    fb.setupHorizontalMetrics(metrics)
    fb.setupHorizontalHeader(ascent=800, descent=-200)
    fb.setupOS2()
    fb.setupPost()
    fb.setupNameTable({"familyName": "Test", "styleName": "Regular"})
    buf = io.BytesIO()
    fb.font.save(buf)
    return TTFont(io.BytesIO(buf.getvalue()))


def _variable(avar: bool) -> bytes:
    """CFF2 + HVAR by varLib.build: wght 100..400..900 x wdth 75..100, five masters (two sparse)."""
    ds = DesignSpaceDocument()
    for tag, name, lo, default, hi in (("wght", "Weight", 100, 400, 900), ("wdth", "Width", 75, 100, 100)):
        a = AxisDescriptor()
        a.tag, a.name, a.minimum, a.default, a.maximum = tag, name, lo, default, hi
        if avar and tag == "wght":
            a.map = [(100, 100), (400, 400), (600, 700), (900, 900)]
        ds.addAxis(a)
    for wght, wdth, wt, wd, sparse in (
        (400, 100, 0, 0, False),
        (900, 100, 1, 0, False),
        (100, 100, -0.5, 0, True),
        (400, 75, 0, 1, False),
        (900, 75, 1, 1.3, True),
    ):
        s = SourceDescriptor()
        s.font, s.location = _master(wt, wd, sparse), {"Weight": wght, "Width": wdth}
        ds.addSource(s)
    vf, _, _ = varLib.build(ds, exclude=["MVAR"])
    buf = io.BytesIO()
    vf.save(buf)
    return buf.getvalue()


def _two_font_dicts(data: bytes) -> bytes:
    """The font with a second font dict selected by FDSelect (format 3) for "b" and "c". Its Private has
    vsindex 1, which "c" (its own vsindex removed) relies on; "b" sets vsindex 0 and calls a local subr of
    font dict 1; "a" calls a global subr."""
    tt = TTFont(io.BytesIO(data))
    cff = tt["CFF2"].cff
    top = cff.topDictIndex[0]
    order = tt.getGlyphOrder()
    progs = {}
    for g in order:
        top.CharStrings[g].decompile()
        progs[g] = list(top.CharStrings[g].program)
    fd0 = top.FDArray[0]
    fd1 = copy.deepcopy(fd0)
    top.FDArray.append(fd1)
    fd1.Private.vsindex = 1
    pb = progs["b"]
    cut = pb.index("rmoveto") + 1
    fd1.Private.Subrs = SubrsIndex()
    fd1.Private.Subrs.append(T2CharString(program=pb[cut:], private=fd1.Private, globalSubrs=cff.GlobalSubrs))
    progs["b"] = [0, "vsindex"] + pb[:cut] + [-107, "callsubr"]
    pa = progs["a"]
    cut = pa.index("hlineto") + 1
    cff.GlobalSubrs.append(T2CharString(program=pa[cut:], private=fd0.Private, globalSubrs=cff.GlobalSubrs))
    progs["a"] = pa[:cut] + [-107, "callgsubr"]
    assert progs["c"][:2] == [1, "vsindex"]  # "c" is sparse: its blends use the second region list
    progs["c"] = progs["c"][2:]
    fd_of = {"b": 1, "c": 1}
    top.FDSelect = FDSelect()
    top.FDSelect.format = 3
    top.FDSelect.gidArray = [fd_of.get(g, 0) for g in order]
    for g in order:
        priv = top.FDArray[fd_of.get(g, 0)].Private
        top.CharStrings[g] = T2CharString(program=progs[g], private=priv, globalSubrs=cff.GlobalSubrs)
    buf = io.BytesIO()
    tt.save(buf)
    return buf.getvalue()


BUILT = {
    "linear": lambda: _variable(False),
    "avar": lambda: _variable(True),
    "two font dicts": lambda: _two_font_dicts(_variable(True)),
}
#: Five or more locations per axis, the extremes and the default included; every pair is read.
WGHT = (100, 175, 250, 400, 555, 650, 700, 820, 900)
WDTH = (75, 80, 87.5, 93, 100)


def _hb_round(x: float) -> float:
    """HarfBuzz's roundf of an HVAR delta: half away from zero."""
    return math.copysign(math.floor(abs(x) + 0.5), x)


def test_source_sans_3_vf_every_glyph_at_every_weight_matches_fonttools():
    f = Font(SOURCE_SANS)
    assert "CFF2" in f._tables and "avar" in f._tables and f.axes[0].tag == "wght"
    assert (f.axes[0].min, f.axes[0].max) == (200, 900)
    for wght in (200, 250, 300, 333, 400, 550, 612, 700, 850, 900):
        f = Font(SOURCE_SANS, variations={"wght": wght})
        assert f.location or wght == 200
        step = 1 if wght in (200, 550, 900) else 5
        _assert_matches_fonttools(f, list(range(0, f.num_glyphs, step)))


def test_source_sans_3_vf_weights_vary_the_outlines():
    """Not a font read at its default only: "l"'s stem widens with the weight."""
    widths = []
    for wght in (200, 400, 700, 900):
        f = Font(SOURCE_SANS, variations={"wght": wght})
        x0, _, x1, _ = f.glyph_bounds(f.glyph_id("l"))
        widths.append(x1 - x0)
    assert widths == sorted(widths) and widths[-1] > 2 * widths[0]


@pytest.mark.parametrize("kind", sorted(BUILT))
def test_built_cff2_fonts_match_fonttools_at_every_location(kind):
    data = BUILT[kind]()
    tt = TTFont(io.BytesIO(data))
    top = tt["CFF2"].cff.topDictIndex[0]
    assert [d.VarRegionCount for d in top.VarStore.otVarStore.VarData] == [4, 2]
    assert isinstance(top.FDArray[0].Private.rawDict["StdVW"], list)  # a blended Private DICT
    if kind == "two font dicts":
        assert len(top.FDArray) == 2 and top.FDArray[1].Private.vsindex == 1
    for wght in WGHT:
        for wdth in WDTH:
            f = Font(data, variations={"wght": wght, "wdth": wdth})
            _assert_matches_fonttools(f, list(range(f.num_glyphs)))


def test_avar_maps_the_location_the_outlines_use():
    plain, mapped = _variable(False), _variable(True)
    a, b = Font(plain, variations={"wght": 600}), Font(mapped, variations={"wght": 600})
    assert dict(a.location)["wght"] == pytest.approx(0.4, abs=1 / 16384)
    assert dict(b.location)["wght"] == pytest.approx(0.6, abs=2 / 16384)  # avar: 600 -> 700 (F2Dot14 steps)
    assert b.glyph_path(1) != a.glyph_path(1)
    assert b.glyph_bounds(1)[2] > a.glyph_bounds(1)[2]


@pytest.mark.parametrize("kind", ["source sans", "two font dicts"])
def test_hvar_advances_are_fonttools_rounded_and_freetype(kind):
    if kind == "source sans":
        data, locations = SOURCE_SANS.read_bytes(), [{"wght": w} for w in (200, 250, 333, 550, 700, 850, 900)]
    else:
        data, locations = BUILT[kind](), [{"wght": a, "wdth": b} for a in (100, 250, 555, 900) for b in WDTH]
    ft = freetype.Face(io.BytesIO(data))
    default = Font(data)
    varied = 0
    for loc in locations:
        f = Font(data, variations=loc)
        gs = f._glyphset
        # FreeType at HarfBuzz's normalized location (its own design -> normalized rounding differs)
        ft.set_var_blend_coords([dict(f.location).get(a.tag, 0.0) for a in f.axes])
        for g in range(f.num_glyphs):
            want = gs[f.glyph_name(g)].width
            assert f.advance(g) == _hb_round(want), (loc, g)
            ft.load_glyph(g, freetype.FT_LOAD_NO_SCALE)
            assert f.advance(g) == ft.glyph.advance.x, (loc, g)
            varied += f.advance(g) != default.advance(g)
    assert varied > len(locations)


def test_cff_converted_to_cff2_reads_as_fonttools():
    """fontTools.cffLib.CFFToCFF2 on the bundled CFF font: every glyph as fontTools draws the CFF2."""
    from fontTools.cffLib.CFFToCFF2 import convertCFFToCFF2

    from glyphmask.font import font_dir

    tt = TTFont(font_dir() / "Cantarell-Regular.otf")
    convertCFFToCFF2(tt)
    buf = io.BytesIO()
    tt.save(buf)
    f = Font(buf.getvalue())
    assert "CFF2" in f._tables
    _assert_matches_fonttools(f, list(range(f.num_glyphs)))


def test_dict_blend_without_a_variation_store_is_refused_by_name():
    """A blended Private DICT needs the VariationStore (Top DICT operator 24): without it, FontError naming both."""
    from glyphmask.outline import sfnt_tables

    data = bytearray(_variable(False))
    off, _ = sfnt_tables(bytes(data))["CFF2"]
    hdr, n = data[off + 2], int.from_bytes(data[off + 3 : off + 5], "big")
    top = off + hdr
    tt = TTFont(io.BytesIO(bytes(data)))
    assert tt["CFF2"].cff.topDictIndex[0].rawDict["VarStore"]
    k = bytes(data[top : top + n]).rindex(24)  # the vstore operator (the last byte 24: operands precede it)
    data[top + k] = 15  # charset: not read in a CFF2 font
    f = Font(bytes(data), variations={"wght": 700})
    with pytest.raises(FontError, match=r"Private DICT: DICT blend \(operator 23\) in a font without a VariationStore"):
        f.glyph_outlines([1])


def test_cff1_dicts_still_refuse_the_cff2_operators():
    from glyphmask.outline import OutlineError, _dict

    for b in (22, 23, 24, 25, 27, 31, 255):
        with pytest.raises(OutlineError, match=rf"Top DICT: DICT byte {b} is reserved"):
            _dict(np.array([139, b], np.uint8), 0, 2, "Top DICT")
    assert _dict(np.array([139, 24], np.uint8), 0, 2, "Top DICT", cff2=True) == {24: [0]}
    # reals: 1.5e-3, -2.25, 12E3
    real = [30, 0x1A, 0x5C, 0x3F, 17, 30, 0xE2, 0xA2, 0x5F, 18, 30, 0x12, 0xB3, 0xFF, 19]
    assert _dict(np.array(real, np.uint8), 0, len(real), "Private DICT") == {17: [1.5e-3], 18: [-2.25], 19: [12e3]}
