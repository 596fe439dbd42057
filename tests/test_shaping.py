"""Shaping: kerning, ligatures, complex scripts, bidi runs, fallback, features, cache."""

import io
import json
import os
import shutil
import subprocess
import sys
import textwrap
import threading
import time
import unicodedata

import numpy as np
import pytest

from glyphmask.font import Font, default_font, font_dir, resolve_font
from glyphmask.layout import layout_text
from glyphmask.shaping import clear_shaping_cache, shape, shaping_cache_info, visual_order

DEJAVU = default_font()
ARABIC = resolve_font("NotoSansArabic-Regular")
DEVA = resolve_font("NotoSansDevanagari-Regular")
INTER = font_dir() / "InterVariable.ttf"

BEH_YEH_TEH = "\u0628\u064a\u062a"  # "بيت": three joining letters


def gids(s):
    return [int(g) for g in s.glyphs["gid"]]


def test_kerning_av_narrower_than_advances():
    s = shape("AV", DEJAVU)
    a, v = DEJAVU.glyph_id("A"), DEJAVU.glyph_id("V")
    assert gids(s) == [a, v]
    assert s.advance * DEJAVU.units_per_em < DEJAVU.advance(a) + DEJAVU.advance(v)
    nokern = shape("AV", DEJAVU, features={"kern": False})
    assert nokern.advance * DEJAVU.units_per_em == DEJAVU.advance(a) + DEJAVU.advance(v)


def test_ligature_and_liga_off():
    f, i = DEJAVU.glyph_id("f"), DEJAVU.glyph_id("i")
    on = shape("fi", DEJAVU)
    assert len(on.glyphs) == 1 and gids(on)[0] not in (f, i)
    assert DEJAVU.glyph_name(gids(on)[0]) == "fi"
    off = shape("fi", DEJAVU, features={"liga": False})
    assert gids(off) == [f, i]


def test_arabic_contextual_forms_differ_from_isolated():
    joined = shape(BEH_YEH_TEH, ARABIC)
    isolated = [gids(shape(c, ARABIC))[0] for c in BEH_YEH_TEH]
    assert joined.base_level == 1 and joined.runs[0].direction == "rtl"
    assert [int(c) for c in joined.glyphs["cluster"]] == [0, 1, 2]  # logical order
    assert all(g != iso for g, iso in zip(gids(joined), isolated))  # init, medi, fina forms
    assert isolated == [ARABIC.glyph_id(c) for c in BEH_YEH_TEH]
    assert len(set(gids(joined))) == 3


def test_devanagari_conjunct():
    s = shape("\u0915\u094d\u0937", DEVA)  # KA + VIRAMA + SSA -> one KSSA conjunct
    assert len(s.glyphs) == 1 and gids(s)[0] != DEVA.glyph_id("\u0915")


def test_mark_positioning_offsets():
    s = shape("x\u0301\u0323", DEJAVU)  # no precomposed form: GPOS places the marks
    assert len(s.glyphs) == 3 and set(s.glyphs["cluster"].tolist()) == {0}
    marks = s.glyphs[1:]
    assert all(marks["x_advance"] == 0) and all(marks["x_offset"] < 0)


def test_mixed_direction_runs():
    s = shape("abc \u0645\u0631\u062d\u0628\u0627 def", DEJAVU, fallback=[ARABIC])
    assert s.base_level == 0
    assert [r.direction for r in s.runs] == ["ltr", "rtl", "ltr"]
    s = shape(BEH_YEH_TEH + " 123", ARABIC)
    assert s.base_level == 1
    assert [(r.direction, r.level) for r in s.runs] == [("rtl", 1), ("ltr", 2)]  # numbers stay LTR


def test_direction_override_is_paragraph_direction():
    s = shape("abc", DEJAVU, direction="rtl")
    assert s.base_level == 1
    assert gids(s) == gids(shape("abc", DEJAVU))  # letters keep their order
    assert shape("123", DEJAVU, direction="rtl").base_level == 1
    assert shape(BEH_YEH_TEH, ARABIC, direction="ltr").base_level == 0


