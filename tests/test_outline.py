"""The outline reader: fontTools' glyph set is the oracle (point for point, at several locations);
hostile fonts (exponential composites and subroutines, huge contours) end fast with bounded memory;
corrupt glyph bytes give FontError, never a crash; the sfnt version decides glyf vs CFF."""

import io
import json
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from fontTools.fontBuilder import FontBuilder
from fontTools.pens.boundsPen import BoundsPen
from fontTools.pens.t2CharStringPen import T2CharStringPen
from fontTools.pens.ttGlyphPen import TTGlyphPen
from fontTools.ttLib import TTFont
from fontTools.ttLib.tables._g_l_y_f import Glyph, GlyphComponent

from glyphmask import config
from glyphmask.font import Font, FontError, font_dir
from glyphmask.path import PathPen

FONTS = font_dir()
INTER = FONTS / "InterVariable.ttf"


def _reference(font: Font, gid: int):
    """(verbs, points, BoundsPen bounds) as fontTools' glyph set draws glyph ``gid`` of ``font``."""
    gs = font._glyphset
    name = font.glyph_name(gid)
    pen = PathPen(gs)
    gs[name].draw(pen)
    bp = BoundsPen(gs)
    gs[name].draw(bp)
    return pen.path, bp.bounds


def _assert_matches_fonttools(font: Font, gids):
    pk = font.glyph_outlines(gids)
    for i, g in enumerate(gids):
        ref, bounds = _reference(font, g)
        verbs = pk.verbs[pk.verb_off[i] : pk.verb_off[i + 1]]
        pts = pk.points[pk.point_off[i] : pk.point_off[i + 1]]
        assert np.array_equal(verbs, ref.verbs), (font, g)
        assert np.array_equal(pts, ref.points), (font, g)
        if bounds is None:
            assert np.isnan(pk.bounds[i]).all() and font.glyph_bounds(g) is None
        else:
            assert tuple(pk.bounds[i]) == tuple(float(v) for v in bounds), (font, g)


@pytest.mark.parametrize("name", sorted(p.name for p in FONTS.glob("*.[ot]tf")))
def test_every_glyph_of_every_bundled_font_matches_fonttools(name):
    font = Font(FONTS / name)
    _assert_matches_fonttools(font, list(range(font.num_glyphs)))


@pytest.mark.parametrize("wght", [100, 250, 650, 900])
def test_variable_font_locations_match_fonttools(wght):
    font = Font(INTER, variations={"wght": wght})
    assert font.location
    _assert_matches_fonttools(font, list(range(0, font.num_glyphs, 7 if wght != 650 else 1)))


def test_batches_in_any_order_give_the_same_outlines():
    a, b = Font(INTER, variations={"wght": 777}), Font(INTER, variations={"wght": 777})
    gids = list(range(400))
    pa = a.glyph_outlines(gids)
    rng = np.random.default_rng(5)
    for g in rng.permutation(400)[:50]:
        b.glyph_path(int(g))
    pb = b.glyph_outlines(gids)
    for x, y in zip(pa, pb):
        assert np.array_equal(x, y, equal_nan=True)


# -- hostile and corrupt fonts -------------------------------------------------------------------


def _square(x0=0, y0=0, s=100):
    pen = TTGlyphPen(None)
    pen.moveTo((x0, y0))
    pen.lineTo((x0, y0 + s))
    pen.lineTo((x0 + s, y0 + s))
    pen.lineTo((x0 + s, y0))
    pen.closePath()
    return pen.glyph()


