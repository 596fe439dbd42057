"""Shaping: text -> glyph ids and positions with HarfBuzz, runs, font fallback and an LRU cache.

Text is split into runs of one bidi level (the Unicode bidi algorithm, UAX #9,
in glyphmask.bidi) and one script, each run is shaped by HarfBuzz (uharfbuzz's library, see hbarray) with
the full paragraph as context, and clusters the primary font cannot map
(glyph 0) are reshaped with the first fallback font that covers them.

A font whose lookups run away (recurse, re-trigger themselves, grow the
buffer) is shaped as HarfBuzz leaves it when its own operation, nesting or
length limits end the lookup: the glyphs hb-shape prints for the same font and
text, bounded by HarfBuzz's max-length factor times the input. The result
carries a warning naming the font and the limit (ShapedText.warnings, then
Layout.warnings); FontError only where the buffer holds nothing usable.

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

import functools
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
from fontTools import unicodedata as ftud

from . import bidi, cancel, check, config
from .colorfont.glyphs import defer_to_color_font
from .font import BUNDLED, Font, FontError, bundled_fallback, default_font, resolve_font
from .font.library import _Bundled
from .hbarray import ShapingFailed, shape_run
from .kernels._jit import jit
from .lru import LRUCache

__all__ = [
    "GLYPH_DTYPE",
    "LimitWarning",
    "Run",
    "ShapedText",
    "check_direction",
    "check_fallback",
    "check_features",
    "check_font",
    "check_fonts",
    "check_language",
    "check_script",
    "clear_shaping_cache",
    "shape",
    "shape_checked",
    "shaping_cache_info",
    "visual_order",
]

#: Per glyph: index into ShapedText.fonts, glyph id, cluster (index into the text
#: of the cluster's first character), advances and offsets in em, run index.
GLYPH_DTYPE = np.dtype(
    [
        ("font", np.uint16),
        ("gid", np.uint32),
        ("cluster", np.int32),
        ("x_advance", np.float64),
        ("y_advance", np.float64),
        ("x_offset", np.float64),
        ("y_offset", np.float64),
        ("run", np.int32),
    ]
)


class Run(NamedTuple):
    """A maximal text range [start, end) of one bidi level and one script."""

    start: int
    end: int
    level: int  # even = left-to-right, odd = right-to-left
    script: str  # ISO 15924, e.g. "Latn", "Arab"; "Zyyy" when only common characters
    direction: str  # "ltr" or "rtl", from the level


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
    glyphs: np.ndarray  # GLYPH_DTYPE, read-only
    runs: tuple  # of Run, logical order
    base_level: int  # 0 = LTR paragraph, 1 = RTL paragraph
    levels: np.ndarray  # bidi level per character (uint8), read-only
    missing: tuple  # sorted code points (ints) without a glyph in any font
    warnings: tuple = ()  # LimitWarning, one per font and run that HarfBuzz's limits stopped

    @property
    def advance(self) -> float:
        """Total horizontal advance in em."""
        return float(self.glyphs["x_advance"].sum())

    @property
    def nbytes(self) -> int:
        """Memory held (the shaping cache's size of this entry; fonts are shared, not counted)."""
        return int(self.glyphs.nbytes + self.levels.nbytes) + 4 * len(self.text) + 80 * len(self.runs) + 400


# -- argument checks (shared with layout) ----------------------------------------

_TAG = re.compile(r"[\x20-\x7e]{1,4}\Z")  # \Z, not $: no trailing newline slips through (match anchors the start)
_LANG = re.compile(r"[A-Za-z]{2,8}(?:[-_][A-Za-z0-9]{1,8})*\Z")


def check_features(features: Any) -> tuple:
    """{"liga": False, "tnum": True, "salt": 2} -> sorted tuple of (tag, int); None -> ().

    The sorted tuple itself is accepted too (what this returns checks again unchanged)."""
    if features is None:
        return ()
    if isinstance(features, tuple) and all(isinstance(p, tuple) and len(p) == 2 for p in features):
        features = dict(features)
    if not isinstance(features, Mapping):
        check.fail(
            "features",
            features,
            "a dict of OpenType tag -> bool or int, e.g. {'liga': False}",
            got=type(features).__name__,
        )
    out = []
    for tag, value in features.items():
        if not isinstance(tag, str) or not _TAG.match(tag):
            check.fail("features", tag, "1-4 printable ASCII characters, e.g. 'kern'", got=f"tag {check.show(tag)}")
        if isinstance(value, bool):
            value = int(value)
        elif not isinstance(value, int) or not 0 <= value <= 0xFFFF:
            check.fail(f"features[{tag!r}]", value, "True, False or an integer 0..65535")
        out.append((tag, value))
    return tuple(sorted(out))


def check_direction(direction: object) -> str | None:
    if direction is None:
        return None
    if isinstance(direction, str) and direction.lower() in ("ltr", "rtl"):
        return direction.lower()
    check.fail("direction", direction, "None (guess), 'ltr' or 'rtl' (vertical text is not supported)")


def check_language(language: object) -> str | None:
    if language is None:
        return None
    if isinstance(language, str) and _LANG.match(language):
        return language
    check.fail("language", language, "None (guess) or a BCP 47 tag such as 'ar' or 'en-US'")


def check_script(script: object) -> str | None:
    if script is None:
        return None
    if isinstance(script, str) and len(script) == 4 and script.isascii() and script.isalpha():
        return script.title()
    check.fail("script", script, "None (guess) or an ISO 15924 code such as 'Arab' or 'Latn'")


def check_font(font: object) -> Font:
    """A Font from a Font, a path or a font name (see resolve_font); None -> the default font."""
    return default_font() if font is None else resolve_font(font)  # type: ignore[arg-type]  # it names a bad type


def check_fallback(fallback: Any) -> tuple:
    """Fallback fonts as a tuple of Font objects (one font or a sequence of them; BUNDLED, the default:
    the bundled fonts; None or [] -> none)."""
    if fallback is BUNDLED:
        return bundled_fallback()
    if fallback is None:
        return ()
    if isinstance(fallback, (Font, str)) or hasattr(fallback, "__fspath__"):
        fallback = (fallback,)
    try:
        items = list(fallback)
    except TypeError:
        check.fail("fallback", fallback, "a sequence of fonts", got=type(fallback).__name__)
    fb = []
    for i, f in enumerate(items):
        try:
            fb.append(resolve_font(f))
        except ValueError as e:
            if type(e) is not ValueError:
                raise
            raise ValueError(f"fallback[{i}]: {e}") from None
    return tuple(fb)


def check_fonts(font: object, fallback: Any) -> tuple:
    """(primary, *fallbacks) as Font objects; None -> the default font."""
    return font_chain(check_font(font), check_fallback(fallback))


def font_chain(primary: Font, fallback: tuple) -> tuple:
    """(primary, *fallback) without the primary again (the bundled chain holds it when it is bundled)."""
    return (primary, *[f for f in fallback if f is not primary and f.key != primary.key])


# -- cache ----------------------------------------------------------------------

_CACHE = LRUCache("shaping", max_bytes=config.SHAPING_CACHE_BYTES, max_entries=config.SHAPING_CACHE_ENTRIES)


def cache_info(cache: LRUCache) -> dict:
    """{'hits', 'misses', 'entries', 'bytes', 'max_bytes', 'evictions', 'maxsize'} of one text cache."""
    st = cache.stats()
    return {
        "hits": st.hits,
        "misses": st.misses,
        "entries": st.entries,
        "bytes": st.bytes,
        "max_bytes": st.max_bytes,
        "evictions": st.evictions,
        "maxsize": st.max_entries,
    }


def shaping_cache_info() -> dict:
    """Counters and size of the shaping cache (see :func:`cache_info`)."""
    return cache_info(_CACHE)


def clear_cache(cache: LRUCache) -> None:
    """Empty one text cache and zero its counters."""
    cache.clear()
    with cache._lock:
        cache.hits = cache.misses = cache.evictions = 0


def clear_shaping_cache() -> None:
    clear_cache(_CACHE)


# -- bidi levels and runs -----------------------------------------------------------


def _bidi_levels(text: str, base: int) -> list[int]:
    """Embedding level per character: UAX #9 rules P1-I2 (glyphmask.bidi); L1 and L2 are per line."""
    return bidi.paragraph_levels(text, base)[0].tolist()


def _base_level(text: str, direction: str | None) -> int:
    return bidi.paragraph_level(text, direction)


_WEAK_SCRIPTS = ("Zyyy", "Zinh", "Zzzz")
_script_of = functools.lru_cache(maxsize=8192)(ftud.script)


def _scripts(text: str, levels: list[int]) -> tuple[list[str], list[bool]]:
    """Script per character, and which characters continue the run before them.

    Inherited characters (combining marks, variation selectors, ZWJ/ZWNJ) belong to
    the character before them: same script and same run whatever their bidi level
    (UAX #24; a base and its selector must reach HarfBuzz together for cmap 14).
    Other common characters (spaces, punctuation) join a neighbour of the same bidi
    level, preferring the previous one.
    """
    n = len(text)
    s = [_script_of(c) for c in text]
    attach = [False] * n
    for i in range(1, n):
        if s[i] == "Zinh":
            s[i], attach[i] = s[i - 1], True
    weak = [x in _WEAK_SCRIPTS for x in s]
    for i in range(1, n):
        if weak[i] and not weak[i - 1] and (attach[i] or levels[i - 1] == levels[i]):
            s[i], weak[i] = s[i - 1], False
    for i in range(n - 2, -1, -1):
        if weak[i] and not weak[i + 1] and levels[i + 1] == levels[i]:
            s[i], weak[i] = s[i + 1], False
    for i in range(1, n):  # left over (alone at their level): any neighbour
        if weak[i] and not weak[i - 1]:
            s[i], weak[i] = s[i - 1], False
    for i in range(n - 2, -1, -1):
        if weak[i] and not weak[i + 1]:
            s[i], weak[i] = s[i + 1], False
    for i in range(1, n):  # an attached run of inherited characters follows its base
        if attach[i]:
            s[i] = s[i - 1]
    return s, attach


def _runs(text: str, levels: list[int], script: str | None) -> list[Run]:
    scripts, attach = _scripts(text, levels)
    if script is not None:
        scripts = [script] * len(text)
    runs, start = [], 0
    for i in range(1, len(text) + 1):
        if i == len(text) or (not attach[i] and (levels[i] != levels[start] or scripts[i] != scripts[start])):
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


class _Context(NamedTuple):
    """The paragraph every run is shaped in (HarfBuzz sees all of it as context), and the warnings of
    its runs (in the order met, each once)."""

    text: str
    utf32: bytes
    language: str | None
    feats: tuple
    warnings: dict


class LimitWarning(NamedTuple):
    """HarfBuzz's limits ended a runaway lookup of ``font`` (its family) in characters [start, end) of
    the text; the run is drawn as HarfBuzz left its buffer (``glyphs`` glyphs, what hb-shape prints).
    ``str()`` of it is the message."""

    font: str
    start: int
    end: int
    glyphs: int
    text: str  # the run's characters (the first 40)

    def __str__(self) -> str:
        return (
            f"font {self.font!r}: HarfBuzz's shaping limit (operations, nesting depth or buffer length) ended "
            f"a runaway GSUB/GPOS/morx lookup in characters {self.start}-{self.end} ({self.text!r}); drawn as "
            f"HarfBuzz left its buffer ({self.glyphs} glyphs, what hb-shape prints)"
        )

    def shifted(self, offset: int) -> LimitWarning:
        """The same warning for the run's place in a longer text (a paragraph at ``offset``)."""
        return self._replace(start=self.start + offset, end=self.end + offset)


def _cannot(font: Font, ctx: _Context, start: int, end: int, why: str) -> FontError:
    return FontError(
        f"font {font.family!r}: cannot shape {ctx.text[start:end][:40]!r}: {why} "
        "(its GSUB/GPOS/morx tables are hostile or corrupt)"
    )


def _hb_shape(font: Font, ctx: _Context, start: int, end: int, run: Run, k: int, ri: int) -> tuple[np.ndarray, int]:
    """Glyphs of ctx.text[start:end] shaped with fonts[k] = ``font`` as run ``ri``, in logical order
    (clusters ascending), and how many are glyph 0."""
    try:
        infos, pos, limited = shape_run(
            font,
            ctx.utf32,
            len(ctx.text),
            start,
            end,
            run.direction,
            None if run.script in _WEAK_SCRIPTS else run.script,
            ctx.language,
            ctx.feats,
        )
    except ShapingFailed as e:
        raise _cannot(font, ctx, start, end, str(e)) from None
    if limited:
        # What HarfBuzz's buffer holds once its limits ended a lookup: drawn where it is glyphs of this
        # font for this run's characters (as hb-shape prints it), refused where it is not.
        cl = infos[:, 2]
        if not len(infos) or int(infos[:, 0].max()) >= font.num_glyphs or cl.min() < start or cl.max() >= end:
            raise _cannot(font, ctx, start, end, "HarfBuzz stopped (operation or memory limit) with no usable glyphs")
        ctx.warnings.setdefault(LimitWarning(font.family, start, end, len(infos), ctx.text[start:end][:40]), None)
    g = np.empty(len(infos), GLYPH_DTYPE)
    return g, _glyph_rows(infos, pos, 1.0 / font.units_per_em, run.direction == "rtl", k, ri, g)


@jit
def _glyph_rows(
    infos: np.ndarray, pos: np.ndarray, inv: float, reverse: bool, font: int, run: int, g: np.ndarray
) -> int:
    """HarfBuzz rows -> GLYPH_DTYPE (em units); reversed for a right-to-left run, whose glyphs
    HarfBuzz returns in visual order, so that they are stored in logical order (clusters ascending).
    Returns the number of glyph-0 rows (clusters the font lacks)."""
    n = infos.shape[0]
    missing = 0
    for k in range(n):
        r = n - 1 - k if reverse else k
        o = g[k]
        o.font = font
        o.run = run
        o.gid = infos[r, 0]
        missing += infos[r, 0] == 0
        o.cluster = infos[r, 2]
        o.x_advance = pos[r, 0] * inv
        o.y_advance = pos[r, 1] * inv
        o.x_offset = pos[r, 2] * inv
        o.y_offset = pos[r, 3] * inv
    return missing


def _bad_spans(g: np.ndarray, end: int) -> list[tuple[int, int]]:
    """Text ranges of consecutive clusters containing glyph 0."""
    bad = g["gid"] == 0
    if not bad.any():
        return []
    cl = g["cluster"]
    first = np.flatnonzero(np.concatenate(([True], cl[1:] != cl[:-1])))
    cbad = np.logical_or.reduceat(bad, first)
    cstart = cl[first]
    cend = np.append(cstart[1:], end)
    spans: list[tuple[int, int]] = []
    for a, b in zip(cstart[cbad].tolist(), cend[cbad].tolist()):
        if spans and spans[-1][1] == a:
            spans[-1] = (spans[-1][0], b)
        else:
            spans.append((a, b))
    return spans


def _resolve(
    fonts: tuple[Font, ...], k: int, ctx: _Context, start: int, end: int, run: Run, ri: int, missing: set[int]
) -> np.ndarray:
    """Glyphs for text[start:end], fonts[k:] tried in order for the clusters each lacks."""
    g, bad = _hb_shape(fonts[k], ctx, start, end, run, k, ri)
    if k + 1 < len(fonts) and not ctx.text.isascii():  # emoji to a colour font of the chain (UTS #51)
        bad += defer_to_color_font(g, fonts, k, np.frombuffer(ctx.utf32, np.uint32), end)
    if not bad:
        return g
    spans = _bad_spans(g, end)
    last = k + 1 >= len(fonts)
    if last:
        # No font left: the primary's .notdef stands in; report the code points.
        for a, b in spans:
            missing.update(ord(c) for c in ctx.text[a:b])
        if k == 0:
            return g
    parts, i, cl = [], 0, g["cluster"]
    for a, b in spans:
        i0, i1 = np.searchsorted(cl, (a, b)).tolist()
        parts.append(g[i:i0])
        if last:
            sub, _ = _hb_shape(fonts[0], ctx, a, b, run, 0, ri)
        else:
            sub = _resolve(fonts, k + 1, ctx, a, b, run, ri, missing)
        parts.append(sub)
        i = i1
    parts.append(g[i:])
    return np.concatenate(parts)


def shape(
    text: str,
    font: Font | str | None = None,
    *,
    fallback: Sequence[Font | str] | Font | str | _Bundled | None = BUNDLED,
    features: Mapping[str, bool | int] | None = None,
    direction: str | None = None,
    language: str | None = None,
    script: str | None = None,
) -> ShapedText:
    """Shape one paragraph of ``text`` with ``font`` (and ``fallback`` fonts for what it lacks: by default
    the bundled fonts, see glyphmask.font.bundled_fallback; None or [] for none).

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
        check.fail("text", text, "str", got=type(text).__name__)
    return shape_checked(
        text,
        check_fonts(font, fallback),
        check_features(features),
        check_direction(direction),
        check_language(language),
        check_script(script),
    )


def shape_checked(
    text: str, fonts: tuple, feats: tuple, direction: str | None, language: str | None, script: str | None
) -> ShapedText:
    """:func:`shape` for arguments already checked (fonts a tuple of Font, feats from check_features)."""
    key = (text, tuple(f.key for f in fonts), feats, direction, language, script)
    hit = _CACHE.get(key)
    if hit is not None:
        return hit
    result = _shape_uncached(text, fonts, feats, direction, language, script)
    _CACHE.put(key, result)
    return result


def _shape_uncached(
    text: str, fonts: tuple, feats: tuple, direction: str | None, language: str | None, script: str | None
) -> ShapedText:
    if text.isascii() and direction != "rtl":
        # Fast path: ASCII is left-to-right, one run (Latin, or common if no letters).
        base, lv = 0, np.zeros(len(text), np.uint8)
        sc = script or ("Latn" if text.upper() != text.lower() else "Zyyy")  # ASCII: letters change case
        runs = [Run(0, len(text), 0, sc, "ltr")] if text else []
    else:
        base = _base_level(text, direction)
        levels = _bidi_levels(text, base)
        runs = _runs(text, levels, script)
        lv = np.array(levels, dtype=np.uint8)
    ctx = _Context(text, text.encode("utf-32-le"), language, feats, {})
    missing: set[int] = set()
    parts = []
    for ri, run in enumerate(runs):
        g = _resolve(fonts, 0, ctx, run.start, run.end, run, ri, missing)
        parts.append(g)
        if ri & 15 == 15:
            cancel.check()
    glyphs = (parts[0] if len(parts) == 1 else np.concatenate(parts)) if parts else np.zeros(0, GLYPH_DTYPE)
    glyphs.setflags(write=False)
    lv.setflags(write=False)
    return ShapedText(text, fonts, glyphs, tuple(runs), base, lv, tuple(sorted(missing)), tuple(ctx.warnings))
