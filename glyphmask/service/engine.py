"""Service engine: request fields parsed once, served fonts, work estimates, ETags, caches and renders.

The HTTP layer (glyphmask.service.app) hands raw query strings and bodies here
and gets bytes back; everything that is not HTTP (what a field may be, which
font a name means, what a request may cost, what the cache key is) lives here,
so it is testable without a server. Every refusal is a :class:`ServiceError`
with a status, a code and a detail that names the field.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import logging
import math
import unicodedata
import urllib.parse
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import glyphmask
from glyphmask import Font, FontError, GlyphCache, check, config, layout_text, render_text
from glyphmask.colorfont import warm as warm_colour_font
from glyphmask.font import FontIndex
from glyphmask.glyphstroke import stroke_work
from glyphmask.lru import LRUCache, all_caches
from glyphmask.options import ALIGNS, ANCHOR_X, ANCHOR_Y, TextOptions, parse_features, parse_variations, text_options
from glyphmask.text import canvas_size

from .settings import Settings

__all__ = [
    "MEDIA_TYPES",
    "TEXT_FIELDS",
    "Engine",
    "FontSet",
    "PreparedText",
    "ServedFont",
    "ServiceError",
    "parse_json",
    "parse_text_json",
    "parse_text_query",
    "scene_work",
    "text_work",
]

log = logging.getLogger("glyphmask.service")

MEDIA_TYPES = {"png": "image/png", "webp": "image/webp"}


class ServiceError(Exception):
    """A request the service refuses: HTTP status, error code and a detail for the client."""

    def __init__(self, status: int, code: str, detail: str):
        super().__init__(detail)
        self.status, self.code, self.detail = status, code, detail


def _invalid(detail: str) -> ServiceError:
    return ServiceError(422, "invalid_field", detail)


def _font_fault(e: FontError) -> ServiceError:
    """A served font that cannot be drawn (a damaged file): the server's fault, not the request's. 503, its
    message (which names the file by its path) logged here and kept out of the answer."""
    log.error("a served font cannot be drawn: %s", e)
    return ServiceError(
        503, "font_error", "a served font cannot be drawn (its file is damaged; the server's log says which)"
    )


def _show(v) -> str:
    return check.show(v, 60)


def _bad(field: str, value, expected: str, *, got: str | None = None, code: str = "invalid_field") -> ServiceError:
    """422 with the library's one message form: ``field: got X, expected Y``."""
    return ServiceError(422, code, check.message(field, value, expected, got=got, spell=_show))


# -- text fields: one table for parsing, validation ranges live in Settings ------------------------------


@dataclass(frozen=True)
class TextField:
    name: str
    kind: str  # "str", "number", "int", "bool", "choice", "pairs"
    default: Any
    description: str
    choices: tuple = ()
    note: str = ""  # said after "expected ..." when a value is refused


_D = {f.name: f.default for f in dataclasses.fields(TextOptions)}  # the library's defaults are the service's

