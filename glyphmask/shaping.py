"""Shaping: text -> glyph ids and positions with HarfBuzz, runs, font fallback and an LRU cache.

Text is split into runs of one bidi level (the Unicode bidi algorithm, UAX #9,
in glyphmask.bidi) and one script, each run is shaped by uharfbuzz with
the full paragraph as context, and clusters the primary font cannot map
(glyph 0) are reshaped with the first fallback font that covers them.

Shaping is done in font units (HarfBuzz scale = units per em) and stored in
em units (divided by each glyph's font units per em), so one cached result
serves every size: multiply by the size in pixels per em at layout time.

>>> from glyphmask.font import default_font
>>> s = shape("AV", default_font())
>>> [int(g) for g in s.glyphs["gid"]], s.advance < 2 * 1401 / 2048
([36, 57], True)
>>> shape("fi", default_font(), features={"liga": False}).glyphs.size
2
"""

from __future__ import annotations

import re
import threading
from collections import OrderedDict
from dataclasses import dataclass
from typing import Mapping, NamedTuple, Sequence

import numpy as np
import uharfbuzz as hb
from fontTools import unicodedata as ftud

from . import bidi, config
from .font import Font, default_font, resolve_font

__all__ = [
    "shape", "ShapedText", "Run", "GLYPH_DTYPE", "LRUCache",
    "shaping_cache_info", "clear_shaping_cache",
    "check_features", "check_fonts", "shape_checked", "check_direction", "check_language", "check_script", "visual_order",
]

#: Per glyph: index into ShapedText.fonts, glyph id, cluster (index into the text
#: of the cluster's first character), advances and offsets in em, run index.
GLYPH_DTYPE = np.dtype([
    ("font", np.uint16), ("gid", np.uint32), ("cluster", np.int32),
    ("x_advance", np.float64), ("y_advance", np.float64),
    ("x_offset", np.float64), ("y_offset", np.float64), ("run", np.int32),
])

#: Entries kept by the shaping cache (a tunable; config.SHAPING_CACHE_ENTRIES wins).
SHAPING_CACHE_ENTRIES = getattr(config, "SHAPING_CACHE_ENTRIES", 4096)


class Run(NamedTuple):
    """A maximal text range [start, end) of one bidi level and one script."""
    start: int
    end: int
    level: int       # even = left-to-right, odd = right-to-left
    script: str      # ISO 15924, e.g. "Latn", "Arab"; "Zyyy" when only common characters
    direction: str   # "ltr" or "rtl", from the level


@dataclass(frozen=True)
class ShapedText:
    """Shaping result for one paragraph (no line breaks), glyphs in logical order.

    Glyphs of a right-to-left run are stored in logical order (clusters
    ascending): reverse them (see :func:`visual_order`) to draw. ``missing``
    holds the code points no font could map, sorted; they are drawn with the
    primary font's .notdef (glyph 0).
    """
    text: str
    fonts: tuple
    glyphs: np.ndarray      # GLYPH_DTYPE, read-only
    runs: tuple             # of Run, logical order
    base_level: int         # 0 = LTR paragraph, 1 = RTL paragraph
    levels: np.ndarray      # bidi level per character (uint8), read-only
    missing: tuple          # sorted code points (ints) without a glyph in any font

    @property
    def advance(self) -> float:
        """Total horizontal advance in em."""
        return float(self.glyphs["x_advance"].sum())


# -- argument checks (shared with layout) ----------------------------------------

_TAG = re.compile(r"^[\x20-\x7e]{1,4}$")
_LANG = re.compile(r"^[A-Za-z]{2,8}(?:[-_][A-Za-z0-9]{1,8})*$")