def test_script_and_language_override():
    # Forcing Latin script on Arabic letters disables joining: isolated forms.
    forced = shape(BEH_YEH_TEH, ARABIC, script="latn")
    assert forced.runs[0].script == "Latn"
    assert gids(forced) != gids(shape(BEH_YEH_TEH, ARABIC))
    assert gids(shape("abc", DEJAVU, language="tr")) == gids(shape("abc", DEJAVU))


def test_visual_order_rule_l2():
    assert visual_order([0, 1, 1, 0]) == [0, 2, 1, 3]
    assert visual_order([1, 2, 1]) == [2, 1, 0]
    assert visual_order([0, 0]) == [0, 1]


def test_fallback_picks_first_covering_font():
    ka = "\u0915"
    assert DEJAVU.glyph_id(ka) == 0 and ARABIC.glyph_id(ka) == 0 and DEVA.glyph_id(ka) != 0
    s = shape("a" + ka + "b", DEJAVU, fallback=[ARABIC, DEVA])
    assert s.glyphs["font"].tolist() == [0, 2, 0]
    assert gids(s) == [DEJAVU.glyph_id("a"), DEVA.glyph_id(ka), DEJAVU.glyph_id("b")]
    assert s.fonts[2] is DEVA and s.missing == ()
    # The fallback's advance is in em of its own font.
    assert s.glyphs["x_advance"][1] == pytest.approx(DEVA.advance(DEVA.glyph_id(ka)) / DEVA.units_per_em)


def test_fallback_keeps_context_for_joining():
    s = shape(BEH_YEH_TEH, DEJAVU.__class__(font_dir() / "Cantarell-Regular.otf"), fallback=[ARABIC])
    assert set(s.glyphs["font"].tolist()) == {1}
    assert gids(s) == gids(shape(BEH_YEH_TEH, ARABIC))


def test_missing_codepoints_reported_and_drawn_as_notdef():
    s = shape("a\u4e2d\U0001f9ffb", DEJAVU, fallback=[DEVA])
    assert s.missing == (0x4E2D, 0x1F9FF)
    notdef = [g for g in s.glyphs if g["gid"] == 0]
    assert len(notdef) == 2 and all(g["font"] == 0 for g in notdef)  # primary's .notdef
    assert shape("abc", DEJAVU).missing == ()


def test_variations_reach_harfbuzz():
    light, black = Font(INTER, variations={"wght": 100}), Font(INTER, variations={"wght": 900})
    for f in (light, black):
        s = shape("m", f)
        assert s.glyphs["x_advance"][0] * f.units_per_em == f.advance(f.glyph_id("m"))
    assert shape("m", black).advance > shape("m", light).advance


def test_cache_hits_and_keys():
    clear_shaping_cache()
    a = shape("cache me", DEJAVU)
    b = shape("cache me", DEJAVU)
    info = shaping_cache_info()
    assert a is b and info["hits"] == 1 and info["misses"] == 1
    c = shape("cache me", DEJAVU, features={"liga": False})
    assert c is not a and shaping_cache_info()["misses"] == 2
    # Equal fonts (same bytes, same location) share entries; other locations do not.
    assert shape("m", Font(INTER, variations={"wght": 700})) is shape("m", Font(INTER, variations="Bold"))
    assert shape("m", Font(INTER, variations={"wght": 700})) is not shape("m", Font(INTER))


def test_results_read_only():
    s = shape("abc", DEJAVU)
    with pytest.raises(ValueError):
        s.glyphs["gid"][0] = 1


def test_threads_shape_identically():
    texts = [f"text {i} \u0628\u064a\u062a AV fi" for i in range(40)]
    clear_shaping_cache()
    expected = [gids(shape(t, DEJAVU, fallback=[ARABIC])) for t in texts]
    clear_shaping_cache()
    out = {}

    def work(k):
        out[k] = [gids(shape(t, DEJAVU, fallback=[ARABIC])) for t in texts[k::4] + texts]

    threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for k in range(4):
        assert out[k] == [expected[i] for i in range(k, 40, 4)] + expected