TEXT_FIELDS: tuple[TextField, ...] = (
    TextField("text", "str", None, "the text; \\n starts a new line; at most 10,000 characters by default"),
    TextField("font", "str", None, "a served font's name or family (GET /v1/fonts); default: the service's"),
    TextField("size", "number", _D["size"], "pixels per em, 1..1024 by default"),
    TextField(
        "color", "str", _D["color"], "CSS colour: #rgb ... #rrggbbaa, a name (red), rgb(), rgba(), hsl() or hsla()"
    ),
    TextField("background", "str", _D["background"], "CSS colour; default transparent"),
    TextField("width", "int", _D["width"], "canvas width, px (default: ink box plus padding)"),
    TextField("height", "int", _D["height"], "canvas height, px (default: ink box plus padding)"),
    TextField("max_width", "number", _D["max_width"], "wrap lines at this width, px"),
    TextField("align", "choice", _D["align"], "line alignment", ALIGNS),
    TextField("line_height", "number", _D["line_height"], "multiple of the font's line spacing"),
    TextField("letter_spacing", "number", _D["letter_spacing"], "px added after each character"),
    TextField("padding", "int", _D["padding"], "px around the ink box"),
    TextField("features", "pairs", None, "OpenType features, e.g. liga=0,tnum (POST: also an object)"),
    TextField("variations", "pairs", None, "axis values (wght=700) or a named instance (Bold); POST: also an object"),
    TextField(
        "direction",
        "choice",
        _D["direction"],
        "base direction, ltr or rtl (default: from the text); vertical text is not supported",
        ("ltr", "rtl"),
        "vertical text is not supported",
    ),
    TextField("language", "str", None, "BCP 47 tag, e.g. ar"),
    TextField(
        "fallback",
        "bool",
        True,
        "draw characters the font lacks from the service's fallback fonts (colour emoji first); false: "
        "none, they draw as the font's missing-glyph box (no fallback where the service runs without one)",
    ),
    TextField("samples", "choice", _D["samples"], "samples per pixel", (16, 64)),
    TextField("gamma", "number", _D["gamma"], "coverage gamma, 0.1..10; > 1 thickens"),
    TextField("linear", "bool", _D["linear"], "blend in linear light instead of sRGB values"),
    TextField(
        "stroke_width",
        "number",
        _D["stroke_width"],
        "outline text: the glyphs grown by this many px "
        "(0..256, to 1/64 px), round joins, drawn under the fill "
        "(Pillow's stroke_width)",
    ),
    TextField("stroke_color", "str", _D["stroke_color"], "CSS colour of the outline (default: color)"),
    TextField(
        "anchor",
        "choice",
        _D["anchor"],
        "Pillow's text anchor: horizontal l/m/r then vertical a/t/m/s/b/d "
        "(la, mm, rs, ...), the point of the text placed at x, y; the "
        "response header X-Glyphmask-Origin is its pixel position in the "
        "image",
        tuple(h + v for h in ANCHOR_X for v in ANCHOR_Y),
    ),
    TextField(
        "x",
        "number",
        None,
        "x of the anchor point on the canvas, px (with y, width and height; default: the layout's own placement)",
    ),
    TextField("y", "number", None, "y of the anchor point on the canvas, px (with x, width and height)"),
    TextField("palette", "int", _D["palette"], "CPAL palette of colour fonts (COLR); one a font lacks reads as 0"),
    TextField("format", "choice", "png", "image format", ("png", "webp")),
)
_BY_NAME = {f.name: f for f in TEXT_FIELDS}
_KEY_FIELDS = tuple(n for n in TextOptions.fields() if n not in ("font", "fallback"))  # in ETags (fonts by name)
_MAX_STR = 200  # every string field but text


def _unknown(name: str) -> ServiceError:
    return _bad(name[:40], None, f"one of the fields {', '.join(_BY_NAME)}", got="an unknown field")


def _from_string(f: TextField, raw: str):
    """A query-string value -> the field's type (ranges are checked later, with the JSON values)."""
    if f.kind in ("str", "pairs"):
        return raw
    if f.kind == "bool":
        v = raw.strip().lower()
        if v not in check.TRUE_WORDS + check.FALSE_WORDS:
            raise _bad(f.name, raw, "true or false")
        return v in check.TRUE_WORDS
    if f.kind == "choice" and not isinstance(f.choices[0], int):
        return raw
    try:
        return int(raw) if f.kind == "int" or f.kind == "choice" else float(raw)
    except ValueError:
        kind = "an integer" if f.kind in ("int", "choice") else "a number"
        raise _bad(f.name, raw, kind) from None


def _check_type(f: TextField, v):
    """A JSON value of the field's type (None: the default), else 422 naming the field."""
    if v is None:
        return f.default
    ok = {
        "str": lambda: isinstance(v, str),
        "number": lambda: isinstance(v, (int, float)) and not isinstance(v, bool),
        "int": lambda: isinstance(v, int) and not isinstance(v, bool),
        "bool": lambda: isinstance(v, bool),
        "choice": lambda: not isinstance(v, bool) and v in f.choices,
        "pairs": lambda: isinstance(v, (str, dict)),
    }[f.kind]()
    if not ok:
        expected = {
            "str": "a string",
            "number": "a number",
            "int": "an integer",
            "bool": "true or false",
            "choice": "one of " + ", ".join(map(repr, f.choices)),
            "pairs": "a string like TAG=VALUE,... or an object",
        }[f.kind]
        raise _bad(f.name, v, expected + (f" ({f.note})" if f.note else ""))
    if isinstance(v, str) and f.name != "text" and len(v) > _MAX_STR:
        raise _bad(f.name, v, f"at most {_MAX_STR}", got=f"{len(v)} characters")
    if f.kind == "number":
        try:
            x = float(v)
        except OverflowError:  # an integer beyond float range
            x = math.inf
        if not math.isfinite(x):
            raise _bad(f.name, v, "a finite number")
        return x
    return v


