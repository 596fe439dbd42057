"""Bidi (UAX #9): every line of the UCD conformance files, and the layout of mixed-direction text.

The conformance cases run through glyphmask.bidi's kernels in one compiled loop (_run_cases):
780 000 cases one Python call each would take most of a minute.
"""

import gzip
from pathlib import Path

import numba
import numpy as np
import pytest

from glyphmask import bidi
from glyphmask.bidi import CLASS_NAMES
from glyphmask.font import default_font
from glyphmask.layout import layout_text
from glyphmask.shaping import shape

DATA = Path(__file__).parent / "data"
CODE = {name: i for i, name in enumerate(CLASS_NAMES)}
X = 255  # a level the file gives as 'x' (the character is removed by rule X9)


def _lines(name):
    with gzip.open(DATA / name, "rt", encoding="utf-8") as f:
        for line in f:
            line = line.split("#")[0].strip()
            if line:
                yield line


BASES = (-1, 0, 1)  # bit k of a case's bitset: paragraph level auto (P2/P3), 0 (LTR), 1 (RTL)


@numba.njit(cache=True, nogil=True)
def _run_cases(t0, bid, btype, start, bits, want_para, want_levels, want_order):
    """Case i is characters start[i]:start[i + 1], run under each paragraph level its bitset names:
    rules P1-I2, then L1 and L2 on one line (the whole paragraph), as glyphmask.bidi.resolve,
    line_levels and reorder do. want_levels is X where the file says 'x'; want_order lists the
    characters that are not removed. Returns per case and level 0 (pass or not asked for),
    1 (wrong paragraph level), 2 (levels) or 3 (order)."""
    status = np.zeros((bits.size, 3), np.int64)
    o = 0
    for i in range(bits.size):
        a, b = start[i], start[i + 1]
        kept = np.flatnonzero(want_levels[a:b] != X)
        for k in range(3):
            if not bits[i] & (1 << k):
                continue
            lev = np.zeros(b - a, np.uint8)
            para = bidi._resolve(t0[a:b], bid[a:b], btype[a:b], BASES[k], lev)
            bidi._line_l1(t0[a:b], lev, para)
            if want_para[i] >= 0 and para != want_para[i]:
                status[i, k] = 1
            for j in range(a, b):
                w = want_levels[j]
                if bidi._removed(t0[j]) != (w == X) or (w != X and lev[j - a] != w):
                    status[i, k] = 2
            order = kept[bidi._reorder(lev[kept])]
            for j in range(kept.size):
                if order[j] != want_order[o + j] and status[i, k] == 0:
                    status[i, k] = 3
        o += kept.size
    return status


class _Cases:
    """Flat arrays of many cases, for _run_cases."""

    def __init__(self):
        self.cls, self.start, self.bits, self.para, self.levels, self.order, self.label = [], [0], [], [], [], [], []

    def add(self, cls, bits, para, levels, order, label):
        self.cls += cls
        self.start.append(len(self.cls))
        self.bits.append(bits)
        self.para.append(para)
        self.levels += levels
        self.order += order
        self.label.append(label)

    def run(self, bid=None, btype=None):
        """(number of case-level pairs run, up to 10 failure messages, number of failures)."""
        t0 = np.array(self.cls, np.uint8)
        n = t0.size
        bid = np.zeros(n, np.int64) if bid is None else bid
        btype = np.zeros(n, np.uint8) if btype is None else btype
        bits = np.array(self.bits, np.int64)
        status = _run_cases(
            t0,
            bid,
            btype,
            np.array(self.start, np.int64),
            bits,
            np.array(self.para, np.int64),
            np.array(self.levels, np.uint8),
            np.array(self.order, np.int64),
        )
        count = int(sum(((bits >> k) & 1).sum() for k in range(3)))
        what = {1: "paragraph level", 2: "levels", 3: "order"}
        bad = np.argwhere(status)
        return (
            count,
            [f"{self.label[i]}, paragraph {BASES[k]}: wrong {what[int(status[i, k])]}" for i, k in bad[:10].tolist()],
            len(bad),
        )


def _levels(field):
    return [X if v == "x" else int(v) for v in field.split()]


def test_unicode_versions_match():
    for name in ("BidiTest.txt.gz", "BidiCharacterTest.txt.gz"):
        with gzip.open(DATA / name, "rt", encoding="utf-8") as f:
            assert f.readline().strip().endswith(f"-{bidi.UNICODE_VERSION}.txt")
    assert (DATA / "UNICODE-LICENSE.txt").exists()