def test_harfbuzz_is_entered_with_the_gil_held():
    """uharfbuzz's HarfBuzz is built single-threaded (HB_NO_MT: non-atomic reference counts), so hbarray's
    ctypes calls keep the GIL: released, two threads shaping one font corrupted the heap (a segfault of the
    suite, issue 25). Checked as behaviour: with forced thread switches off, another thread that wants the
    GIL never runs while a thread is inside HarfBuzz (before the fix it ran inside nearly every call)."""
    from glyphmask import hbarray

    if not hbarray.NATIVE:
        pytest.skip("uharfbuzz's library exports no hb_* symbols: shaping goes through uharfbuzz itself")
    text = (BEH_YEH_TEH + " AV fi ") * 400  # a few ms in hb_shape
    args = (ARABIC, text.encode("utf-32-le"), len(text), 0, len(text), "rtl", None, None, ())
    hbarray.shape_run(*args)  # the shape plan made once, outside the measurement
    calls, stamps, done = [], [], threading.Event()

    def shaper():
        for _ in range(20):
            t0 = time.perf_counter()
            hbarray.shape_run(*args)
            calls.append((t0, time.perf_counter()))
            time.sleep(0)  # the GIL offered to the other thread between calls
        done.set()

    old = sys.getswitchinterval()
    sys.setswitchinterval(30.0)  # no forced switch: the GIL changes hands only where a thread releases it
    try:
        t = threading.Thread(target=shaper)
        t.start()
        while not done.is_set():
            stamps.append(time.perf_counter())
            time.sleep(0)
        t.join()
    finally:
        sys.setswitchinterval(old)
    inside = sum(a < s < b for s in stamps for a, b in calls)
    assert len(calls) == 20 and stamps, (len(calls), len(stamps))
    assert inside == 0, f"the other thread ran {inside} times (of {len(stamps)}) while HarfBuzz shaped"


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"features": {"liga": "no"}}, "features['liga']"),
        ({"features": {"toolong": True}}, "features"),
        ({"features": ["liga"]}, "features"),
        ({"direction": "up"}, "direction"),
        ({"direction": "ttb"}, "direction"),
        ({"language": "??"}, "language"),
        ({"script": "Arabic"}, "script"),
        ({"fallback": 5}, "fallback"),
        ({"fallback": ["No Such Font"]}, "fallback[0]"),
    ],
)
def test_bad_arguments(kwargs, field):
    with pytest.raises(ValueError) as e:
        shape("abc", DEJAVU, **kwargs)
    assert str(e.value).startswith(field)


def test_bad_text():
    with pytest.raises(ValueError, match="text"):
        shape(b"abc", DEJAVU)


# -- arrays straight from HarfBuzz (issue 11) -----------------------------------------------------


@pytest.mark.parametrize(
    "text, font, kw",
    [
        ("The quick brown fox AV fi 0123", DEJAVU, {}),
        ("The quick brown fox AV fi 0123", DEJAVU, {"features": {"liga": False, "kern": False}}),
        (BEH_YEH_TEH + " \u0645\u0631\u062d\u0628\u0627", ARABIC, {}),
        ("\u0915\u094d\u0937 \u0928\u092e\u0938\u094d\u0924\u0947", DEVA, {"language": "hi"}),
        ("Weight wavy", Font(INTER, variations={"wght": 730}), {}),
    ],
)
def test_glyphs_are_those_uharfbuzz_gives(text, font, kw):
    import uharfbuzz as hb

    s = shape(text, font, **kw)
    assert len(s.runs) == 1
    buf = hb.Buffer()
    buf.add_str(text)
    buf.guess_segment_properties()
    buf.direction = s.runs[0].direction
    buf.script = s.runs[0].script
    if "language" in kw:
        buf.language = kw["language"]
    hb.shape(font.hb_font, buf, {t: int(v) for t, v in kw.get("features", {}).items()})
    infos, pos = buf.glyph_infos, buf.glyph_positions
    if s.runs[0].direction == "rtl":
        infos, pos = infos[::-1], pos[::-1]
    inv = 1.0 / font.units_per_em  # stored in em, as font units x (1 / units per em)
    assert gids(s) == [i.codepoint for i in infos]
    assert s.glyphs["cluster"].tolist() == [i.cluster for i in infos]
    for field in ("x_advance", "y_advance", "x_offset", "y_offset"):
        assert s.glyphs[field].tolist() == [getattr(p, field) * inv for p in pos], field