def parse_text_query(query_string: bytes | str) -> dict:
    """GET /v1/text's query string -> typed fields (the last of repeated names wins)."""
    if isinstance(query_string, bytes):
        query_string = query_string.decode("latin-1")
    try:
        pairs = urllib.parse.parse_qsl(
            query_string,
            keep_blank_values=True,
            strict_parsing=False,
            errors="strict",
            max_num_fields=len(TEXT_FIELDS) * 2,
        )
    except ValueError as e:  # too many fields, or bytes that are not UTF-8
        raise _invalid(f"query: {e}") from None
    fields = {}
    for name, raw in pairs:
        f = _BY_NAME.get(name)
        if f is None:
            raise _unknown(name)
        fields[name] = None if raw == "" and f.name != "text" else _from_string(f, raw)
    return fields


def parse_text_json(body) -> dict:
    """POST /v1/text's decoded JSON -> fields."""
    if not isinstance(body, dict):
        raise _bad("body", body, "a JSON object of text fields")
    for name in body:
        if name not in _BY_NAME:
            raise _unknown(str(name))
    return dict(body)


def _no_constant(name: str):
    check.fail("body", None, "a finite number (JSON has no NaN or Infinity)", got=name)


def _bounded_int(text: str) -> int:
    # Integers beyond float range would overflow every float conversion downstream: refuse them here.
    if len(text.lstrip("-")) > 308:
        check.fail("body", None, "numbers within +-1e308", got=f"the integer {text[:20]}... of {len(text)} digits")
    return int(text)


def parse_json(body: bytes):
    """A request body -> JSON value; 422 for bad UTF-8, bad JSON, NaN/Infinity, numbers beyond +-1e308,
    or nesting deeper than the decoder's stack."""
    try:
        return json.loads(body, parse_constant=_no_constant, parse_int=_bounded_int)
    except json.JSONDecodeError as e:
        raise ServiceError(
            422, "invalid_json", f"body: not valid JSON ({e.msg} at line {e.lineno} column {e.colno})"
        ) from None
    except UnicodeDecodeError:
        raise ServiceError(422, "invalid_json", "body: not valid JSON (expected UTF-8 text)") from None
    except RecursionError:
        raise ServiceError(422, "invalid_json", "body: JSON nested too deeply") from None
    except ValueError as e:  # parse_constant / parse_int
        raise ServiceError(422, "invalid_json", str(e)) from None


# -- fonts -----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ServedFont:
    name: str  # file stem: the name clients use
    family: str
    style: str
    font: Font  # loaded once, default variation location
    path: str  # server side only; never sent to clients

    @property
    def digest(self) -> str:
        return self.font.identity[0]

    def describe(self) -> dict:
        return {
            "name": self.name,
            "family": self.family,
            "style": self.style,
            "num_glyphs": self.font.num_glyphs,
            "axes": [
                {"tag": a.tag, "name": a.name, "min": a.min, "default": a.default, "max": a.max} for a in self.font.axes
            ],
            "named_instances": [i.name for i in getattr(self.font, "named_instances", ())],
        }