def test_bidi_test_txt():
    """BidiTest.txt: class sequences, each under every paragraph level its bitset names."""
    cases = _Cases()
    want_levels = want_order = None
    for line in _lines("BidiTest.txt.gz"):
        if line.startswith("@Levels:"):
            want_levels = _levels(line[8:])
        elif line.startswith("@Reorder:"):
            want_order = [int(x) for x in line[9:].split()]
        elif not line.startswith("@"):
            seq, bits = line.split(";")
            cases.add([CODE[c] for c in seq.split()], int(bits, 16), -1, want_levels, want_order, seq)
    count, bad, nbad = cases.run()
    assert count > 770_000
    assert nbad == 0, f"{nbad} of {count} failed, e.g.\n" + "\n".join(bad)


def test_bidi_character_test_txt():
    """BidiCharacterTest.txt: code points (brackets, numbers, isolates) with a paragraph direction."""
    cases = _Cases()
    cps = []
    for line in _lines("BidiCharacterTest.txt.gz"):
        points, direction, para, levels, order = line.split(";")
        cp = [int(c, 16) for c in points.split()]
        cps += cp
        cases.add(
            [0] * len(cp),
            (2, 4, 1)[int(direction)],
            int(para),
            _levels(levels),
            [int(x) for x in order.split()],
            f"{points}; {direction}",
        )
    cp = np.array(cps, np.int64)
    t0, bid, btype = np.empty(cp.size, np.uint8), np.empty(cp.size, np.int64), np.empty(cp.size, np.uint8)
    bidi._classify(cp, bidi._STAGE1, bidi._STAGE2, bidi._BR_CP, bidi._BR_ID, bidi._BR_TYPE, t0, bid, btype)
    cases.cls = t0.tolist()
    count, bad, nbad = cases.run(bid, btype)
    assert count > 90_000
    assert nbad == 0, f"{nbad} of {count} failed, e.g.\n" + "\n".join(bad)


# -- the API and what layout makes of it ----------------------------------------------------

HEB = "\u05e9\u05dc\u05d5\u05dd"  # שלום


def _line_clusters(lay):
    return [lay.glyphs["cluster"][ln.glyph_start : ln.glyph_end].tolist() for ln in lay.lines]


def test_brackets_pair_in_rtl_paragraph_and_are_mirrored():
    # The case: FriBidi shows "def (abc) שלום"; without N0 it was "abc) def (שלום".
    text = HEB + " (abc) def"
    levels, base = bidi.paragraph_levels(text)
    assert base == 1 and levels.tolist() == [1, 1, 1, 1, 1, 1, 2, 2, 2, 1, 1, 2, 2, 2]
    lay = layout_text(text, size=20)
    assert _line_clusters(lay) == [[11, 12, 13, 10, 9, 6, 7, 8, 5, 4, 3, 2, 1, 0]]
    font = default_font()
    names = [font.glyph_name(int(g)) for g in lay.glyphs["gid"]]
    # HarfBuzz mirrors in right-to-left runs: the logical ")" (cluster 9) draws as "(".
    assert names[4] == "parenleft" and names[8] == "parenright"
    xs = lay.glyphs["x"].tolist()
    assert xs == sorted(xs)


def test_reordering_is_per_line_after_wrapping():
    first = "\u05d0\u05d1\u05d2 abc"
    text = first + " def \u05d3\u05d4\u05d5"  # RTL paragraph: אבג abc def דהו
    width = layout_text(first, size=20).lines[0].width + 1
    lay = layout_text(text, size=20, max_width=width)
    assert [text[ln.start : ln.end] for ln in lay.lines] == [first, "def \u05d3\u05d4\u05d5"]
    # Each line on its own: its first logical word at its right end.
    assert _line_clusters(lay) == [[4, 5, 6, 3, 2, 1, 0], [14, 13, 12, 11, 8, 9, 10]]