def test_shaping_cache_is_the_lru_class_bounded_by_bytes():
    import glyphmask.shaping as S
    from glyphmask.lru import LRUCache, all_caches

    assert getattr(S, "LRUCache", LRUCache) is LRUCache and type(S._CACHE) is LRUCache  # no LRU of its own
    assert "shaping" in [c.name for c in all_caches()]
    old = S._CACHE.max_bytes
    S._CACHE.resize(max_bytes=60_000, max_entries=S._CACHE.max_entries)
    try:
        for i in range(300):
            shape(f"bounded by bytes {i} " * 8, DEJAVU)
        info = shaping_cache_info()
        assert 0 < info["bytes"] <= 60_000 and info["entries"] < 300 and info["evictions"] > 0
        assert info["max_bytes"] == 60_000
    finally:
        S._CACHE.resize(max_bytes=old, max_entries=S._CACHE.max_entries)


def test_cancelled_shaping_stops():
    from glyphmask.cancel import Cancelled, CancelToken

    t = CancelToken()
    t.cancel()
    text = " ".join(f"abc \u0628\u064a\u062a {i}" for i in range(40))  # 80 runs: checked every 16
    with t, pytest.raises(Cancelled):
        shape(text, DEJAVU, fallback=[ARABIC])


# -- run itemization (issue 15, defect 2) -----------------------------------------------------------


def _font_with_uvs(base: str, pairs: dict) -> Font:
    """A copy of a bundled font whose cmap has a format 14 subtable: {(base cp, selector): glyph name}."""
    import io

    from fontTools.ttLib import TTFont
    from fontTools.ttLib.tables._c_m_a_p import CmapSubtable

    tt = TTFont(str(font_dir() / base))
    sub = CmapSubtable.newSubtable(14)
    sub.platformID, sub.platEncID, sub.language = 0, 5, 0xFF
    sub.cmap, sub.uvsDict = {}, {}
    for (cp, vs), name in pairs.items():
        sub.uvsDict.setdefault(vs, []).append((cp, name))
    tt["cmap"].tables.append(sub)
    out = io.BytesIO()
    tt.save(out)
    return Font(out.getvalue())


def test_variation_selector_stays_with_its_base_cmap14():
    f = _font_with_uvs("DejaVuSans.ttf", {(0x2269, 0xFE00): "A"})  # U+2269 U+FE00 -> the glyph of "A"
    assert f.glyph_id("\u2269") not in (0, f.glyph_id("A"))
    for text in ("\u2269\ufe00", "x \u2269\ufe00 y", "x\u0301 \u2269\ufe00 \u05d0"):
        s = shape(text, f)
        k = text.index("\u2269")
        at = [int(g) for g, c in zip(s.glyphs["gid"], s.glyphs["cluster"]) if c == k]
        assert at == [f.glyph_id("A")], text  # the selector chose the variant, in one cluster
        run = next(r for r in s.runs if r.start <= k < r.end)
        assert run.end >= k + 2  # base and selector in one run
    assert gids(shape("\u2269", f)) == [f.glyph_id("\u2269")]  # without the selector: the default glyph