class FontSet:
    """The fonts of one folder, loaded once; looked up by file stem or family name, never by path.

    Font instances at variation locations are kept in ``variants`` (an LRUCache bounded by bytes, each
    instance counted at twice its file size: the parsed tables and outlines it holds).
    """

    def __init__(self, folder: str, default: str, variant_bytes: int):
        self.folder = Path(folder)
        # The library's listing of the folder (unreadable files left out, as list_fonts does), its fonts
        # opened once. The library's own folder is served through the library's own set, so its fonts are
        # the very Fonts of glyphmask's fallback chain and resolve_font (not two copies once the byte-bounded
        # font cache has evicted one).
        same = self.folder.resolve() == glyphmask.font.font_dir().resolve()
        library = glyphmask.font.font_set() if same else glyphmask.font.FontSet(self.folder)
        fonts = [ServedFont(i.name, i.family, i.style, library.open(Path(i.path).name), i.path) for i in library.infos]
        if not fonts:
            raise RuntimeError(f"no usable fonts in {self.folder} (set GLYPHMASK_FONTS to a folder of fonts)")
        self.fonts = fonts
        self._index = FontIndex(fonts)  # the library's look-up: stem, then family preferring regular
        self.default = self._index.find(default) or fonts[0]
        self._chains: dict[tuple, tuple] = {}  # fallback chains, one per served font (a handful)
        # What every text render may depend on (fallback fonts included): part of each ETag.
        self.digest = hashlib.blake2b("".join(f.digest for f in fonts).encode(), digest_size=8).hexdigest()
        sizes = {f.path: 2 * Path(f.path).stat().st_size for f in fonts}
        self.variants = LRUCache(
            "service.font_variants",
            max_bytes=variant_bytes,
            sizeof=lambda f: sizes.get(str(getattr(f, "path", "")), 1 << 20),
        )

    def find(self, name: str | None) -> ServedFont:
        if name is None or name == "":
            return self.default
        f = self._index.find(name) if isinstance(name, str) else None
        if f is None:
            raise ServiceError(
                404,
                "unknown_font",
                f"font: {str(name)[:100]!r} is not served; "
                f"available: {', '.join(f.name for f in self.fonts)} (see GET /v1/fonts)",
            )
        return f

    def fallback(self, served: ServedFont, emoji: str) -> tuple:
        """The fallback chain of ``served``: the emoji font first (it has colour emoji that text fonts may
        also map in black), then the other served fonts in folder order."""
        key = (served.name, emoji)
        chain = self._chains.get(key)
        if chain is None:
            first = self._index.find(emoji) if emoji else None
            rest = [f for f in self.fonts if f is not served and f is not first]
            chain = tuple(f.font for f in ([first] if first is not None and first is not served else []) + rest)
            self._chains[key] = chain
        return chain

    def resolver(self, name: str | None) -> Font:
        """Scene text items' fonts (glyphmask's ``fonts=`` resolver): served names only; None: the default."""
        return self.find(name).font

    def variant_key(self, served: ServedFont, variations) -> tuple | None:
        return None if not variations else (served.name, json.dumps(variations, sort_keys=True))

    def variant(self, served: ServedFont, variations) -> Font | None:
        """The font at a variation location if already loaded (or needs none), else None."""
        key = self.variant_key(served, variations)
        return served.font if key is None else self.variants.get(key)

    def load_variant(self, served: ServedFont, variations) -> Font:
        """Load (file read and instancing: slow, call off the event loop) and keep a variation instance."""
        f = self.variant(served, variations)
        if f is None:
            try:
                f = Font(served.path, variations=variations)
            except ValueError as e:  # names "variations" on bad input
                raise _invalid(str(e)) from None
            self.variants.put(self.variant_key(served, variations), f)
        return f


def _etag(*parts) -> str:
    raw = json.dumps([glyphmask.__version__, *parts], sort_keys=True, separators=(",", ":"), default=repr)
    return '"' + hashlib.blake2b(raw.encode(), digest_size=16).hexdigest() + '"'


# -- work estimates: what a request may cost, known before any of it is done ------------------------------


def text_work(
    text: str, size: float, samples: int, width: int | None, height: int | None, stroke_width: float = 0.0
) -> int:
    """Sample-pixels a text render may touch: each distinct character's raster (size^2 x samples) plus
    each instance's draw (size^2), both clipped to the canvas when its size is given, plus the canvas.
    Outline text adds each distinct character's stroked raster (glyphstroke.stroke_work: it grows with the
    width squared) and each instance's draw of the grown glyph.

    >>> text_work("abca", 10, 16, None, None)       # 3 rasters x 100 px x 16 + 4 draws x 100 px
    5200
    >>> text_work("abca", 10, 16, None, None, 1.0)  # + 3 x stroke_work(10, 1, 16) + 4 draws x 144 px
    115879
    """
    area = size * size
    canvas = width * height if width is not None and height is not None else None
    if canvas is not None:
        area = min(area, canvas)
    glyphs = len(set(text) - {"\n", " "})
    work = glyphs * area * samples + len(text) * area + (canvas or 0)
    if stroke_width > 0:  # the raster is whole however little is visible; draws are clipped to the canvas
        grown = (size + 2 * stroke_width) ** 2
        work += glyphs * stroke_work(size, stroke_width, samples) + len(text) * min(grown, canvas or grown)
    return int(work)


def scene_work(scene) -> int:
    """Sample-pixels a scene may touch (the library's estimate, :meth:`glyphmask.Scene.work_estimate`)."""
    return int(scene.work_estimate())


