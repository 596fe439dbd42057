"""Layout: shaped text -> lines, wrapping, alignment and positioned glyphs in pixels.

Coordinates are pixels, y down. A glyph's (x, y) is where its origin is drawn
(its pen position on the baseline plus HarfBuzz's offset; the advance and offset
are columns beside it, see LAYOUT_DTYPE); font point (u, v) of that glyph lands
at (x + u*s, y - v*s) with s = size / units_per_em of the glyph's font.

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
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from . import bidi, cancel, check, config
from .colorfont.glyphs import classify, ink_box
from .fonttables import FontTable, by_font
from .kernels._jit import jit
from .lru import LRUCache
from .options import _UNSET, LAYOUT, MAX_SIZE, TextOptions, keyword_signature, options_for
from .options import ALIGNS as _ALIGNS
from .shaping import cache_info, clear_cache, shape_checked

if TYPE_CHECKING:
    from .font import Font

__all__ = [
    "ELLIPSIS",
    "LAYOUT_DTYPE",
    "MAX_SIZE",
    "Layout",
    "Line",
    "PositionedGlyph",
    "clear_layout_cache",
    "fit_size",
    "glyph_bounds_array",
    "layout_cache_info",
    "layout_options",
    "layout_text",
]

#: Per positioned glyph, in px at the layout's size: index into Layout.fonts, glyph id, where the glyph's
#: origin is drawn (x, y: y down; the pen position plus HarfBuzz's offset), cluster (index into Layout.text of
#: its first character), line index, and HarfBuzz's advance and offset of the glyph as it gave them (y up,
#: scaled to px; letter spacing not included). The pen position is (x - x_offset, y + y_offset); the next
#: glyph's pen is that plus (x_advance [+ letter spacing after a cluster's visually last glyph], -y_advance).
#: (The pen is not a column of its own: every column costs the first write of fresh memory per glyph.)
LAYOUT_DTYPE = np.dtype(
    [
        ("font", np.uint16),
        ("gid", np.uint32),
        ("x", np.float64),
        ("y", np.float64),
        ("cluster", np.int32),
        ("line", np.int32),
        ("x_advance", np.float64),
        ("y_advance", np.float64),
        ("x_offset", np.float64),
        ("y_offset", np.float64),
    ]
)

_CACHE = LRUCache("layout", max_bytes=config.LAYOUT_CACHE_BYTES, max_entries=config.LAYOUT_CACHE_ENTRIES)

# Line separators, as str.splitlines knows them; "\r\n" counts once.
_NEWLINE = re.compile(r"\r\n|[\n\r\x0b\x0c\x1c\x1d\x1e\x85\u2028\u2029]")
_SEPARATORS = frozenset("\n\r\x0b\x0c\x1c\x1d\x1e\x85\u2028\u2029")
# Breaking spaces (no-break spaces U+00A0, U+2007, U+202F are deliberately absent).
_SPACES = frozenset(" \t\u1680\u2000\u2001\u2002\u2003\u2004\u2005\u2006\u2008\u2009\u200a\u205f\u3000")
_HYPHENS = frozenset("-\u00ad\u2010\u2012\u2013")
_SPACE_CP = np.array(sorted(map(ord, _SPACES)), np.uint32)
_HYPHEN_CP = np.array(sorted(map(ord, _HYPHENS)), np.uint32)
# CJK characters that may not start a line (closing marks, small kana) or end one (opening marks).
_NO_START = frozenset("、。，．：；？！）」』】〉》〕〗〙〛］｝ー・ぁぃぅぇぉっゃゅょゎァィゥェォッャュョヮヵヶ々〻…‥")
_NO_END = frozenset("（「『【〈《〔〖〘〚［｛")
_NO_START_CP = np.array(sorted(map(ord, _NO_START)), np.uint32)
_NO_END_CP = np.array(sorted(map(ord, _NO_END)), np.uint32)


class Line(NamedTuple):
    """One laid-out line. [start, end) indexes Layout.text (trailing spaces excluded).

    Three widths, px: ``width`` (= ``visible_width``), the advance width of the drawn glyphs, trailing
    spaces excluded (what wrapping and alignment use); ``advance_width``, the same plus the trailing spaces
    the line broke after ([end, end_with_spaces) of the text: their glyphs are not drawn or in
    Layout.glyphs); ``ink_width``, the x extent of the glyph outlines' ink (``ink_bounds``). Letter spacing
    is included in both advance widths.
    """

    index: int  # type: ignore[assignment]  # a field that hides tuple.index, kept public
    start: int
    end: int
    baseline: float  # y of the baseline, px
    x: float  # left edge of the line's advance box, px
    width: float  # advance width without trailing spaces (letter spacing included), px
    glyph_start: int  # this line's glyphs are Layout.glyphs[glyph_start:glyph_end]
    glyph_end: int
    advance_width: float  # advance width with the trailing spaces (letter spacing included), px
    end_with_spaces: int  # end of the line's text with its trailing spaces (the next line's start)
    ink_bounds: tuple | None  # (x0, y0, x1, y1) px of this line's ink, None when it has none

    @property
    def visible_width(self) -> float:
        """The advance width of the drawn glyphs (trailing spaces excluded): ``width``."""
        return self.width

    @property
    def ink_width(self) -> float:
        """x extent of the line's ink, px (0.0 without ink)."""
        b = self.ink_bounds
        return 0.0 if b is None else b[2] - b[0]