@pytest.mark.parametrize(
    "text, joined",
    [
        ("12\u0301", "12\u0301"),  # a mark after a common character: one run
        ("abc \u0628\u200d", "\u0628\u200d"),  # ZWJ after an RTL letter at the end of LTR text
        ("\u05d0\u05b8 abc\u0301", "\u05d0\u05b8"),  # Hebrew letter + point, Latin letter + mark
        ("x\u200c\u0915\u094d\u200d\u0937", "\u0915\u094d\u200d"),
    ],
)
def test_inherited_characters_join_the_run_before_them(text, joined):
    s = shape(text, DEJAVU, fallback=[ARABIC, DEVA])
    i = text.index(joined)
    assert any(r.start <= i and r.end >= i + len(joined) for r in s.runs), s.runs
    for r in s.runs:  # no run starts with an inherited character
        assert unicodedata.category(text[r.start]) not in ("Mn", "Me") and text[r.start] not in "\u200c\u200d\ufe00"


def test_zwj_after_arabic_letter_gives_the_joining_form():
    beh = "\u0628"
    isolated = gids(shape(beh, ARABIC))[0]
    s = shape("abc " + beh + "\u200d", ARABIC, fallback=[DEJAVU])
    k = [int(c) for c in s.glyphs["cluster"]].index(4)
    assert int(s.glyphs["font"][k]) == 0 and int(s.glyphs["gid"][k]) != isolated  # the initial form


# -- runaway lookups at HarfBuzz's limits (issue 15 defect 4, issue 21) ------------------------------
#
# Fonts whose GSUB lookups run away: HarfBuzz's operation, nesting and length limits end them and its buffer
# holds a defined, bounded result, the one hb-shape prints (and Pillow+raqm draws). glyphmask shapes them as
# that buffer holds them, with a warning on the result; compared glyph for glyph and position for position
# with hb-shape (Debian's libharfbuzz-bin, .ci/run installs it).

HB_SHAPE = shutil.which("hb-shape")


def _fea_font(fea: str, patch=None) -> bytes:
    """DejaVu Sans with the GSUB of ``fea`` (fontTools feaLib), then ``patch(ttfont)`` applied."""
    from fontTools.feaLib.builder import addOpenTypeFeaturesFromString
    from fontTools.ttLib import TTFont

    tt = TTFont(str(font_dir() / "DejaVuSans.ttf"))
    head = "".join(f"languagesystem {s} dflt;\n" for s in ("DFLT", "latn", "hebr"))
    addOpenTypeFeaturesFromString(tt, head + fea)
    if patch is not None:
        patch(tt)
    out = io.BytesIO()
    tt.save(out)
    return out.getvalue()


def _doubling(n: int) -> str:
    """n lookups, each doubling every 'a' and alef: 2^n glyphs from one, past HarfBuzz's length limit."""
    lookups = "".join(f"lookup D{i} {{ sub a by a a; sub uni05D0 by uni05D0 uni05D0; }} D{i};\n" for i in range(n))
    return lookups + "feature ccmp {\n" + "".join(f"  lookup D{i};\n" for i in range(n)) + "} ccmp;\n"


def _nested(depth: int) -> str:
    """Contextual lookups, each calling the one below twice at the same glyph: 2^depth calls of the
    innermost (a -> b, alef -> bet), past HarfBuzz's operation limit; feaLib alone, no self-reference."""
    out = ["lookup N0 { sub a by b; sub uni05D0 by uni05D1; } N0;"]
    out += [
        f"lookup N{k} {{ sub [a b uni05D0 uni05D1]' lookup N{k - 1} lookup N{k - 1}; }} N{k};"
        for k in range(1, depth + 1)
    ]
    return "\n".join(out) + f"\nfeature ccmp {{ lookup N{depth}; }} ccmp;\n"


#: A contextual lookup that calls a -> b and then itself at the same glyph: it recurses until HarfBuzz's
#: nesting limit. feaLib refuses a lookup that names itself, so its second record is pointed at it after.
_SELF = (
    "lookup S { sub a by b; sub uni05D0 by uni05D1; } S;\n"
    "lookup R { sub [a b uni05D0 uni05D1]' lookup S lookup S; } R;\nfeature ccmp { lookup R; } ccmp;\n"
)


def _point_at_itself(tt) -> None:
    lookups = tt["GSUB"].table.LookupList.Lookup
    last = len(lookups) - 1
    for st in lookups[last].SubTable:
        for rec in st.SubstLookupRecord[1:]:
            rec.LookupListIndex = last


