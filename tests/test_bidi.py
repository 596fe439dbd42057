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

DATA = Path(__file__).parent / "data"
CODE = {name: i for i, name in enumerate(CLASS_NAMES)}
X = 255     # a level the file gives as 'x' (the character is removed by rule X9)


def _lines(name):
    with gzip.open(DATA / name, "rt", encoding="utf-8") as f:
        for line in f:
            line = line.split("#")[0].strip()
            if line:
                yield line


@numba.njit(cache=True, nogil=True)
def _run_cases(t0, bid, btype, start, base, want_para, want_levels, want_order):
    """Case i is characters start[i]:start[i + 1]: rules P1-I2, then L1 and L2 on one line (the
    whole paragraph), as glyphmask.bidi.resolve, line_levels and reorder do. want_levels is X where
    the file says 'x'; want_order lists the characters that are not removed. Returns per case
    0 (pass), 1 (paragraph level), 2 (levels) or 3 (order)."""
    status = np.zeros(base.size, np.int64)
    o = 0
    for i in range(base.size):
        a, b = start[i], start[i + 1]
        lev = np.zeros(b - a, np.uint8)
        para = bidi._resolve(t0[a:b], bid[a:b], btype[a:b], base[i], lev)
        bidi._line_l1(t0[a:b], lev, para)
        if want_para[i] >= 0 and para != want_para[i]:
            status[i] = 1
        for j in range(a, b):
            w = want_levels[j]
            if bidi._removed(t0[j]) != (w == X) or (w != X and lev[j - a] != w):
                status[i] = 2
        kept = np.flatnonzero(want_levels[a:b] != X)
        order = kept[bidi._reorder(lev[kept])]
        for j in range(kept.size):
            if order[j] != want_order[o + j] and status[i] == 0:
                status[i] = 3
        o += kept.size
    return status


class _Cases:
    """Flat arrays of many cases, for _run_cases."""

    def __init__(self):
        self.cls, self.start, self.base, self.para, self.levels, self.order, self.label = [], [0], [], [], [], [], []

    def add(self, cls, base, para, levels, order, label):
        self.cls += cls
        self.start.append(len(self.cls))
        self.base.append(base)
        self.para.append(para)
        self.levels += levels
        self.order += order
        self.label.append(label)

    def run(self, bid=None, btype=None):
        t0 = np.array(self.cls, np.uint8)
        n = t0.size
        bid = np.zeros(n, np.int64) if bid is None else bid
        btype = np.zeros(n, np.uint8) if btype is None else btype
        status = _run_cases(t0, bid, btype, np.array(self.start, np.int64), np.array(self.base, np.int64),
                            np.array(self.para, np.int64), np.array(self.levels, np.uint8),
                            np.array(self.order, np.int64))
        bad = np.flatnonzero(status)
        what = {1: "paragraph level", 2: "levels", 3: "order"}
        return len(self.base), [f"{self.label[i]}: wrong {what[int(status[i])]}" for i in bad[:10].tolist()], bad.size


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
            cls = [CODE[c] for c in seq.split()]
            for bit, base in ((1, -1), (2, 0), (4, 1)):
                if int(bits, 16) & bit:
                    cases.add(cls, base, -1, want_levels, want_order, f"{seq}; paragraph {base}")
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
        cases.add([0] * len(cp), (0, 1, -1)[int(direction)], int(para), _levels(levels),
                  [int(x) for x in order.split()], f"{points}; {direction}")
    cp = np.array(cps, np.int64)
    t0, bid, btype = np.empty(cp.size, np.uint8), np.empty(cp.size, np.int64), np.empty(cp.size, np.uint8)
    bidi._classify(cp, bidi._STAGE1, bidi._STAGE2, bidi._BR_CP, bidi._BR_ID, bidi._BR_TYPE, t0, bid, btype)
    cases.cls = t0.tolist()
    count, bad, nbad = cases.run(bid, btype)
    assert count > 90_000
    assert nbad == 0, f"{nbad} of {count} failed, e.g.\n" + "\n".join(bad)