# -- the engine ------------------------------------------------------------------------------------------


class _SceneFonts:
    """Scene text items' fonts: served names only (None: the default), and the service's fallback chain
    for items that name none (none when GLYPHMASK_FALLBACK is off: ``emoji`` None)."""

    def __init__(self, fonts: FontSet, emoji: str | None):
        self.fonts, self.emoji = fonts, emoji

    def __call__(self, name: str | None) -> Font:
        return self.fonts.resolver(name)

    def fallback(self, primary: Font) -> tuple:
        served = next((f for f in self.fonts.fonts if f.font is primary), None)
        return () if self.emoji is None or served is None else self.fonts.fallback(served, self.emoji)


class RenderedText(bytes):
    """An encoded text image (the response body, as cached) with ``origin``: the anchor point's pixel position
    in the image (Image.origin), answered as the X-Glyphmask-Origin header."""

    origin: tuple

    def __new__(cls, data: bytes, origin):
        self = super().__new__(cls, data)
        self.origin = (float(origin[0]), float(origin[1]))
        return self

    def origin_header(self) -> str:
        return "{!r},{!r}".format(*(round(c, 6) for c in self.origin))


@dataclass(frozen=True)
class PreparedText:
    """A validated text request: its ETag, text, TextOptions, format, work estimate and font loading."""

    etag: str
    text: str
    options: TextOptions
    fmt: str
    work: int
    served: ServedFont
    variations: Any  # not None while the variation instance still has to be loaded (options has the base font)


#: Shares of the one cache budget (Settings.cache_memory_bytes). The library's own caches (shaping,
#: layouts, text plans: whatever glyphmask.lru.all_caches() lists besides these) share what is left.
CACHE_SHARES = {"results": 0.25, "glyphs": 0.25, "font_variants": 0.125}