#: name -> (font bytes, texts whose result Debian's hb-shape with its own (older) HarfBuzz prints too).
#: The limits moved between HarfBuzz versions: 6.0 allows 64 glyphs per character (at least 16,384),
#: 15.0 256 (at least 65,536), and 15.0 stops the whole buffer at the first limit where 6.0 goes on to
#: the next glyph; where they differ, glyphmask's result is its own HarfBuzz's, as that one's hb-shape prints.
RUNAWAY = {
    "doubling": (lambda: _fea_font(_doubling(24)), ()),
    "nested": (lambda: _fea_font(_nested(40)), ("a", "xay", "aaaa", "\u05d0\u05d0\u05d2")),
    "self": (lambda: _fea_font(_SELF, _point_at_itself), ("a", "xay", "\u05d0")),
}
RUNAWAY_TEXTS = ("a", "xay", "aaaa", "x" + "a" * 100 + "y", "\u05d0", "\u05d0\u05d0\u05d2")


@pytest.fixture(scope="module")
def runaway_fonts(tmp_path_factory):
    """name -> font file (hb-shape reads files)."""
    d = tmp_path_factory.mktemp("runaway")
    paths = {}
    for name, (make, _) in RUNAWAY.items():
        paths[name] = d / f"{name}.ttf"
        paths[name].write_bytes(make())
    return paths


def _same_harfbuzz_env() -> dict | None:
    """hb-shape's environment to run it on glyphmask's own HarfBuzz (uharfbuzz's library, preloaded with the
    libpython it needs); None where Python is not a shared library."""
    import sysconfig

    import uharfbuzz

    lib = os.path.join(sysconfig.get_config_var("LIBDIR") or "", sysconfig.get_config_var("LDLIBRARY") or "")
    if not sysconfig.get_config_var("Py_ENABLE_SHARED") or not os.path.exists(lib):
        return None
    return {**os.environ, "LD_PRELOAD": f"{lib} {uharfbuzz._harfbuzz.__file__}"}


def _hb_shape_rows(path, text: str, tmp_path, env=None) -> list:
    """hb-shape's glyphs (gid, cluster, x_advance, y_advance, x_offset, y_offset) in its (visual) order."""
    tf = tmp_path / "text.txt"
    tf.write_text(text, encoding="utf-8")
    cmd = [HB_SHAPE, "--no-glyph-names", "--output-format=json", f"--text-file={tf}", str(path)]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=120, env=env)
    assert r.returncode == 0, r.stderr[-2000:]
    if env is not None:  # the preload took: hb-shape says it runs on another HarfBuzz than it was built with
        import uharfbuzz

        v = subprocess.run([HB_SHAPE, "--version"], capture_output=True, text=True, env=env, timeout=60).stdout
        assert uharfbuzz.version_string() in v, v
    return [(d["g"], d["cl"], d["ax"], d["ay"], d["dx"], d["dy"]) for d in json.loads(r.stdout)]


def _rows(s) -> list:
    """glyphmask's shaping of a one-run text as hb-shape prints it: font units, visual order."""
    assert len(s.runs) == 1
    u = s.fonts[0].units_per_em
    rows = [
        (
            int(g["gid"]),
            int(g["cluster"]),
            *(round(float(g[k]) * u) for k in ("x_advance", "y_advance", "x_offset", "y_offset")),
        )
        for g in s.glyphs
    ]
    return rows[::-1] if s.runs[0].direction == "rtl" else rows