def _ttf(glyphs: dict, order=None, version=b"\x00\x01\x00\x00") -> bytes:
    order = order or [".notdef"] + [n for n in glyphs if n != ".notdef"]
    fb = FontBuilder(1000, isTTF=True)
    fb.setupGlyphOrder(order)
    fb.setupCharacterMap({0x41 + i: n for i, n in enumerate(order[1:])})
    glyphs = {".notdef": _square(), **glyphs}
    fb.setupGlyf(glyphs)
    fb.setupHorizontalMetrics({n: (600, 0) for n in order})
    fb.setupHorizontalHeader(ascent=800, descent=-200)
    fb.setupOS2()
    fb.setupPost()
    fb.setupNameTable({"familyName": "Hostile", "styleName": "Regular"})
    fb.font.recalcBBoxes = False  # fontTools' maxp/bbox recalculation would decompose the hostile glyphs
    buf = io.BytesIO()
    fb.font.save(buf, reorderTables=False)
    return buf.getvalue()


def _doubling_composite(levels: int) -> bytes:
    glyphs = {"c0": _square()}
    for k in range(1, levels + 1):
        g = Glyph()
        g.numberOfContours = -1
        g.components = []
        for dx in (0, 1):
            c = GlyphComponent()
            c.glyphName, c.x, c.y, c.flags = f"c{k - 1}", dx, 0, 0
            g.components.append(c)
        glyphs[f"c{k}"] = g
    return _ttf(glyphs)