def test_trailing_whitespace_and_tabs_take_the_paragraph_level():
    # L1: a tab is a segment separator; in an RTL paragraph the segments run right to left.
    lay = layout_text("abc\tdef", size=20, direction="rtl")
    assert _line_clusters(lay) == [[4, 5, 6, 3, 0, 1, 2]]
    # L1 at a line end: a figure space (WS, no break) ending a line of an LTR paragraph takes
    # level 0 there, though between two Hebrew words it resolved to 1: it is drawn last.
    text = "abc \u05d0\u05d1\u05d2\u2007 \u05d3\u05d4\u05d5"
    assert bidi.paragraph_levels(text)[0][7] == 1
    width = layout_text("abc \u05d0\u05d1\u05d2\u2007", size=20).lines[0].width + 1
    lay = layout_text(text, size=20, max_width=width)
    assert _line_clusters(lay) == [[0, 1, 2, 3, 6, 5, 4, 7], [11, 10, 9]]
    lv = bidi.line_levels([1, 1, 2, 2, 1, 1], bidi.classes("\u05d0 a\u2069\t "), 1)
    assert lv.tolist() == [1, 1, 2, 1, 1, 1]


def test_explicit_isolates_and_numbers():
    # An RLI ... PDI isolate keeps its content from reordering with the text around it.
    text = "a \u2067\u05d0 1\u2069 b"
    levels, base = bidi.paragraph_levels(text)
    assert base == 0 and levels.tolist() == [0, 0, 0, 1, 1, 2, 0, 0, 0]
    assert bidi.paragraph_level("\u2067\u05d0\u2069 b") == 0  # P2 skips isolates
    assert bidi.paragraph_level("\u05d0 b") == 1 and bidi.paragraph_level("123") == 0
    assert shape(text, default_font()).levels.tolist() == levels.tolist()


def test_pure_ltr_skips_the_algorithm():
    for text in (
        "plain ASCII",
        "Caf\u00e9 na\u00efve \u2014 50 \u20ac",
        "\u4e2d\u6587 \u0939\u093f\u0928\u094d\u0926\u0940",
    ):
        assert bidi.is_trivial(text)
        levels, base = bidi.paragraph_levels(text)
        assert base == 0 and not levels.any() and levels.size == len(text)
    for text in ("\u05d0", "\u0661", "a\u202eb", "a\u2068b"):  # R, AN, RLO, FSI
        assert not bidi.is_trivial(text)
    # The trivial answer is the algorithm's answer.
    t = "Caf\u00e9 \u2014 50 \u20ac"
    assert bidi.resolve(bidi.classes(t), 0)[0].tolist() == [0] * len(t)


def test_deep_nesting_and_odd_input_stay_bounded():
    levels, _ = bidi.paragraph_levels("\u202b" * 300 + "a" + "\u202c" * 300)  # RLE x 300
    assert levels.max() <= bidi.MAX_DEPTH + 1
    levels, _ = bidi.paragraph_levels("\u2068" * 5000 + "\u05d0")  # FSI x 5000
    assert levels.max() <= bidi.MAX_DEPTH + 1
    assert bidi.paragraph_levels("(" * 200 + "\u05d0" + ")" * 200)[0].size == 401  # > 63 open brackets
    assert bidi.paragraph_levels("\ud800\u05d0")[0].tolist() == [0, 1]  # lone surrogate: L
    for base in (None, 0, 1):
        lv, para = bidi.paragraph_levels("", base)
        assert lv.size == 0 and para == (base or 0)
    assert bidi.paragraph_levels("\u05d0\nabc")[0].tolist() == [1, 1, 0, 0, 0]  # P1: own levels


@pytest.mark.parametrize(
    "call,field",
    [
        (lambda: bidi.resolve([0, 99]), "cls"),
        (lambda: bidi.resolve([[0]]), "cls"),
        (lambda: bidi.paragraph_levels("a", base=2), "base"),
        (lambda: bidi.resolve([0], bracket_ids=[0, 0]), "bracket_ids"),
        (lambda: bidi.line_levels([0, 0], [0], 0), "levels"),
        (lambda: bidi.reorder([[0]]), "levels"),
        (lambda: bidi.resolve([-1]), "cls"),
        (lambda: bidi.reorder([10**9]), "levels"),  # would be a billion passes of L2
        (lambda: bidi.reorder(["a"]), "levels"),
        (lambda: bidi.line_levels([0], [0], None), "base"),
        (lambda: bidi.paragraph_levels(b"abc"), "text"),
        (lambda: bidi.paragraph_level(None), "text"),
    ],
)
def test_bad_input_names_the_field(call, field):
    with pytest.raises(ValueError, match=field):
        call()