def check_features(features) -> tuple:
    """{"liga": False, "tnum": True, "salt": 2} -> sorted tuple of (tag, int); None -> ()."""
    if features is None:
        return ()
    if not isinstance(features, Mapping):
        raise ValueError(f"features: got {type(features).__name__}, expected a dict of "
                         f"OpenType tag -> bool or int, e.g. {{'liga': False}}")
    out = []
    for tag, value in features.items():
        if not isinstance(tag, str) or not _TAG.match(tag):
            raise ValueError(f"features: got tag {tag!r}, expected 1-4 printable ASCII characters, e.g. 'kern'")
        if isinstance(value, bool):
            value = int(value)
        elif not isinstance(value, int) or not 0 <= value <= 0xFFFF:
            raise ValueError(f"features[{tag!r}]: got {value!r}, expected True, False or an integer 0..65535")
        out.append((tag, value))
    return tuple(sorted(out))


def check_direction(direction) -> str | None:
    if direction is None:
        return None
    if isinstance(direction, str) and direction.lower() in ("ltr", "rtl"):
        return direction.lower()
    raise ValueError(f"direction: got {direction!r}, expected None (guess), 'ltr' or 'rtl'")


def check_language(language) -> str | None:
    if language is None:
        return None
    if isinstance(language, str) and _LANG.match(language):
        return language
    raise ValueError(f"language: got {language!r}, expected None (guess) or a BCP 47 tag such as 'ar' or 'en-US'")


def check_script(script) -> str | None:
    if script is None:
        return None
    if isinstance(script, str) and len(script) == 4 and script.isascii() and script.isalpha():
        return script.title()
    raise ValueError(f"script: got {script!r}, expected None (guess) or an ISO 15924 code such as 'Arab' or 'Latn'")


def check_fonts(font, fallback) -> tuple:
    """(primary, *fallbacks) as Font objects; None -> the default font."""
    primary = default_font() if font is None else resolve_font(font)
    if fallback is None:
        fallback = ()
    elif isinstance(fallback, (Font, str)) or hasattr(fallback, "__fspath__"):
        fallback = (fallback,)
    try:
        items = list(fallback)
    except TypeError:
        raise ValueError(f"fallback: got {type(fallback).__name__}, expected a sequence of fonts") from None
    fb = []
    for i, f in enumerate(items):
        try:
            fb.append(resolve_font(f))
        except ValueError as e:
            if type(e) is not ValueError:
                raise
            raise ValueError(f"fallback[{i}]: {e}") from None
    return (primary, *fb)


# -- LRU cache ------------------------------------------------------------------

class LRUCache:
    """A small thread-safe LRU keyed by hashable values, with hit/miss counters."""

    def __init__(self, maxsize: int):
        self.maxsize = int(maxsize)
        self._d: OrderedDict = OrderedDict()
        self._lock = threading.Lock()
        self.hits = 0
        self.misses = 0

    def get(self, key):
        with self._lock:
            v = self._d.get(key)
            if v is None:
                self.misses += 1
                return None
            self._d.move_to_end(key)
            self.hits += 1
            return v

    def put(self, key, value) -> None:
        with self._lock:
            self._d[key] = value
            self._d.move_to_end(key)
            while len(self._d) > self.maxsize:
                self._d.popitem(last=False)

    def clear(self) -> None:
        with self._lock:
            self._d.clear()
            self.hits = self.misses = 0

    def info(self) -> dict:
        with self._lock:
            return {"hits": self.hits, "misses": self.misses, "entries": len(self._d), "maxsize": self.maxsize}


_CACHE = LRUCache(SHAPING_CACHE_ENTRIES)


def shaping_cache_info() -> dict:
    """{'hits', 'misses', 'entries', 'maxsize'} of the shaping cache."""
    return _CACHE.info()


def clear_shaping_cache() -> None:
    _CACHE.clear()


# -- bidi levels and runs -----------------------------------------------------------

def _bidi_levels(text: str, base: int) -> list[int]:
    """Embedding level per character: UAX #9 rules P1-I2 (glyphmask.bidi); L1 and L2 are per line."""
    return bidi.paragraph_levels(text, base)[0].tolist()


def _base_level(text: str, direction: str | None) -> int:
    return bidi.paragraph_level(text, direction)