@pytest.mark.skipif(HB_SHAPE is None, reason="hb-shape is missing: apt-get install libharfbuzz-bin (.ci/run does)")
@pytest.mark.parametrize("name", list(RUNAWAY))
def test_runaway_lookups_shape_as_hb_shape_prints(name, runaway_fonts, tmp_path):
    path = runaway_fonts[name]
    font = Font(str(path))
    env = _same_harfbuzz_env()
    if env is None and not RUNAWAY[name][1]:
        pytest.skip("Python is not a shared library: hb-shape cannot run on glyphmask's HarfBuzz, and its own differs")
    for text in RUNAWAY_TEXTS:
        s = shape(text, font)
        assert len(s.warnings) == 1, (text, s.warnings)
        w = s.warnings[0]
        assert (w.font, w.start, w.end, w.glyphs) == (font.family, 0, len(text), len(s.glyphs))
        assert font.family in str(w) and "HarfBuzz's shaping limit" in str(w)
        rows = _rows(s)
        assert 0 < len(rows) <= 256 * len(text) + 65536  # HarfBuzz 15: max-length factor 256, minimum 65,536
        if env is not None:
            assert rows == _hb_shape_rows(path, text, tmp_path, env), (name, text)
        if text in RUNAWAY[name][1]:
            assert rows == _hb_shape_rows(path, text, tmp_path), (name, text)


def test_runaway_results_are_what_the_lookups_make():
    """Independently of hb-shape: the doubling font's buffer holds only a's (as many as HarfBuzz's length
    limit let through), the recursing ones the substitution their innermost lookup makes (a -> b)."""
    a, b, x, y = (DEJAVU.glyph_id(c) for c in "abxy")
    dbl = Font(RUNAWAY["doubling"][0]())
    s = shape("xay", dbl)
    assert gids(s)[0] == x and gids(s)[-1] == y and set(gids(s)[1:-1]) == {a} and len(s.glyphs) >= 16384 + 2
    assert set(s.glyphs["cluster"][1:-1].tolist()) == {1}
    for name in ("nested", "self"):
        assert gids(shape("xay", Font(RUNAWAY[name][0]()))) == [x, b, y], name
    assert not shape("xby", dbl).warnings  # text the lookups do not touch: no limit, no warning


def test_runaway_lookup_is_drawn_and_reported_on_the_layout():
    from glyphmask.layout import layout_text
    from glyphmask.text import render_text

    font = Font(RUNAWAY["nested"][0]())
    lay = layout_text("ok\nxay", font, 16)
    assert [(w.start, w.end) for w in lay.warnings] == [(3, 6)]  # indices into the whole text
    ref = render_text("ok\nxby", font, 16, width=64, height=48)  # what the lookups make: b for a
    got = render_text("ok\nxay", font, 16, width=64, height=48)
    assert np.array_equal(got.array, ref.array) and got.array[..., 3].any()
    dbl = Font(RUNAWAY["doubling"][0]())
    im = render_text("xay", dbl, 16, width=100, height=24)  # 65,538 glyphs, drawn within the canvas
    assert (im.width, im.height) == (100, 24) and im.array[..., 3].any()
    assert layout_text("xay", dbl, 16).warnings[0].glyphs == 65538


def test_cli_draws_a_runaway_font_and_warns_on_stderr(tmp_path):
    font = tmp_path / "nested.ttf"
    font.write_bytes(RUNAWAY["nested"][0]())
    out = tmp_path / "t.png"
    cmd = [sys.executable, "-m", "glyphmask", "text", "xay", "--font", str(font), "-o", str(out)]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0 and out.exists(), r.stderr[-2000:]
    assert r.stderr.strip().splitlines() == [
        "glyphmask: warning: " + str(layout_text("xay", Font(str(font)), 16).warnings[0])
    ], r.stderr


_BOUNDS_PROBE = textwrap.dedent("""
    import json, resource, sys, time
    from glyphmask.font import Font
    from glyphmask.layout import layout_text
    from glyphmask.text import render_text

    fonts = [Font(p) for p in sys.argv[1:]]
    for f in fonts:  # compile and warm up on the short text first
        render_text("xay", f, 16, width=64, height=24)
    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    with open("/proc/self/statm") as fh:
        vm = int(fh.read().split()[0]) * resource.getpagesize()
    resource.setrlimit(resource.RLIMIT_AS, (vm + (1 << 30), vm + (1 << 30)))  # 1 GiB more address space
    out = []
    for f in fonts:
        t0 = time.process_time()
        text = "x" + "a" * 1000 + "y"
        lay = layout_text(text, f, 16)
        render_text(text, f, 16, width=200, height=24)
        out.append({"seconds": time.process_time() - t0, "glyphs": len(lay), "warnings": len(lay.warnings)})
    for r in out:
        r["rss_growth_kib"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - rss0
    print(json.dumps(out))
""")