class Engine:
    """Renders text and scenes within the settings' limits, through the result and glyph caches."""

    def __init__(self, settings: Settings):
        self.settings = settings
        budget = settings.cache_memory_bytes
        results = min(settings.result_cache_bytes or int(budget * CACHE_SHARES["results"]), budget)
        self.results = LRUCache("service.results", max_bytes=results, sizeof=len)
        self.glyph_cache = GlyphCache(int(budget * CACHE_SHARES["glyphs"]), name="service.glyphs")
        self.fonts = FontSet(settings.fonts, settings.default_font, int(budget * CACHE_SHARES["font_variants"]))
        self._fit_library_caches(
            budget - results - sum(int(budget * CACHE_SHARES[k]) for k in ("glyphs", "font_variants"))
        )

    def _fit_library_caches(self, rest: int) -> None:
        """Resize the library's byte-bounded caches to share ``rest`` in proportion to their own bounds."""
        ours = {"service.results", "service.font_variants", "service.glyphs"}
        others = [c for c in all_caches() if c.name not in ours and c.max_bytes]
        total = sum(c.max_bytes or 0 for c in others)  # `or 0`: for mypy, none is None here
        for c in others:
            c.resize(max_bytes=max(0, int(rest * (c.max_bytes or 0) / total)), max_entries=c.max_entries)

    def cache_stats(self) -> list[tuple[str, int, int, int, int, int, int]]:
        """(name, hits, misses, evictions, entries, bytes, max_bytes) of every cache of the process."""
        # This engine's own caches from its objects (several apps in one process share registry names);
        # the library's from the registry.
        ours = [self.results, self.glyph_cache.lru, self.fonts.variants]
        rows = []
        for c in ours + [c for c in all_caches() if not c.name.startswith("service.")]:
            s = c.stats()
            rows.append((c.name, s.hits, s.misses, s.evictions, s.entries, s.bytes, s.max_bytes or 0))
        return rows

    def warm_requests(self, samples: int = 16) -> list[str]:
        """GET /v1/text query strings that together reach every text kernel a request can: every format, every
        served font (a variable one also at a non-default location: gvar), bidi and complex scripts, colour
        emoji, outline text, the compositing options (background, linear light, gamma, translucent colour)."""
        q = urllib.parse.urlencode
        base = {"samples": samples}
        reqs: list[dict[str, Any]] = [{"text": "Hi", "format": fmt} for fmt in MEDIA_TYPES]
        for served in self.fonts.fonts:
            reqs.append({"text": "Hamburg 0123", "font": served.name})
            if served.font.axes:  # gvar deltas (TrueType) or blended CFF2 charstrings
                far = ",".join(f"{a.tag}={a.max if a.max != a.default else a.min:g}" for a in served.font.axes)
                reqs.append({"text": "Hamburg 0123", "font": served.name, "variations": far})
        reqs += [
            {"text": "Hello مرحبا (123) שלום!\nनमस्ते", "max_width": 90, "align": "center"},  # bidi, fallbacks
            {"text": "\u2067abc\u2069 \u202bdef\u202c", "direction": "rtl"},
            {"text": "Hi \U0001f600\U0001f44d\U0001f3fd", "size": 20},  # colour glyphs (emoji font fallback)
            {"text": "Hi", "stroke_width": 1},
            {"text": "Hi", "stroke_width": 1.5, "stroke_color": "#f00", "background": "#fff"},
            {"text": "Hi", "color": "#1a4d80c0", "background": "#fff", "linear": "true", "gamma": 1.6},
            {"text": "Hi", "color": "#1a4d80c0", "linear": "true", "letter_spacing": 0.5, "padding": 2},
            {"text": "Wq", "size": 300},  # large glyphs
        ]
        return [q({**base, **r}) for r in reqs]

    def warm_up(self, samples: tuple[int, ...] = (16, 64)) -> None:
        """Compile (or load from numba's cache) every kernel a request can reach, before serving: the text
        requests of ``warm_requests`` and scenes of every item type, compositing and edge-mask mode, at every
        sample count in ``samples``; read the served colour fonts' tables (Noto Color Emoji: 1.6 s of
        fontTools, not on a request's path). ``glyphmask warmup`` runs it too (its "service" step), in
        several processes, so that ``glyphmask serve`` on an empty cache compiles on every core."""
        for served in self.fonts.fonts:
            try:
                warm_colour_font(served.font)
            except FontError as e:  # its colour glyphs are drawn from outlines (and reported) instead
                log.warning("font %s: colour tables unreadable: %s", served.name, e)
            except Exception as e:  # any other fault of one font skips its warm-up, never the server's start
                log.warning("font %s: warm-up skipped (%s: %s)", served.name, type(e).__name__, e)
        for n in samples:
            for qs in self.warm_requests(n):
                try:
                    self.render_text(self.prepare_text(parse_text_query(qs)))
                except ServiceError as e:  # a served font that cannot draw it: nothing more to compile there
                    log.info("warm-up request %s: %s", qs, e.detail)
        items = [
            {"type": "triangle", "points": [[0, 0], [4, 0], [0, 4]]},
            {"type": "triangle", "points": [[1, 0], [4, 3], [0, 4]], "color": "#2060c080"},
            {
                "type": "triangles",
                "points": [[[0, 0], [3, 0], [0, 3]], [[1, 1], [4, 2], [2, 4]]],
                "colors": ["#f00", "#00f8"],
            },
            {"type": "mesh", "vertices": [[0, 0], [4, 0], [0, 4]], "triangles": [[0, 1, 2]], "colors": ["#f00"]},
            {"type": "mesh", "vertices": [[0, 0], [4, 0], [4, 4], [0, 4]], "triangles": [[0, 1, 2], [0, 2, 3]]},
            {"type": "line", "from": [0, 0], "to": [4, 4], "width": 1, "cap": "round"},
            {"type": "line", "from": [0, 3], "to": [4, 1], "width": 0.5, "cap": "butt", "color": "#fff8"},
            {"type": "lines", "segments": [[[0, 1], [4, 2]], [[1, 4], [3, 0]]], "widths": [1, 2], "cap": "square"},
            {"type": "polyline", "points": [[0, 0], [3, 1], [1, 3]], "width": 0.5, "join": "round"},
            {"type": "polyline", "points": [[0, 0], [3, 1], [1, 3]], "width": 1, "join": "miter", "closed": True},
            {"type": "path", "d": "M0 0H4V4H0Z M1 1H3V3H1Z", "fill_rule": "evenodd"},
            {"type": "path", "d": "M0 0Q4 0 4 4C2 4 0 2 0 0Z", "color": "#0808"},
            {"type": "text", "text": "a", "size": 4},
        ]
        try:  # every kernel variant a scene can select: samples x compositing x edge masks x background
            for n in samples:
                for comp in ("source-over", "samples"):
                    for em in ("table", "exact"):
                        for background in (None, "#fff"):
                            scene = {"width": 6, "height": 6, "samples": n, "compositing": comp, "edge_masks": em}
                            if background:
                                scene["background"] = background
                            for fmt in MEDIA_TYPES:
                                self.render_scene(self.load_scene({**scene, "items": items}), fmt)
        except ServiceError as e:
            log.warning("scene warm-up failed, /v1/scene may be slow or unavailable: %s", e.detail)

    # -- text --------------------------------------------------------------------------------------------

    def prepare_text(self, fields: Mapping[str, Any]) -> PreparedText:
        """Validate typed fields (from parse_text_query / parse_text_json) once: ETag, keywords, work."""
        s = self.settings
        v = {f.name: _check_type(f, fields.get(f.name)) for f in TEXT_FIELDS}
        text = v["text"]
        if text is None:
            raise _bad("text", None, "a string", got="nothing")
        if len(text) > s.max_text_chars:
            raise _bad("text", text, f"at most {s.max_text_chars}", got=f"{len(text)} characters")
        size = v["size"]
        if not s.min_size <= size <= s.max_size:
            raise _bad("size", size, f"a number of px per em in {s.min_size:g}..{s.max_size:g}", got=f"{size:g}")
        for name in ("width", "height"):
            if v[name] is not None and not 1 <= v[name] <= s.max_side:
                raise _bad(name, v[name], f"an integer in 1..{s.max_side} (px)")
        if v["width"] and v["height"] and v["width"] * v["height"] > s.max_pixels:
            raise _bad(
                "width x height", None, f"at most {s.max_pixels} px in all", got=f"{v['width']}x{v['height']} px"
            )
        if not 0 <= v["padding"] <= s.max_side:
            raise _bad("padding", v["padding"], f"an integer in 0..{s.max_side} (px)")
        # Text is normalised to NFC so canonically equal strings share a cache entry (HarfBuzz shapes them alike).
        text = unicodedata.normalize("NFC", text)
        if not 0 <= v["stroke_width"] <= config.MAX_STROKE_WIDTH:
            raise _bad(
                "stroke_width",
                v["stroke_width"],
                f"a number of px in 0..{config.MAX_STROKE_WIDTH:g}",
                got=f"{v['stroke_width']:g}",
            )
        work = text_work(text, size, v["samples"], v["width"], v["height"], v["stroke_width"])
        if work > s.max_work:
            stroked = v["stroke_width"] > 0
            raise _bad(
                f"text x size x samples{' x stroke_width' if stroked else ''}",
                None,
                f"at most {s.max_work:.3g} (shorter text, a smaller size, 16 samples"
                f"{', a thinner stroke' if stroked else ''}, or a width and height that clip it)",
                got=f"about {work:.3g} sample-pixels of work",
                code="over_budget",
            )
        served = self.fonts.find(v["font"])
        try:
            variations = parse_variations(v["variations"])
            font = self.fonts.variant(served, variations)
            opts = text_options(  # checked once per distinct set of fields, not per request
                font=served.font if font is None else font,
                size=size,
                color=v["color"],
                background=v["background"] or None,
                width=v["width"],
                height=v["height"],
                max_width=v["max_width"],
                align=v["align"],
                line_height=v["line_height"],
                letter_spacing=v["letter_spacing"],
                padding=v["padding"],
                features=tuple(parse_features(v["features"]).items()),
                direction=v["direction"],
                language=v["language"] or None,
                samples=v["samples"],
                gamma=v["gamma"],
                linear=v["linear"],
                stroke_width=v["stroke_width"],
                stroke_color=v["stroke_color"] or None,
                origin=self._check_position(v),
                anchor=v["anchor"],
                palette=v["palette"],
                fallback=self.fonts.fallback(served, s.emoji_font) if s.fallback and v["fallback"] else (),
            )
        except ValueError as e:
            raise _invalid(str(e)) from None
        # The key: what decides the pixels, normalised ("#000" and "#000000ff", {"liga": False} and "liga=0"
        # are one image); fonts by served name, variations and the served set's digest.
        key = {k: getattr(opts, k) for k in _KEY_FIELDS}
        key.update(
            text=text,
            font=served.name,
            variations=variations,
            fonts=self.fonts.digest,
            fallback=s.fallback and v["fallback"],
            format=v["format"],
        )
        return PreparedText(
            _etag("text", key), text, opts, v["format"], work, served, variations if font is None else None
        )

    def _check_position(self, v: dict):
        """(x, y) of the anchor point on a fixed canvas, or None; 422 naming the field otherwise."""
        x, y = v["x"], v["y"]
        if x is None and y is None:
            return None
        if x is None or y is None:
            raise _bad(
                "y" if x is not None else "x",
                None,
                "x and y together (the anchor point's position on the canvas, px)",
                got="nothing",
            )
        if v["width"] is None or v["height"] is None:
            raise _bad("x, y", None, "with width and height (a position on a fixed canvas)", got=f"({x:g}, {y:g})")
        lim = self.settings.max_side
        for name, c in (("x", x), ("y", y)):
            if not -lim <= c <= 2 * lim:
                raise _bad(name, c, f"a number of px in {-lim}..{2 * lim}", got=f"{c:g}")
        return (x, y)

    def _check_output(self, width: int, height: int, what: str) -> None:
        s = self.settings
        if width > s.max_side or height > s.max_side or width * height > s.max_pixels:
            raise _bad(
                what,
                None,
                f"at most {s.max_side} px per side and {s.max_pixels} px in all (pass max_width "
                "to wrap, or a smaller size)",
                got=f"a {width}x{height} px image",
            )

    def _precheck_text(self, text: str, opts: TextOptions) -> None:
        """Refuse oversized output from the layout alone, before any pixel is allocated."""
        if opts.width is not None and opts.height is not None:
            return  # checked with the fields
        w, h = canvas_size(layout_text(text, options=opts), opts)  # the image render_text would make
        self._check_output(w, h, "width x height")

    def render_text(self, p: PreparedText) -> RenderedText:
        """The encoded image of a prepared request and where it sits (not cached here: the caller caches what
        it answers)."""
        opts = p.options
        if p.variations is not None:
            opts = opts.replace(font=self.fonts.load_variant(p.served, p.variations))
        try:
            self._precheck_text(p.text, opts)
            img = render_text(p.text, options=opts, cache=self.glyph_cache)
            self._check_output(img.width, img.height, "width x height")
            return RenderedText(img.encode(p.fmt), img.origin)
        except FontError as e:
            raise _font_fault(e) from None
        except ValueError as e:
            raise _invalid(str(e)) from None

    # -- scenes -------------------------------------------------------------------------------------------

    def scene_etag(self, body: bytes, fmt: str) -> str:
        """The ETag of a scene body: a hash of its bytes as sent (nothing re-serialised), format and fonts."""
        h = hashlib.blake2b(body, digest_size=16)
        h.update(f"\0{glyphmask.__version__}\0{fmt}\0{self.fonts.digest}".encode())
        return '"' + h.hexdigest() + '"'

    def load_scene(self, data):
        """Validate a scene once, by the library's loader (with the served fonts), then the service's limits."""
        s = self.settings
        if not isinstance(data, dict):  # the loader also reads JSON text and file paths: only objects reach it
            raise _bad("scene", data, "a JSON object")
        if isinstance(data.get("items"), list) and len(data["items"]) > s.max_scene_items:
            raise _bad("items", None, f"at most {s.max_scene_items}", got=f"{len(data['items'])} items")
        load = _scene_loader()
        try:
            scene = load(data, fonts=_SceneFonts(self.fonts, s.emoji_font if s.fallback else None))
        except ValueError as e:
            raise _invalid(str(e)) from None
        self._check_output(scene.width, scene.height, "width x height")
        work = scene_work(scene)
        if work > s.max_work:
            raise _bad(
                "items",
                None,
                f"at most {s.max_work:.3g}",
                code="over_budget",
                got=f"about {work:.3g} sample-pixels of work (items x covered area x samples)",
            )
        return scene

    def render_scene(self, scene, fmt: str) -> bytes:
        from glyphmask.scene import render_scene

        try:
            return render_scene(scene).encode(fmt)
        except FontError as e:
            raise _font_fault(e) from None
        except ValueError as e:
            raise _invalid(str(e)) from None


def _scene_loader() -> Callable:
    # Imported lazily: the service starts (and serves text) even where scenes are missing or broken.
    try:
        from glyphmask.scene import load_scene
    except Exception as e:  # ImportError, or an error inside a module being written
        raise ServiceError(
            503, "scenes_unavailable", f"scene rendering is not available in this build ({type(e).__name__})"
        ) from None
    return load_scene