_WEAK_SCRIPTS = ("Zyyy", "Zinh", "Zzzz")


def _scripts(text: str, levels: list[int]) -> list[str]:
    """Script per character; common and inherited characters (spaces, punctuation,
    marks) join a neighbour of the same bidi level, preferring the previous one."""
    n = len(text)
    s = [ftud.script(c) for c in text]
    weak = [x in _WEAK_SCRIPTS for x in s]
    for i in range(1, n):
        if weak[i] and not weak[i - 1] and levels[i - 1] == levels[i]:
            s[i], weak[i] = s[i - 1], False
    for i in range(n - 2, -1, -1):
        if weak[i] and not weak[i + 1] and levels[i + 1] == levels[i]:
            s[i], weak[i] = s[i + 1], False
    for i in range(1, n):          # left over (alone at their level): any neighbour
        if weak[i] and not weak[i - 1]:
            s[i], weak[i] = s[i - 1], False
    for i in range(n - 2, -1, -1):
        if weak[i] and not weak[i + 1]:
            s[i], weak[i] = s[i + 1], False
    return s


def _runs(text: str, levels: list[int], script: str | None) -> list[Run]:
    scripts = _scripts(text, levels) if script is None else [script] * len(text)
    runs, start = [], 0
    for i in range(1, len(text) + 1):
        if i == len(text) or levels[i] != levels[start] or scripts[i] != scripts[start]:
            lv = levels[start]
            runs.append(Run(start, i, lv, scripts[start], "rtl" if lv & 1 else "ltr"))
            start = i
    return runs


def visual_order(levels: Sequence[int]) -> list[int]:
    """Rule L2: indices of items (runs) in left-to-right display order, given their levels.

    >>> visual_order([0, 1, 1, 0])
    [0, 2, 1, 3]
    """
    return bidi.reorder(levels).tolist()


# -- shaping -------------------------------------------------------------------------

def _hb_shape(font: Font, text: str, start: int, end: int, run: Run, language, features) -> list:
    """Shape text[start:end] (with the whole text as context): glyph rows in logical order."""
    buf = hb.Buffer()
    buf.add_str(text, start, end - start)
    buf.guess_segment_properties()
    buf.direction = run.direction
    if run.script not in _WEAK_SCRIPTS:
        buf.script = run.script
    if language is not None:
        buf.language = language
    hb.shape(font.hb_font, buf, features)
    inv = 1.0 / font.units_per_em
    rows = [(info.codepoint, info.cluster, pos.x_advance * inv, pos.y_advance * inv,
             pos.x_offset * inv, pos.y_offset * inv)
            for info, pos in zip(buf.glyph_infos, buf.glyph_positions)]
    if run.direction == "rtl":
        rows.reverse()   # HarfBuzz returns visual order; keep logical (clusters ascending)
    return rows


def _bad_spans(rows: list, end: int) -> list[tuple[int, int]]:
    """Text ranges of consecutive clusters containing glyph 0."""
    spans = []
    i, n = 0, len(rows)
    while i < n:
        c = rows[i][1]
        j, bad = i, False
        while j < n and rows[j][1] == c:
            bad |= rows[j][0] == 0
            j += 1
        cend = rows[j][1] if j < n else end
        if bad:
            if spans and spans[-1][1] == c:
                spans[-1] = (spans[-1][0], cend)
            else:
                spans.append((c, cend))
        i = j
    return spans


