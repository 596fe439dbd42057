"""Layout: shaped text -> lines, wrapping, alignment and positioned glyphs in pixels.

Coordinates are pixels, y down. A glyph's (x, y) is its pen position (the
baseline origin); font point (u, v) of that glyph lands at
(x + u*s, y - v*s) with s = size / units_per_em of the glyph's font.

>>> lay = layout_text("Hello world", size=20, max_width=60)
>>> [lay.text[l.start:l.end] for l in lay.lines]
['Hello', 'world']
>>> all(l.width <= 60 for l in lay.lines)
True
>>> round(lay.lines[1].baseline - lay.lines[0].baseline, 3)   # DejaVu Sans line spacing at 20 px
23.281
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from . import bidi, config
from .shaping import (LRUCache, check_direction, check_features, check_fonts, check_language,
                      check_script, shape_checked)

__all__ = ["layout_text", "Layout", "Line", "PositionedGlyph", "LAYOUT_DTYPE", "MAX_SIZE",
           "layout_cache_info", "clear_layout_cache"]

#: Largest accepted size, pixels per em.
MAX_SIZE = 2048.0

#: Per positioned glyph: index into Layout.fonts, glyph id, pen position (px, y
#: down), cluster (index into Layout.text of its first character), line index.
LAYOUT_DTYPE = np.dtype([("font", np.uint16), ("gid", np.uint32), ("x", np.float64), ("y", np.float64),
                         ("cluster", np.int32), ("line", np.int32)])

#: Entries kept by the layout cache (a tunable; config.LAYOUT_CACHE_ENTRIES wins).
LAYOUT_CACHE_ENTRIES = getattr(config, "LAYOUT_CACHE_ENTRIES", 1024)
_CACHE = LRUCache(LAYOUT_CACHE_ENTRIES)

_ALIGNS = ("left", "center", "right")
# Line separators, as str.splitlines knows them; "\r\n" counts once.
_NEWLINE = re.compile(r"\r\n|[\n\r\x0b\x0c\x1c\x1d\x1e\x85\u2028\u2029]")
# Breaking spaces (no-break spaces U+00A0, U+2007, U+202F are deliberately absent).
_SPACES = frozenset(" \t\u1680\u2000\u2001\u2002\u2003\u2004\u2005\u2006\u2008\u2009\u200a\u205f\u3000")
_HYPHENS = frozenset("-\u00ad\u2010\u2012\u2013")
# CJK characters that may not start a line (closing marks, small kana) or end one (opening marks).
_NO_START = frozenset("、。，．：；？！）」』】〉》〕〗〙〛］｝ー・ぁぃぅぇぉっゃゅょゎァィゥェォッャュョヮヵヶ々〻…‥")
_NO_END = frozenset("（「『【〈《〔〖〘〚［｛")


class Line(NamedTuple):
    """One laid-out line. [start, end) indexes Layout.text (trailing spaces excluded)."""
    index: int
    start: int
    end: int
    baseline: float       # y of the baseline, px
    x: float              # left edge of the line's advance box, px
    width: float          # advance width (letter spacing included), px
    glyph_start: int      # this line's glyphs are Layout.glyphs[glyph_start:glyph_end]
    glyph_end: int


class PositionedGlyph(NamedTuple):
    font: object          # glyphmask.font.Font
    gid: int
    x: float
    y: float


@dataclass(frozen=True)
class Layout:
    """Positioned glyphs, lines and bounds of a laid-out text (immutable; cached).

    ``glyphs`` is a read-only structured array (LAYOUT_DTYPE), in drawing order
    (left to right within each line). ``ink_bounds`` is (x0, y0, x1, y1) in px
    from the glyph outlines' tight bounds, or None when nothing has ink;
    ``bounds`` is the advance box: from the leftmost line start to the rightmost
    line end, and from the first line's ascender to the last line's descender.
    ``missing`` lists the code points (ints, sorted) that no font could map.
    """
    text: str
    size: float
    fonts: tuple
    glyphs: np.ndarray
    lines: tuple
    ink_bounds: tuple | None
    bounds: tuple
    missing: tuple
    origin: tuple
    line_spacing: float   # baseline to baseline, px (line_height included)

    def __len__(self) -> int:
        return int(self.glyphs.size)

    def glyph_list(self) -> list[PositionedGlyph]:
        """The glyphs as (font, gid, x, y) tuples."""
        fonts = self.fonts
        return [PositionedGlyph(fonts[f], int(g), float(x), float(y))
                for f, g, x, y in zip(self.glyphs["font"].tolist(), self.glyphs["gid"].tolist(),
                                      self.glyphs["x"].tolist(), self.glyphs["y"].tolist())]

    @property
    def width(self) -> float:
        return self.bounds[2] - self.bounds[0]

    @property
    def height(self) -> float:
        return self.bounds[3] - self.bounds[1]


def layout_cache_info() -> dict:
    return _CACHE.info()


def clear_layout_cache() -> None:
    _CACHE.clear()


# -- argument checks ------------------------------------------------------------------

def _number(name, value, *, lo=-math.inf, hi=math.inf, lo_open=False, allowed=None) -> float:
    ok = not isinstance(value, bool) and isinstance(value, (int, float, np.integer, np.floating))
    v = float(value) if ok else math.nan
    if not ok or not math.isfinite(v) or v > hi or v < lo or (lo_open and v == lo):
        raise ValueError(f"{name}: got {value!r}, expected {allowed}")
    return v


def _check_origin(origin):
    if origin is None:
        return None
    try:
        x, y = origin
    except (TypeError, ValueError):
        raise ValueError(f"origin: got {origin!r}, expected None or (x, y) in px") from None
    return (_number("origin[0]", x, allowed="a finite number (px)"),
            _number("origin[1]", y, allowed="a finite number (px)"))


# -- line breaking --------------------------------------------------------------------

def _is_cjk(c: str) -> bool:
    o = ord(c)
    return (0x2E80 <= o <= 0x9FFF and o != 0x3000) or 0xF900 <= o <= 0xFAFF or 0xFF00 <= o <= 0xFFEF \
        or 0x20000 <= o <= 0x3FFFF


def _break_opportunities(t: str) -> list[int]:
    """Positions k where a new line may start: after spaces, after a hyphen inside a
    word, after a zero-width space, and between CJK characters (with a few kinsoku rules)."""
    out = []
    for k in range(1, len(t)):
        p, c = t[k - 1], t[k]
        if c in _SPACES:
            continue
        if p in _SPACES or p == "\u200b":
            out.append(k)
        elif p in _HYPHENS:
            if k >= 2 and t[k - 2].isalnum() and c.isalnum():
                out.append(k)
        elif (_is_cjk(p) or _is_cjk(c)) and c not in _NO_START and p not in _NO_END:
            out.append(k)
    return out


def _rstrip_spaces(t: str, a: int, b: int) -> int:
    while b > a and t[b - 1] in _SPACES:
        b -= 1
    return b


# -- layout ---------------------------------------------------------------------------

def layout_text(text: str, font=None, size: float = 16.0, *, origin=None, max_width=None, align: str = "left",
                line_height: float = 1.0, letter_spacing: float = 0.0, features=None, direction=None,
                language=None, script=None, fallback=()) -> Layout:
    """Shape and lay out ``text``: explicit newlines, wrapping, alignment, spacing.

    - ``font``: a Font, a path or a bundled font name (None: DejaVu Sans); ``fallback``:
      fonts tried, in order, for clusters ``font`` cannot map.
    - ``size``: pixels per em, 0 < size <= 2048 (fractional sizes are exact).
    - ``origin``: pen position (x, y) of the first line's baseline, px, y down. Default
      (0, ascender): the first line's ascender at y = 0, so ink starts near the top.
    - ``max_width``: wrap lines at break opportunities (spaces, hyphens, between CJK
      characters) so none is wider, in px; a single word wider than it overflows on
      its own line. Trailing spaces of every line are dropped and not measured.
    - ``align``: "left", "center" or "right", within ``max_width`` when given, else
      within the widest line, starting at origin x.
    - ``line_height``: multiple of the primary font's line spacing
      (ascender - descender + line gap).
    - ``letter_spacing``: px added after every cluster (the last one included).
    - ``features``, ``direction``, ``language``, ``script``: as for
      :func:`glyphmask.shaping.shape`; ``direction`` is the paragraph direction.
      Tabs are laid out as spaces.

    >>> lay = layout_text("AV", size=32, letter_spacing=2)
    >>> round(lay.lines[0].width, 4)   # kerned advances + 2 clusters x 2 px
    45.7344
    """
    if not isinstance(text, str):
        raise ValueError(f"text: got {type(text).__name__}, expected str")
    size = _number("size", size, lo=0.0, hi=MAX_SIZE, lo_open=True,
                   allowed=f"a number of pixels per em, > 0 and <= {MAX_SIZE:g}")
    origin = _check_origin(origin)
    if max_width is not None:
        max_width = _number("max_width", max_width, lo=0.0, lo_open=True, allowed="None or a number of px > 0")
    if align not in _ALIGNS:
        raise ValueError(f"align: got {align!r}, expected one of 'left', 'center', 'right'")
    line_height = _number("line_height", line_height, lo=0.0, hi=100.0, lo_open=True,
                          allowed="a multiple of the font's line spacing, > 0 and <= 100")
    letter_spacing = _number("letter_spacing", letter_spacing, lo=-10000.0, hi=10000.0,
                             allowed="a number of px, -10000..10000")
    feats = check_features(features)
    direction = check_direction(direction)
    language = check_language(language)
    script = check_script(script)
    fonts = check_fonts(font, fallback)
    key = (text, tuple(f.key for f in fonts), size, origin, max_width, align, line_height, letter_spacing,
           feats, direction, language, script)
    hit = _CACHE.get(key)
    if hit is not None:
        return hit
    lay = _layout(text, fonts, size, origin, max_width, align, line_height, letter_spacing,
                  feats, direction, language, script)
    _CACHE.put(key, lay)
    return lay


def _layout(text, fonts, size, origin, max_width, align, line_height, ls, feats, direction, language, script):
    primary = fonts[0]
    s = size / primary.units_per_em
    spacing = primary.line_spacing * s * line_height
    ox, oy = origin if origin is not None else (0.0, primary.ascender * s)

    # Paragraphs: [start, end) ranges between line separators.
    paras, pos = [], 0
    for m in _NEWLINE.finditer(text):
        paras.append((pos, m.start()))
        pos = m.end()
    paras.append((pos, len(text)))

    missing: set[int] = set()
    pending = []   # per line: (start, end, width, glyph arrays in visual order)
    for pstart, pend in paras:
        ptext = text[pstart:pend].replace("\t", " ")
        sh = shape_checked(ptext, fonts, feats, direction, language, script)
        missing.update(sh.missing)
        g = sh.glyphs
        cl = g["cluster"]
        adv = g["x_advance"] * size
        n = len(g)
        cend = np.ones(n, dtype=bool)
        if n > 1:
            cend[:-1] = cl[1:] != cl[:-1]
        w = adv + ls * cend
        cw = np.concatenate(([0.0], np.cumsum(w)))

        def width(a, b):
            return float(cw[np.searchsorted(cl, b)] - cw[np.searchsorted(cl, a)])

        ranges = []
        if max_width is None or n == 0:
            ranges.append((0, len(ptext)))
        else:
            starts = set(cl.tolist())   # a break must fall on a cluster boundary
            bounds = [0] + [k for k in _break_opportunities(ptext) if k in starts] + [len(ptext)]
            la = bounds[0]
            for a, b in zip(bounds[:-1], bounds[1:]):
                if a > la and width(la, _rstrip_spaces(ptext, la, b)) > max_width + 1e-9:
                    ranges.append((la, a))
                    la = a
            ranges.append((la, len(ptext)))
        for a, b in ranges:
            b = _rstrip_spaces(ptext, a, b)
            g0, g1 = int(np.searchsorted(cl, a)), int(np.searchsorted(cl, b))
            vis = _visual(g, sh, text[pstart + a:pstart + b], a, g0, g1)
            pending.append((pstart + a, pstart + b, vis, g, pstart))

    # Widths (visual order: letter spacing after the visually last glyph of each cluster).
    widths, prepared = [], []
    for a, b, vis, g, pstart in pending:
        gv = g[vis]
        cv = gv["cluster"]
        endv = np.ones(len(gv), dtype=bool)
        if len(gv) > 1:
            endv[:-1] = cv[1:] != cv[:-1]
        advv = gv["x_advance"] * size + ls * endv
        widths.append(float(advv.sum()))
        prepared.append((a, b, gv, advv, pstart))
    container = max_width if max_width is not None else max(widths, default=0.0)

    total = sum(len(p[2]) for p in prepared)
    out = np.zeros(total, dtype=LAYOUT_DTYPE)
    lines, k = [], 0
    for i, ((a, b, gv, advv, pstart), wd) in enumerate(zip(prepared, widths)):
        x0 = ox + (0.0 if align == "left" else (container - wd) / (2.0 if align == "center" else 1.0))
        base = oy + i * spacing
        m = len(gv)
        pen = x0 + np.concatenate(([0.0], np.cumsum(advv)[:-1])) if m else np.zeros(0)
        peny = np.concatenate(([0.0], np.cumsum(gv["y_advance"] * size)[:-1])) if m else np.zeros(0)
        seg = out[k:k + m]
        seg["font"] = gv["font"]
        seg["gid"] = gv["gid"]
        seg["x"] = pen + gv["x_offset"] * size
        seg["y"] = base - peny - gv["y_offset"] * size
        seg["cluster"] = gv["cluster"] + pstart
        seg["line"] = i
        lines.append(Line(i, a, b, base, x0, wd, k, k + m))
        k += m
    out.setflags(write=False)

    ink = _ink_bounds(out, fonts, size)
    first, last = lines[0], lines[-1]
    adv_bounds = (min(l.x for l in lines), first.baseline - primary.ascender * s,
                  max(l.x + l.width for l in lines), last.baseline - primary.descender * s)
    return Layout(text, size, fonts, out, tuple(lines), ink, adv_bounds, tuple(sorted(missing)),
                  (ox, oy), spacing)


def _visual(g: np.ndarray, sh, line: str, a: int, g0: int, g1: int) -> np.ndarray:
    """Indices of glyphs g0..g1 (logical order) of one line in left-to-right drawing order.

    ``line`` is the line's text as given (tabs are segment separators), from index ``a`` of the
    shaped paragraph ``sh``. Rule L1 of the bidi algorithm gives its separators and trailing
    whitespace the paragraph level, then rule L2 reorders the glyphs by their clusters' levels
    (a right-to-left run's glyphs are in logical order: reversing them gives HarfBuzz's visual order).
    """
    if g1 <= g0:
        return np.zeros(0, dtype=np.int64)
    if all(r.level == 0 for r in sh.runs):
        return np.arange(g0, g1)   # common case: a left-to-right paragraph
    lv = bidi.line_levels(sh.levels[a:a + len(line)], bidi.classes(line), sh.base_level)
    return g0 + bidi.reorder(lv[g["cluster"][g0:g1] - a])


def _ink_bounds(glyphs: np.ndarray, fonts: tuple, size: float):
    x0 = y0 = math.inf
    x1 = y1 = -math.inf
    scales = [size / f.units_per_em for f in fonts]
    for fi, gid, x, y in zip(glyphs["font"].tolist(), glyphs["gid"].tolist(),
                             glyphs["x"].tolist(), glyphs["y"].tolist()):
        b = fonts[fi].glyph_bounds(gid)
        if b is None:
            continue
        sc = scales[fi]
        x0 = min(x0, x + b[0] * sc)
        x1 = max(x1, x + b[2] * sc)
        y0 = min(y0, y - b[3] * sc)
        y1 = max(y1, y - b[1] * sc)
    return None if x0 == math.inf else (x0, y0, x1, y1)