def _long_contour(n: int) -> bytes:
    pen = TTGlyphPen(None)
    pen.moveTo((0, 0))
    for i in range(1, n):
        pen.lineTo((i % 1000, (i // 1000) * 3 + (i % 2)))
    pen.closePath()
    return _ttf({"long": pen.glyph()})


def _cff_subr_bomb(depth: int, seac: bool = False) -> bytes:
    """A CFF font whose glyph calls subr 0, and subr k calls subr k+1 twice (2^depth calls). With ``seac``
    the bomb is glyph 'A' and the last glyph, 'Aacute', composes it with 'acute' by endchar's seac."""
    bomb = "A" if seac else "bomb"
    order = [".notdef", bomb] + (["acute", "Aacute"] if seac else [])
    fb = FontBuilder(1000, isTTF=False)
    fb.setupGlyphOrder(order)
    fb.setupCharacterMap({0x41: bomb})
    pen = T2CharStringPen(600, None)
    pen.moveTo((0, 0))
    pen.lineTo((0, 100))
    pen.lineTo((100, 0))
    pen.closePath()
    fb.setupCFF("Bomb", {"FullName": "Bomb"}, {n: pen.getCharString() for n in order}, {})
    fb.setupHorizontalMetrics({n: (600, 0) for n in order})
    fb.setupHorizontalHeader(ascent=800, descent=-200)
    fb.setupOS2()
    fb.setupPost()
    fb.setupNameTable({"familyName": "Bomb", "styleName": "Regular"})
    from fontTools.misc.psCharStrings import T2CharString

    top = fb.font["CFF "].cff.topDictIndex[0]
    priv = top.Private
    from fontTools.cffLib import SubrsIndex

    subrs = SubrsIndex()
    bias = 107 if depth + 1 < 1240 else 1131
    for k in range(depth):
        subrs.append(T2CharString(program=[k + 1 - bias, "callsubr", k + 1 - bias, "callsubr", "return"]))
    # The leaf draws; under seac it draws nothing, so no point bound can stop an unbounded interpreter.
    subrs.append(T2CharString(program=["return"] if seac else [10, 10, "rlineto", "return"]))
    priv.Subrs = subrs
    cs = top.CharStrings
    cs[bomb] = T2CharString(program=[600, 0, 0, "rmoveto", -bias, "callsubr", "endchar"], private=priv)
    if seac:  # adx ady bchar achar endchar: 'A' (65) with 'acute' (194) in StandardEncoding
        cs["Aacute"] = T2CharString(program=[600, 0, 0, 65, 194, "endchar"], private=priv)
    for name in cs.keys():
        cs[name].private = priv
        cs[name].globalSubrs = fb.font["CFF "].cff.GlobalSubrs
    fb.font.recalcBBoxes = False  # fontTools would run the charstrings (2^depth subroutine calls)
    buf = io.BytesIO()
    fb.font.save(buf)
    return buf.getvalue()


_PROBE = textwrap.dedent("""
    import json, resource, sys, time
    from glyphmask.font import Font, FontError, default_font, font_dir
    default_font().glyph_outlines([36, 37])        # kernels compiled or loaded before measuring: glyf,
    Font(font_dir() / "Cantarell-Regular.otf").glyph_outlines([1])   # CFF (a fresh numba cache compiles here)
    Font(sys.argv[1]).glyph_outlines([0])
    results = []
    for path in sys.argv[1:]:
        f = Font(path)
        rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        t = time.perf_counter()
        try:
            pk = f.glyph_outlines([f.num_glyphs - 1])
            r = {"points": int(pk.points.shape[0]), "verbs": int(pk.verbs.size)}
        except FontError as e:
            r = {"error": str(e)}
        r["seconds"] = time.perf_counter() - t
        r["rss_growth_kib"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - rss0
        results.append(r)
    print(json.dumps(results))
""")

#: The hostile fonts of issue 14 (class 8) and what each must end with.
HOSTILE = {
    "composite doubling 24 times": (lambda: _doubling_composite(24), "nests too deep"),
    "composite doubling 14 times (within the depth bound)": (lambda: _doubling_composite(14), "too many components"),
    "CFF subrs each calling the next twice": (lambda: _cff_subr_bomb(30), "nest too deep"),
    "CFF seac composing that bomb (fontTools would draw it)": (
        lambda: _cff_subr_bomb(30, seac=True),
        "which seac accents may compose",
    ),
    "60,000-point contour": (lambda: _long_contour(60_000), None),
}


def test_hostile_fonts_end_fast_with_bounded_memory(tmp_path):
    """Each hostile glyph ends (refused by a bound, or read in linear time) in a fresh process whose peak RSS
    grows by less than 64 MiB while reading it."""
    paths = []
    for k, (make, _) in enumerate(HOSTILE.values()):
        paths.append(tmp_path / f"hostile{k}.font")
        paths[-1].write_bytes(make())
    out = subprocess.run(
        [sys.executable, "-c", _PROBE, *map(str, paths)],
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ},
    )
    assert out.returncode == 0, out.stderr[-2000:]
    results = json.loads(out.stdout.strip().splitlines()[-1])
    for (what, (_, why)), r in zip(HOSTILE.items(), results):
        if why is None:
            assert r.get("points") == 60_000 and r["verbs"] == 60_001, (what, r)
        else:
            assert why in r.get("error", ""), (what, r)
        assert r["seconds"] < 5 and r["rss_growth_kib"] < 64 * 1024, (what, r)


def test_composite_within_the_bounds_is_decomposed_exactly():
    f = Font(_doubling_composite(8))
    gid = f.num_glyphs - 1
    _assert_matches_fonttools(f, [gid])
    assert f.glyph_outlines([gid]).verbs.size == 2**8 * 5


def test_cff_subroutines_within_the_bounds_are_read():
    f = Font(_cff_subr_bomb(6))
    assert type(f._reader).__name__ == "CffReader"
    _assert_matches_fonttools(f, [1])
    assert f.glyph_outlines([1]).verbs.size == 2**6 + 2


def test_seac_within_the_bounds_is_drawn_by_fonttools():
    f = Font(_cff_subr_bomb(4, seac=True))
    _assert_matches_fonttools(f, [f.num_glyphs - 1])


def test_outline_bounds_are_configured():
    assert config.MAX_OUTLINE_POINTS >= 65_535 and config.MAX_COMPOSITE_COMPONENTS < 2**24
    assert 1 <= config.MAX_COMPOSITE_DEPTH <= 64 and config.MAX_SUBR_DEPTH >= 10


def test_corrupt_outline_tables_give_font_errors_never_a_crash():
    """Flipped bytes inside glyf, loca and gvar of a variable subset: FontError or an outline, nothing else."""
    from fontTools import subset

    tt = TTFont(INTER)
    sub = subset.Subsetter(subset.Options(notdef_outline=True))
    sub.populate(text="Aäo%&")
    sub.subset(tt)
    buf = io.BytesIO()
    tt.save(buf)
    data = buf.getvalue()
    tables = {t: v for t, v in _directory(data).items() if t in ("glyf", "loca", "gvar")}
    rng = np.random.default_rng(11)
    outcomes = {"ok": 0, "error": 0}
    for _ in range(150):
        b = bytearray(data)
        for _ in range(int(rng.integers(1, 8))):
            tag = ("glyf", "loca", "gvar")[int(rng.integers(3))]
            off, n = tables[tag]
            b[off + int(rng.integers(n))] = int(rng.integers(256))
        for wght in (400, 720):
            try:
                f = Font(bytes(b), variations={"wght": wght})
                for g in range(f.num_glyphs):
                    f.glyph_outlines([g])
                outcomes["ok"] += 1
            except FontError:
                outcomes["error"] += 1
    assert outcomes["error"] > 0 and outcomes["ok"] > 0


def _directory(data: bytes) -> dict:
    from glyphmask.outline import sfnt_tables

    return sfnt_tables(data)


def test_a_bad_glyph_does_not_spoil_its_batch():
    data = bytearray(_ttf({"a": _square(), "b": _square(10, 10, 50)}))
    tt = TTFont(io.BytesIO(bytes(data)))
    off, _ = _directory(bytes(data))["glyf"]
    loca = tt["loca"]
    start = off + loca[1]  # glyph "a": claim 200 contours it does not have
    data[start : start + 2] = (200).to_bytes(2, "big")
    f = Font(bytes(data))
    with pytest.raises(FontError, match=r"glyph 1 \('a'\): corrupt glyph data"):
        f.glyph_outlines([1, 2])
    assert f.glyph_bounds(2) == (0.0, 10.0, 50.0, 60.0)  # hmtx lsb 0 moves it to x = 0, as in fontTools
    with pytest.raises(FontError):
        f.glyph_path(1)


def test_region_scalars_are_fonttools_support_scalar():
    """The per-axis region rule the gvar kernel and the CFF2 blend scalars share equals fontTools' supportScalar
    (OpenType rules) exactly, on grid values where every branch is taken (peaks, bounds, zero, ties)."""
    from fontTools.varLib.models import supportScalar

    from glyphmask.outline import _support_scalar

    rng = np.random.default_rng(0)
    grid = np.array([-1.0, -0.75, -0.5, -0.25, 0.0, 0.25, 0.5, 0.75, 1.0, 0.3, -0.6])
    for _ in range(3000):
        axes = int(rng.integers(1, 4))
        region = rng.choice(grid, (axes, 3))
        loc = rng.choice(grid, axes)
        if rng.random() < 0.5:  # mostly well-formed regions (lo <= peak <= hi)
            region.sort(axis=1)
        want = supportScalar(
            {a: float(loc[a]) for a in range(axes)}, {a: tuple(map(float, region[a])) for a in range(axes)}
        )
        assert _support_scalar(loc, region) == want, (loc, region)


# -- component offsets: SCALED_COMPONENT_OFFSET (0x800) and UNSCALED_COMPONENT_OFFSET (0x1000) -------

_MATRICES = {
    "scale": [[0.5, 0], [0, 0.5]],
    "xyscale": [[1.5, 0], [0, 0.75]],
    "flip": [[1.5, 0], [0, -0.75]],
    "rotate": [[0, 1], [-1, 0]],
    "shear": [[1, 0.25], [0.5, 1]],
}
_OFFSET_FLAGS = {"none": 0, "scaled": 0x800, "unscaled": 0x1000, "both": 0x1800}


def _component(name, x, y, flags, matrix):
    c = GlyphComponent()
    c.glyphName, c.x, c.y, c.flags, c.transform = name, x, y, flags, matrix
    return c


def _offset_font() -> bytes:
    """Composites of one quadratic contour under every matrix kind and offset flag, nested ones with the flag at
    both levels; hmtx lsb = xMin everywhere (as real fonts have it), so no phantom shift hides an offset."""
    pen = TTGlyphPen(None)
    pen.moveTo((10, 20))
    pen.qCurveTo((10, 220), (110, 220), (210, 220))
    pen.lineTo((210, 20))
    pen.closePath()
    glyphs = {"a": pen.glyph()}
    for mn, m in _MATRICES.items():
        for fn, fl in _OFFSET_FLAGS.items():
            g = Glyph()
            # fontTools refuses both flags when it builds: set 0x1000 on the loaded font below
            g.numberOfContours, g.components = -1, [_component("a", 100, -40, fl & 0x800, m)]
            glyphs[f"{mn}_{fn}"] = g
    for fn, fl in _OFFSET_FLAGS.items():
        if fl != 0x1800:
            g = Glyph()
            g.numberOfContours = -1
            g.components = [
                _component(f"shear_{fn}", 60, 30, fl, _MATRICES["flip"]),
                _component("a", 8, 4, fl, _MATRICES["scale"]),
            ]
            glyphs[f"nested_{fn}"] = g
    tt = TTFont(io.BytesIO(_ttf(glyphs)), recalcBBoxes=False)
    glyf = tt["glyf"]
    for name in tt.getGlyphOrder():
        g = glyf[name]
        g.recalcBounds(glyf)
        tt["hmtx"][name] = (600, g.xMin)
        if name.endswith("_both"):
            g.components[0].flags = 0x1800
    buf = io.BytesIO()
    tt.save(buf)
    return buf.getvalue()


def test_component_offsets_scale_as_fonttools_and_freetype_decide():
    """0x800 moves a component by its offset before its matrix (the offset transformed), 0x1000 or neither after
    it: glyph_points equal fontTools' getCoordinates bit for bit, and the drawn outline is fontTools' pen output
    of those points (fontTools' glyph set ignores the flag when it draws: it hands the pen the raw offset).
    Without the flag that is the glyph set's own drawing. FreeType agrees where it scales offsets the same way
    (a positive scale: it multiplies by the matrix columns' lengths, so rotations and flips differ), and it
    decides both flags set as scaled (fontTools refuses that combination)."""
    import freetype

    data = _offset_font()
    f, tt = Font(data), TTFont(io.BytesIO(data))
    glyf, gs = tt["glyf"], tt.getGlyphSet()
    ft = freetype.Face(io.BytesIO(data))
    gid = {n: g for g, n in enumerate(tt.getGlyphOrder())}
    names = [n for n in gid if "_" in n]
    pk = f.glyph_outlines([gid[n] for n in names])  # one batch: the kernel; glyph_points: the walk
    for i, name in enumerate(names):
        mine = f.glyph_points(gid[name]).coordinates
        ft.load_glyph(gid[name], freetype.FT_LOAD_NO_SCALE | freetype.FT_LOAD_NO_HINTING)
        if name.split("_")[0] in ("scale", "xyscale"):
            assert np.array_equal(mine, np.array(ft.glyph.outline.points, np.float64)), name
        if name.endswith("_both"):
            continue
        coords, ends, flags = glyf[name].getCoordinates(glyf)
        assert np.array_equal(mine, np.array(coords, np.float64)), name
        flat = Glyph()
        flat.numberOfContours, flat.coordinates, flat.endPtsOfContours, flat.flags = len(ends), coords, ends, flags
        pen = PathPen(gs)
        flat.draw(pen, glyf)
        assert np.array_equal(pk.verbs[pk.verb_off[i] : pk.verb_off[i + 1]], pen.path.verbs), name
        assert np.array_equal(pk.points[pk.point_off[i] : pk.point_off[i + 1]], pen.path.points), name
        if not name.endswith("_scaled"):
            _assert_matches_fonttools(f, [gid[name]])
    for m in _MATRICES:  # where the flag matters, it is honoured (the matrices all move the offset)
        a, b = (f.glyph_points(gid[f"{m}_{k}"]).coordinates for k in ("scaled", "unscaled"))
        assert not np.array_equal(a, b), m
    both, scaled = (f.glyph_points(gid[f"scale_{k}"]).coordinates for k in ("both", "scaled"))
    assert np.array_equal(both, scaled)


def test_each_reader_kernel_compiles_one_signature():
    """Static and variable fonts, CFF and CFF2, reach the same compiled kernel: a second signature (a writable
    empty gvar beside a read-only table, say) would compile the kernel again on a font's first read."""
    from glyphmask.kernels.cff import cff_outlines
    from glyphmask.kernels.glyf import glyf_outlines

    source_sans = os.path.join(os.path.dirname(__file__), "data", "SourceSans3VF-Upright.otf")
    for path, var in ((FONTS / "DejaVuSans.ttf", None), (INTER, None), (INTER, {"wght": 650})):
        Font(path, variations=var).glyph_outlines([1, 2, 3])
    for path, var in ((FONTS / "Cantarell-Regular.otf", None), (source_sans, None), (source_sans, {"wght": 700})):
        Font(path, variations=var).glyph_outlines([1, 2, 3])
    assert len(glyf_outlines.signatures) == 1, glyf_outlines.signatures
    assert len(cff_outlines.signatures) == 1, cff_outlines.signatures


def _cff_with_program(program: list) -> bytes:
    """A CFF font whose glyph 'a' (cmap 'a') runs ``program`` (a fontTools T2 charstring program)."""
    from fontTools.misc.psCharStrings import T2CharString

    fb = FontBuilder(1000, isTTF=False)
    fb.setupGlyphOrder([".notdef", "a"])
    fb.setupCharacterMap({0x61: "a"})
    fb.setupCFF("Ops", {"FullName": "Ops"}, {n: T2CharString(program=[600, "endchar"]) for n in (".notdef", "a")}, {})
    top = fb.font["CFF "].cff.topDictIndex[0]
    top.CharStrings["a"] = T2CharString(
        program=program, private=top.Private, globalSubrs=fb.font["CFF "].cff.GlobalSubrs
    )
    fb.setupHorizontalMetrics({n: (600, 0) for n in (".notdef", "a")})
    fb.setupHorizontalHeader(ascent=800, descent=-200)
    fb.setupOS2()
    fb.setupPost()
    fb.setupNameTable({"familyName": "Ops", "styleName": "Regular"})
    fb.font.recalcBBoxes = False  # fontTools' own interpreter refuses these operators
    buf = io.BytesIO()
    fb.font.save(buf)
    return buf.getvalue()


@pytest.mark.parametrize("op, named", [("add", "12 10 add"), ("roll", "12 30 roll"), ("ifelse", "12 22 ifelse")])
def test_refused_charstring_operators_are_named(op, named):
    """The reader implements every Type 2 path, hint, subroutine and blend operator and refuses the arithmetic
    and storage ones (as fontTools does) with an error that names the operator; no bundled font uses them
    (test_every_glyph_of_every_bundled_font_matches_fonttools reads every glyph of each)."""
    from glyphmask.kernels.glyf import REFUSED_OPERATORS

    assert named in REFUSED_OPERATORS.values()
    nargs = 3 if op == "roll" else 4 if op == "ifelse" else 2
    f = Font(_cff_with_program([600, 0, 0, "rmoveto", *range(1, nargs + 1), op, 10, 10, "rlineto", "endchar"]))
    with pytest.raises(FontError, match=rf"charstring operator {named} is not supported"):
        f.glyph_outlines([1])