class PositionedGlyph(NamedTuple):
    """One glyph of a Layout (see LAYOUT_DTYPE for the fields' meaning)."""

    font: object  # glyphmask.font.Font
    gid: int
    x: float
    y: float
    cluster: int
    line: int
    x_advance: float
    y_advance: float
    x_offset: float
    y_offset: float


@dataclass(frozen=True)
class Layout:
    """Positioned glyphs, lines and bounds of a laid-out text (immutable; cached).

    ``glyphs`` is a read-only structured array (LAYOUT_DTYPE), in drawing order
    (left to right within each line). ``ink_bounds`` is (x0, y0, x1, y1) in px
    from the glyph outlines' tight bounds, or None when nothing has ink;
    ``bounds`` is the advance box: from the leftmost line start to the rightmost
    line end, and from the first line's ascender to the last line's descender.
    ``missing`` lists the code points (ints, sorted) that no font could map.
    ``warnings`` lists where HarfBuzz's limits ended a font's runaway lookup
    (glyphmask.shaping.LimitWarning, character indices into ``text``; ``str()``
    of each is the message): those runs are drawn as HarfBuzz's buffer held them.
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
    line_spacing: float  # baseline to baseline, px (line_height included)
    warnings: tuple = ()  # shaping.LimitWarning, in text order

    def __len__(self) -> int:
        return int(self.glyphs.size)

    @property
    def nbytes(self) -> int:
        """Memory held (the layout cache's size of this entry; fonts are shared, not counted)."""
        # 560 per line: a Line with its numbers and ink box (sys.getsizeof, measured); a byte per glyph: the
        # colour classification it comes to hold (colour_glyphs; undrawable glyphs are rare and few)
        return int(self.glyphs.nbytes) + int(self.glyphs.size) + 4 * len(self.text) + 560 * len(self.lines) + 600

    def colour_glyphs(self, palette: int = 0) -> tuple[np.ndarray | None, tuple]:
        """(bool per glyph: drawn in colour, or None when no glyph is; the :attr:`undrawable` glyphs) at CPAL
        ``palette``: classified once per palette (colorfont.classify) and kept with the layout, so that
        rendering, outline text and scenes ask the colour question once and the answer goes with the layout."""
        memo = self.__dict__.setdefault("_colour", {})  # frozen to users; a memo, not a field
        hit = memo.get(palette)
        if hit is None:
            hit = memo[palette] = classify(self, palette)
        return hit

    @property
    def undrawable(self) -> tuple:
        """The glyphs glyphmask cannot draw in colour (colorfont.Undrawable: index, font, gid, cluster,
        reason, and whether its monochrome outline is drawn instead); empty when every glyph draws."""
        return self.colour_glyphs()[1]

    def glyph_list(self) -> list[PositionedGlyph]:
        """The glyphs as PositionedGlyph records (font, gid, x, y, then the other LAYOUT_DTYPE fields)."""
        fonts = self.fonts
        return [PositionedGlyph(fonts[r[0]], *r[1:]) for r in self.glyphs.tolist()]

    @property
    def width(self) -> float:
        return self.bounds[2] - self.bounds[0]

    @property
    def height(self) -> float:
        return self.bounds[3] - self.bounds[1]


def layout_cache_info() -> dict:
    """Counters and size of the layout cache (see :func:`glyphmask.shaping.cache_info`)."""
    return cache_info(_CACHE)


def clear_layout_cache() -> None:
    clear_cache(_CACHE)


# -- per-glyph ink boxes as arrays ------------------------------------------------------

_BOUNDS = FontTable(lambda font: np.full((font.num_glyphs, 4), np.nan))


def glyph_bounds_array(font: Font, gids: np.ndarray) -> np.ndarray:
    """(n, 4) float64 tight boxes (xmin, ymin, xmax, ymax) in font units of ``gids``, from one table per font.

    An empty glyph reads (inf, inf, -inf, -inf), so min/max over a layout skip it.
    Boxes are colorfont.ink_box (Font.glyph_bounds, grown by a colour glyph's box), fetched once per glyph id.
    """
    table = _BOUNDS(font)
    b = table[gids]
    unknown = np.isnan(b[:, 0])
    if unknown.any():
        for g in np.unique(gids[unknown]).tolist():
            v = ink_box(font, g)  # the outline's box, grown by a colour glyph's
            table[g] = (math.inf, math.inf, -math.inf, -math.inf) if v is None else v
        b = table[gids]
    return b


# -- line breaking --------------------------------------------------------------------


def _cjk_mask(cp: np.ndarray) -> np.ndarray:
    return (
        ((cp >= 0x2E80) & (cp <= 0x9FFF) & (cp != 0x3000))
        | ((cp >= 0xF900) & (cp <= 0xFAFF))
        | ((cp >= 0xFF00) & (cp <= 0xFFEF))
        | ((cp >= 0x20000) & (cp <= 0x3FFFF))
    )


def _break_opportunities(t: str) -> np.ndarray:
    """Positions k where a new line may start: after spaces, after a hyphen inside a
    word, after a zero-width space, and between CJK characters (with a few kinsoku rules)."""
    if len(t) < 2:
        return np.zeros(0, np.int64)
    cp = np.frombuffer(t.encode("utf-32-le"), np.uint32)
    sp = np.isin(cp, _SPACE_CP)
    p, c = cp[:-1], cp[1:]
    open_ = ~sp[1:]  # no break before a space
    after_space = open_ & (sp[:-1] | (p == 0x200B))
    hyphen = open_ & ~after_space & np.isin(p, _HYPHEN_CP)
    cjk = _cjk_mask(cp)
    ok = after_space | (
        open_ & ~after_space & ~hyphen & (cjk[:-1] | cjk[1:]) & ~np.isin(c, _NO_START_CP) & ~np.isin(p, _NO_END_CP)
    )
    for i in np.flatnonzero(hyphen).tolist():  # inside a word only: rare, checked one by one
        ok[i] = i >= 1 and t[i - 1].isalnum() and t[i + 1].isalnum()
    return np.flatnonzero(ok) + 1


@jit
def _greedy_breaks(bpos: np.ndarray, w_at: np.ndarray, rs: np.ndarray, w_at_rs: np.ndarray, limit: float) -> np.ndarray:
    """Indices into ``bpos`` (break positions, 0 first) where lines start, wrapping greedily.

    A line from bpos[la] grows to the next opportunity while its width without trailing
    spaces, w_at_rs[j] - w_at[la] (rs[j] the end of bpos[j] with its spaces stripped), fits.
    """
    out = np.empty(bpos.size, np.int64)
    out[0] = 0
    m, la = 1, 0
    for i in range(bpos.size - 1):
        if bpos[i] > bpos[la]:
            j = i + 1
            w = w_at_rs[j] - w_at[la] if rs[j] >= bpos[la] else 0.0
            if w > limit:
                out[m] = i
                m += 1
                la = i
    return out[:m]


def _wrap(ptext: str, cl: np.ndarray, w: np.ndarray, max_width: float) -> list[tuple[int, int]]:
    """[start, end) of each line of one paragraph, wrapped greedily at break opportunities."""
    n_chars = len(ptext)
    cw = np.concatenate(([0.0], np.cumsum(w)))
    opp = _break_opportunities(ptext)
    at = np.searchsorted(cl, opp)
    opp = opp[(at < cl.size) & (cl[np.minimum(at, cl.size - 1)] == opp)]  # breaks fall on cluster starts
    bpos = np.concatenate(([0], opp, [n_chars])).astype(np.int64)
    nonspace = np.flatnonzero(~np.isin(np.frombuffer(ptext.encode("utf-32-le"), np.uint32), _SPACE_CP))
    j = np.searchsorted(nonspace, bpos) - 1
    rs = np.where(j >= 0, nonspace[np.maximum(j, 0)] + 1, 0) if nonspace.size else np.zeros_like(bpos)
    starts = _greedy_breaks(bpos, cw[np.searchsorted(cl, bpos)], rs, cw[np.searchsorted(cl, rs)], max_width + 1e-9)
    sp = bpos[starts].tolist()
    return list(zip(sp, sp[1:] + [n_chars]))


def _rstrip_spaces(t: str, a: int, b: int) -> int:
    while b > a and t[b - 1] in _SPACES:
        b -= 1
    return b


# -- layout ---------------------------------------------------------------------------

_LAYOUT_FIELDS = frozenset(TextOptions.fields(LAYOUT))


def layout_text(
    text: str,
    font: Font | str | None = _UNSET,
    size: float = _UNSET,
    *,
    options: TextOptions | None = None,
    **kw: Any,
) -> Layout:
    """Shape and lay out ``text``: explicit newlines, wrapping, alignment, spacing.

    - ``font``: a Font, a path or a bundled font name (None: DejaVu Sans); ``fallback``:
      fonts tried, in order, for clusters ``font`` cannot map.
    - ``size``: pixels per em, 0 < size <= 2048 (fractional sizes are exact).
    - ``origin``: pen position (x, y) of the first line's baseline, px, y down. Default
      (0, ascender): the first line's ascender at y = 0, so ink starts near the top.
    - ``max_width``: wrap lines at break opportunities (spaces, hyphens, between CJK
      characters) so none is wider, in px; a single word wider than it overflows on
      its own line. Trailing spaces of every line are not drawn and not in
      ``Line.width`` (``Line.advance_width`` includes them).
    - ``align``: "left", "center" or "right", within ``max_width`` when given, else
      within the widest line, starting at origin x.
    - ``line_height``: multiple of the primary font's line spacing
      (ascender - descender + line gap).
    - ``letter_spacing``: px added after every cluster (the last one included).
    - ``features``, ``direction``, ``language``, ``script``: as for
      :func:`glyphmask.shaping.shape`; ``direction`` is the paragraph direction.
      Tabs are laid out as spaces.
    - ``options``: a :class:`glyphmask.options.TextOptions` (its layout fields are
      used); keywords given beside it override its fields.

    >>> lay = layout_text("AV", size=32, letter_spacing=2)
    >>> round(lay.lines[0].width, 4)   # kerned advances + 2 clusters x 2 px
    45.7344
    """
    return layout_options(text, options_for("layout_text", _LAYOUT_FIELDS, font, size, options, kw))


keyword_signature(layout_text, (LAYOUT,))


def fit_size(
    text: str,
    width: float,
    height: float,
    font: Font | str | None = _UNSET,
    *,
    options: TextOptions | None = None,
    min_size: float = 1.0,
    max_size: float = MAX_SIZE,
    **kw: Any,
) -> float:
    """The largest size, to 1/64 px within ``min_size``..``max_size``, at which ``text`` laid out with
    layout_text's other options fits ``width`` x ``height`` px: its advance box (Layout.bounds: the widest
    line, the first line's ascender to the last one's descender). ``max_width`` wraps as usual (give the
    box's width to wrap in it; a word wider than it then makes the size smaller); ``max_lines`` cuts as
    usual. ValueError when ``min_size`` does not fit. About 17 layouts (the text is shaped once).

    >>> s = fit_size("Hello", 100, 60)   # the width decides: 100 px, 1/64 px more is wider
    >>> b = layout_text("Hello", size=s).bounds
    >>> b[2] - b[0] <= 100 < layout_text("Hello", size=s + 1 / 64).bounds[2], s
    (True, 39.4375)
    """
    w = check.number(width, "width", 0.0, lo_open=True, expected="a number of px > 0")
    h = check.number(height, "height", 0.0, lo_open=True, expected="a number of px > 0")
    lo_s = check.number(min_size, "min_size", 0.0, MAX_SIZE, lo_open=True)
    hi_s = check.number(max_size, "max_size", lo_s, MAX_SIZE, expected=f"a size in min_size..{MAX_SIZE:g}")
    opts = options_for("fit_size", _LAYOUT_FIELDS - {"size"}, font, _UNSET, options, kw)

    def fits(k: int) -> bool:
        b = layout_options(text, opts.replace(size=k / 64)).bounds
        return b[2] - b[0] <= w and b[3] - b[1] <= h

    lo, hi = math.ceil(lo_s * 64), math.floor(hi_s * 64)
    if not fits(lo):
        check.fail("text", text, f"text that fits {w:g} x {h:g} px at min_size {lo_s:g} or more")
    while lo < hi:  # fits(lo) holds
        mid = (lo + hi + 1) // 2
        lo, hi = (mid, hi) if fits(mid) else (lo, mid - 1)
    return lo / 64


def layout_options(text: str, opts: TextOptions) -> Layout:
    """:func:`layout_text` of checked options; layouts are cached by (text, ``opts.layout_key``)."""
    if not isinstance(text, str):
        check.fail("text", text, "str", got=type(text).__name__)
    key = (text, opts.layout_key)
    hit = _CACHE.get(key)
    if hit is not None:
        return hit
    args = (
        opts.fonts,
        opts.size,
        opts.origin,
        opts.max_width,
        opts.align,
        opts.line_height,
        opts.letter_spacing,
        opts.features,
        opts.direction,
        opts.language,
        opts.script,
    )
    lay = _layout(text, *args)
    if opts.max_lines is not None and len(lay.lines) > opts.max_lines:
        lay = _cut(text, lay, opts.max_lines, args)
    _CACHE.put(key, lay)
    return lay


ELLIPSIS = "\u2026"


def _cut(text: str, lay: Layout, max_lines: int, args: tuple) -> Layout:
    """The layout of the longest start of ``text`` that, cut at a cluster boundary of line ``max_lines``
    and ended with an ellipsis, takes at most ``max_lines`` lines (a binary search: O(log n) layouts; the
    paragraphs are shaped once, the shaping cache keeps them). Its ``text`` is the text drawn."""
    ln = lay.lines[max_lines - 1]
    g = lay.glyphs
    # Every cluster start from the line on (a word of the next line may fit beside a shorter ellipsis).
    cuts = sorted({int(c) for c in g["cluster"][g["line"] >= ln.index].tolist()} | {ln.end})
    cuts = [c for c in cuts if c >= ln.start] or [ln.end]

    def attempt(c: int) -> Layout:
        return _layout(text[:c].rstrip(" \t") + ELLIPSIS, *args)

    lo, hi, best = 0, len(cuts) - 1, None
    while lo <= hi:  # fewer characters never take more lines
        mid = (lo + hi) // 2
        t = attempt(cuts[mid])
        if len(t.lines) <= max_lines:
            best, lo = t, mid + 1
        else:
            hi = mid - 1
    return best if best is not None else attempt(cuts[0])


@jit
def _pairwise_sum(a: np.ndarray, lo: int, n: int) -> float:
    """a[lo:lo + n].sum() exactly as numpy adds float64 (pairwise, blocks of 8 up to 128)."""
    if n < 8:
        res = 0.0
        for i in range(n):
            res += a[lo + i]
        return res
    if n <= 128:
        r0, r1, r2, r3 = a[lo], a[lo + 1], a[lo + 2], a[lo + 3]
        r4, r5, r6, r7 = a[lo + 4], a[lo + 5], a[lo + 6], a[lo + 7]
        i, m = 8, n - n % 8
        while i < m:
            r0 += a[lo + i]
            r1 += a[lo + i + 1]
            r2 += a[lo + i + 2]
            r3 += a[lo + i + 3]
            r4 += a[lo + i + 4]
            r5 += a[lo + i + 5]
            r6 += a[lo + i + 6]
            r7 += a[lo + i + 7]
            i += 8
        res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
        while i < n:
            res += a[lo + i]
            i += 1
        return res
    n2 = n // 2
    n2 -= n2 % 8
    return _pairwise_sum(a, lo, n2) + _pairwise_sum(a, lo + n2, n - n2)


_NONE_U8 = np.zeros(0, np.uint8)  # gaps and stretch when not justified (never read)


@jit
def _place(
    g: np.ndarray,
    vis: np.ndarray,
    coff: np.ndarray,
    rng: np.ndarray,
    align: int,
    gap: np.ndarray,
    stretch: np.ndarray,
    ox: float,
    max_width: float,
    base: np.ndarray,
    size: float,
    ls: float,
    boxes: np.ndarray,
    scales: np.ndarray,
    out: np.ndarray,
    res: np.ndarray,
    ink: np.ndarray,
) -> int:
    """All lines at once: widths, alignment, pen positions, the output rows and the lines' ink boxes.

    g: shaped glyphs (GLYPH_DTYPE) of every paragraph, coff[r] the text offset of row r's paragraph;
    line li draws g[vis[rng[li, 0]:rng[li, 1]]] left to right, and g[rng[li, 2]:rng[li, 3]] are its
    trailing spaces (logical order; measured, not drawn). Letter spacing follows the visually last glyph
    of each cluster. Sums run as numpy's cumsum and sum do, so the numbers do not depend on how lines
    are batched. boxes[r] is g[r]'s ink box in font units (glyph_bounds_array's: inf where empty, NaN
    where not yet read; fonttables.by_font's rows), scales[font] px per unit. res[li] gets line li's
    (width, advance width with trailing spaces, x, ink box x0, y0, x1, y1) and ``ink`` all lines' ink
    box (inf, inf, -inf, -inf where there is none). Returns how many glyphs met a NaN box (0: the ink
    boxes are right). align 3 (justify): a line with ``stretch`` starts at ox and its word spaces
    (``gap`` by glyph of g) share what it lacks of the container's width; its width is then the
    container's.
    """
    n = vis.size
    nl = rng.shape[0]
    advv = np.empty(n)
    container = max_width
    for li in range(nl):
        k0, k1 = rng[li, 0], rng[li, 1]
        for k in range(k0, k1):
            r = vis[k]
            c = g[r].cluster + coff[r]
            last = k == k1 - 1 or g[vis[k + 1]].cluster + coff[vis[k + 1]] != c
            advv[k] = g[r].x_advance * size + ls * (1.0 if last else 0.0)
        w = _pairwise_sum(advv, k0, k1 - k0)
        tw = 0.0
        for r in range(rng[li, 2], rng[li, 3]):
            last = r == rng[li, 3] - 1 or g[r + 1].cluster != g[r].cluster
            tw += g[r].x_advance * size + ls * (1.0 if last else 0.0)
        res[li, 0] = w
        res[li, 1] = w + tw
        if max_width < 0.0 and (li == 0 or w > container):
            container = w
    if max_width < 0.0 and nl == 0:
        container = 0.0
    unknown = 0
    ink[0], ink[1], ink[2], ink[3] = np.inf, np.inf, -np.inf, -np.inf
    for li in range(nl):
        x0 = ox if align == 0 or align == 3 else ox + (container - res[li, 0]) / (2.0 if align == 1 else 1.0)
        res[li, 2] = x0
        extra = 0.0
        if align == 3 and stretch[li] and container > res[li, 0]:
            ngap = 0
            for k in range(rng[li, 0], rng[li, 1]):
                ngap += gap[vis[k]]
            if ngap > 0:
                extra = (container - res[li, 0]) / ngap
                res[li, 1] += container - res[li, 0]
                res[li, 0] = container
        i0, i1, i2, i3 = np.inf, np.inf, -np.inf, -np.inf  # the line's ink box, kept in registers
        penx, peny = 0.0, 0.0
        for k in range(rng[li, 0], rng[li, 1]):
            r = vis[k]
            gr = g[r]
            x = (x0 + penx) + gr.x_offset * size
            y = (base[li] - peny) - gr.y_offset * size
            o = out[k]
            o.font = gr.font
            o.gid = gr.gid
            o.x = x
            o.y = y
            o.cluster = gr.cluster + coff[r]
            o.line = li
            o.x_advance = gr.x_advance * size
            o.y_advance = gr.y_advance * size
            o.x_offset = gr.x_offset * size
            o.y_offset = gr.y_offset * size
            sc = scales[gr.font]
            b = boxes[r]
            if b[0] != b[0]:
                unknown += 1
            else:
                i0 = min(i0, x + b[0] * sc)
                i2 = max(i2, x + b[2] * sc)
                i1 = min(i1, y - b[3] * sc)
                i3 = max(i3, y - b[1] * sc)
            penx += advv[k]
            if extra != 0.0 and gap[r]:
                penx += extra
            peny += gr.y_advance * size
        res[li, 3], res[li, 4], res[li, 5], res[li, 6] = i0, i1, i2, i3
        ink[0], ink[1] = min(ink[0], i0), min(ink[1], i1)
        ink[2], ink[3] = max(ink[2], i2), max(ink[3], i3)
    return unknown


def _layout(
    text: str,
    fonts: tuple[Font, ...],
    size: float,
    origin: tuple[float, float] | None,
    max_width: float | None,
    align: str,
    line_height: float,
    ls: float,
    feats: Any,
    direction: str | None,
    language: str | None,
    script: str | None,
) -> Layout:
    primary = fonts[0]
    s = size / primary.units_per_em
    spacing = primary.line_spacing * s * line_height
    ox, oy = origin if origin is not None else (0.0, primary.ascender * s)

    # Paragraphs: [start, end) ranges between line separators (str.splitlines knows the same ones).
    paras, pos = [], 0
    if len(text.splitlines()) > 1 or (text and text[-1] in _SEPARATORS):
        for m in _NEWLINE.finditer(text):
            paras.append((pos, m.start()))
            pos = m.end()
    paras.append((pos, len(text)))

    justify = align == "justify"
    gaps, stretch = [], []  # justify: per glyph, a space between words; per line, not a paragraph's last
    missing: set[int] = set()
    warnings: dict = {}  # LimitWarning -> None: each once, in text order
    # per line: (start, end, end with spaces); its glyphs' indices into all shaped glyphs; its trailing spaces'
    spans, order, shaped, trailing = [], [], [], []
    goff = 0
    for pstart, pend in paras:
        cancel.check()
        ptext = text[pstart:pend].replace("\t", " ")
        sh = shape_checked(ptext, fonts, feats, direction, language, script)
        missing.update(sh.missing)
        warnings.update((w.shifted(pstart), None) for w in sh.warnings)
        g = sh.glyphs
        cl = g["cluster"]
        if max_width is None or len(g) == 0:
            ranges = [(0, len(ptext))]
        else:
            cend = np.ones(len(g), dtype=bool)
            cend[:-1] = cl[1:] != cl[:-1]
            ranges = _wrap(ptext, cl, g["x_advance"] * size + ls * cend, max_width)
        if justify:
            gaps.append(np.frombuffer(ptext.encode("utf-32-le"), np.uint32)[cl] == 32)
            stretch.extend([True] * (len(ranges) - 1) + [False])
        for a, b in ranges:
            bs = _rstrip_spaces(ptext, a, b)
            if a == 0 and b == len(ptext) and bs == b:
                g0 = 0
                g1 = t1 = len(g)
            else:
                g0, g1, t1 = cl.searchsorted((a, bs, b)).tolist()
            order.append(_visual(g, sh, text[pstart + a : pstart + bs], a, g0, g1) + goff)
            spans.append((pstart + a, pstart + bs, pstart + b))
            trailing.append((goff + g1, goff + t1))
        shaped.append((g, pstart))
        goff += len(g)

    # All lines at once (one compiled pass): widths, alignment, pen positions, rows, ink boxes.
    if len(shaped) == 1:
        allg, coff = shaped[0][0], np.zeros(len(shaped[0][0]), np.int32)
    else:
        allg = np.concatenate([g for g, _ in shaped])
        coff = np.repeat(np.array([p for _, p in shaped], np.int32), [len(g) for g, _ in shaped])
    allg = allg.view()  # read-only, as shaping's cached glyphs are: one signature of _place
    allg.setflags(write=False)
    vis = order[0] if len(order) == 1 else np.concatenate(order)
    nl = len(order)
    rows, k1 = [], 0  # per line: its glyphs' range in vis, its trailing spaces' range in allg
    for o, (t0, t1) in zip(order, trailing):
        k0, k1 = k1, k1 + len(o)
        rows.append((k0, k1, t0, t1))
    base = [oy + i * spacing for i in range(nl)]
    out = np.empty(len(vis), dtype=LAYOUT_DTYPE)
    res, ink = np.empty((nl, 7)), np.empty(4)
    args = (
        allg,
        vis,
        coff,
        np.array(rows, np.int64),
        _ALIGNS.index(align),
        (np.concatenate(gaps) if len(gaps) > 1 else gaps[0]).astype(np.uint8) if justify else _NONE_U8,
        np.array(stretch, np.uint8) if justify else _NONE_U8,
        ox,
        -1.0 if max_width is None else max_width,
        np.array(base),
        size,
        ls,
    )
    fi, gids = allg["font"].astype(np.intp), allg["gid"].astype(np.intp)
    scales = np.array([size / f.units_per_em for f in fonts])
    (boxes,) = by_font(fonts, fi, gids, _BOUNDS)
    if _place(*args, boxes, scales, out, res, ink):  # ink boxes never read: again
        for f in np.unique(fi).tolist():
            glyph_bounds_array(fonts[f], gids[fi == f])
        (boxes,) = by_font(fonts, fi, gids, _BOUNDS)
        _place(*args, boxes, scales, out, res, ink)
    out.setflags(write=False)
    lines = tuple(
        Line(i, a, b, base[i], r[2], r[0], k0, k1, r[1], e, tuple(r[3:]) if r[3] != math.inf else None)
        for i, ((a, b, e), (k0, k1, _, _), r) in enumerate(zip(spans, rows, res.tolist()))
    )
    first, last = lines[0], lines[-1]
    adv_bounds = (
        min(ln.x for ln in lines),
        first.baseline - primary.ascender * s,
        max(ln.x + ln.width for ln in lines),
        last.baseline - primary.descender * s,
    )
    return Layout(
        text,
        size,
        fonts,
        out,
        lines,
        None if ink[0] == math.inf else tuple(ink.tolist()),
        adv_bounds,
        tuple(sorted(missing)),
        (ox, oy),
        spacing,
        tuple(warnings),
    )


def _visual(g: np.ndarray, sh: Any, line: str, a: int, g0: int, g1: int) -> np.ndarray:
    """Indices of glyphs g0..g1 (logical order) of one line in left-to-right drawing order.

    ``line`` is the line's text as given (tabs are segment separators), from index ``a`` of the
    shaped paragraph ``sh``. Rule L1 of the bidi algorithm gives its separators and trailing
    whitespace the paragraph level, then rule L2 reorders the glyphs by their clusters' levels
    (a right-to-left run's glyphs are in logical order: reversing them gives HarfBuzz's visual order).
    """
    if g1 <= g0:
        return np.zeros(0, dtype=np.int64)
    if all(r.level == 0 for r in sh.runs):
        return np.arange(g0, g1)  # common case: a left-to-right paragraph
    lv = bidi.line_levels(sh.levels[a : a + len(line)], bidi.classes(line), sh.base_level)
    return g0 + bidi.reorder(lv[g["cluster"][g0:g1] - a])