def test_runaway_lookups_end_in_bounded_time_and_memory(runaway_fonts):
    """A fresh process, its address space limited to 1 GiB past its warmed-up size: 1,002 characters of each
    runaway font lay out and draw in under 5 s of CPU, RSS growing by less than 256 MiB (the doubling font
    gives HarfBuzz's 256 glyphs per character: 256,002)."""
    names = list(RUNAWAY)
    r = subprocess.run(
        [sys.executable, "-c", _BOUNDS_PROBE, *(str(runaway_fonts[n]) for n in names)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr[-2000:]
    res = dict(zip(names, json.loads(r.stdout.strip().splitlines()[-1])))
    assert res["doubling"]["glyphs"] <= 256 * 1002 and res["nested"]["glyphs"] == 1002, res
    for name, m in res.items():
        assert m["warnings"] == 1 and m["seconds"] < 5 and m["rss_growth_kib"] < 256 * 1024, (name, m)


@pytest.mark.parametrize(
    "text, font, kw",
    [
        ("The quick brown fox AV fi 0123", DEJAVU, {"feats": (("liga", 0), ("kern", 0))}),
        (BEH_YEH_TEH + " \u0645\u0631\u062d\u0628\u0627", ARABIC, {"direction": "rtl", "script": "Arab"}),
        ("\u0915\u094d\u0937 \u0928\u092e\u0938\u094d\u0924\u0947", DEVA, {"language": "hi"}),
        ("Weight wavy", Font(INTER, variations={"wght": 730}), {}),
        *[("xaay", Font(make()), {"limited": True}) for make, _ in RUNAWAY.values()],  # as HarfBuzz's limits left it
    ],
)
def test_fallback_shaper_equals_the_ctypes_path(text, font, kw):
    """Where uharfbuzz's library does not export hb_* (hbarray.NATIVE false), runs go through
    uharfbuzz.shape: same rows as the ctypes path, context included (a run inside a longer text)."""
    from glyphmask import hbarray

    ctx = "(" + text + ")"
    utf32 = ctx.encode("utf-32-le")
    args = (
        font,
        utf32,
        len(ctx),
        1,
        len(ctx) - 1,
        kw.get("direction", "ltr"),
        kw.get("script"),
        kw.get("language"),
        kw.get("feats", ()),
    )
    a = hbarray.shape_run_uharfbuzz(*args)
    assert len(a[0]) > 0 and a.limited == kw.get("limited", False)
    if hbarray.NATIVE:
        b = hbarray.shape_run(*args)
        assert np.array_equal(a[0][:, [0, 2]], b[0][:, [0, 2]]) and np.array_equal(a[1][:, :4], b[1][:, :4])
        assert b.limited == a.limited


def test_shape_through_the_fallback_matches(monkeypatch):
    from glyphmask import hbarray
    from glyphmask.shaping import clear_shaping_cache

    text = "Fallback AV fi " + BEH_YEH_TEH
    clear_shaping_cache()
    native = shape(text, DEJAVU, fallback=[ARABIC]).glyphs.copy()
    monkeypatch.setattr(hbarray, "NATIVE", False)
    clear_shaping_cache()
    try:
        assert np.array_equal(shape(text, DEJAVU, fallback=[ARABIC]).glyphs, native)
    finally:
        clear_shaping_cache()


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"features": {"liga\n": 1}}, "features"),
        ({"language": "en\n"}, "language"),
    ],
)
def test_trailing_newline_is_not_a_valid_tag(kwargs, field):
    with pytest.raises(ValueError) as e:
        shape("abc", DEJAVU, **kwargs)
    assert str(e.value).startswith(field)