def _resolve(fonts, k, text, start, end, run, language, features, missing) -> list:
    """Glyph rows (font index first) for text[start:end], fonts[k:] tried in order."""
    rows = _hb_shape(fonts[k], text, start, end, run, language, features)
    spans = _bad_spans(rows, end)
    if not spans:
        return [(k, *r) for r in rows]
    if k + 1 >= len(fonts):
        # No font left: the primary's .notdef stands in; report the code points.
        for a, b in spans:
            missing.update(ord(c) for c in text[a:b])
        if k == 0:
            return [(0, *r) for r in rows]
        out = []
        for seg, is_bad in _split(rows, spans, end):
            if is_bad:
                out += [(0, *r) for r in _hb_shape(fonts[0], text, seg[0], seg[1], run, language, features)]
            else:
                out += [(k, *r) for r in seg]
        return out
    out = []
    for seg, is_bad in _split(rows, spans, end):
        if is_bad:
            out += _resolve(fonts, k + 1, text, seg[0], seg[1], run, language, features, missing)
        else:
            out += [(k, *r) for r in seg]
    return out


def _split(rows, spans, end):
    """Yield (rows, False) for good stretches and ((start, end), True) for bad spans, in order."""
    si = 0
    cur: list = []
    i = 0
    while i < len(rows):
        c = rows[i][1]
        if si < len(spans) and c == spans[si][0]:
            if cur:
                yield cur, False
                cur = []
            a, b = spans[si]
            yield (a, b), True
            while i < len(rows) and rows[i][1] < b:
                i += 1
            si += 1
        else:
            cur.append(rows[i])
            i += 1
    if cur:
        yield cur, False


def shape(text: str, font=None, *, fallback=(), features=None, direction=None,
          language=None, script=None) -> ShapedText:
    """Shape one paragraph of ``text`` with ``font`` (and ``fallback`` fonts for what it lacks).

    ``direction`` sets the paragraph (base) direction, as CSS ``direction`` and
    Pillow's raqm layout do: an RTL run inside LTR text is still detected and
    reversed, and "abc" with ``direction="rtl"`` still reads "abc". ``script``
    and ``language`` override HarfBuzz's guess for every run (with ``script``
    set, text is not split by script). Results are cached (LRU): a repeated call
    costs a dictionary look-up. Line breaks are not handled here (see layout).

    >>> from glyphmask.font import resolve_font
    >>> s = shape("abc \\u0645\\u0631\\u062d\\u0628\\u0627", "DejaVuSans")
    >>> [(r.start, r.end, r.direction) for r in s.runs]
    [(0, 4, 'ltr'), (4, 9, 'rtl')]
    """
    if not isinstance(text, str):
        raise ValueError(f"text: got {type(text).__name__}, expected str")
    return shape_checked(text, check_fonts(font, fallback), check_features(features),
                         check_direction(direction), check_language(language), check_script(script))


def shape_checked(text: str, fonts: tuple, feats: tuple, direction, language, script) -> ShapedText:
    """:func:`shape` for arguments already checked (fonts a tuple of Font, feats from check_features)."""
    key = (text, tuple(f.key for f in fonts), feats, direction, language, script)
    hit = _CACHE.get(key)
    if hit is not None:
        return hit
    result = _shape_uncached(text, fonts, dict(feats), direction, language, script)
    _CACHE.put(key, result)
    return result


def _shape_uncached(text, fonts, features, direction, language, script) -> ShapedText:
    if text.isascii() and direction != "rtl":
        # Fast path: ASCII is left-to-right, one run (Latin, or common if no letters).
        base, levels = 0, [0] * len(text)
        sc = script or ("Latn" if any(c.isalpha() for c in text) else "Zyyy")
        runs = [Run(0, len(text), 0, sc, "ltr")] if text else []
    else:
        base = _base_level(text, direction)
        levels = _bidi_levels(text, base)
        runs = _runs(text, levels, script)
    missing: set[int] = set()
    rows: list = []
    for ri, run in enumerate(runs):
        rows += [(*r, ri) for r in _resolve(fonts, 0, text, run.start, run.end, run, language, features, missing)]
    glyphs = np.array(rows, dtype=GLYPH_DTYPE) if rows else np.zeros(0, GLYPH_DTYPE)
    glyphs.setflags(write=False)
    lv = np.array(levels, dtype=np.uint8)
    lv.setflags(write=False)
    return ShapedText(text, fonts, glyphs, tuple(runs), base, lv, tuple(sorted(missing)))
