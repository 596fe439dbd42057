"""Service engine: served fonts by name, request normalisation, limits, ETags and the result cache.

The HTTP layer (glyphmask.service.app) hands plain values here and gets bytes back;
everything that is not HTTP (which font a name means, what a request may
cost, what the cache key is) lives here, so it is testable without a server.
"""

from __future__ import annotations

import hashlib
import json
import logging
import math
import threading
import unicodedata
from collections import OrderedDict
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

import glyphmask
from glyphmask import Font, GlyphCache, layout_text, parse_color, render_text
from glyphmask.font import FONT_SUFFIXES
from glyphmask.shaping import check_features

from .settings import Settings

__all__ = ["ServiceError", "ResultCache", "FontSet", "ServedFont", "Engine", "Rendered", "MEDIA_TYPES"]

log = logging.getLogger("glyphmask.service")

MEDIA_TYPES = {"png": "image/png", "webp": "image/webp"}


class ServiceError(Exception):
    """A request the service refuses: HTTP status, error code and a detail for the client."""

    def __init__(self, status: int, code: str, detail: str):
        super().__init__(detail)
        self.status, self.code, self.detail = status, code, detail


def _invalid(detail: str) -> ServiceError:
    return ServiceError(422, "invalid_field", detail)


# -- result cache ----------------------------------------------------------------

class ResultCache:
    """Thread-safe LRU of encoded images bounded by total bytes.

    >>> c = ResultCache(10)
    >>> c.put("a", b"123456"); c.put("b", b"7890"); c.put("c", b"x")
    >>> c.get("a") is None, c.get("b"), c.stats()["bytes"]
    (True, b'7890', 5)
    """

    def __init__(self, max_bytes: int):
        self.max_bytes = int(max_bytes)
        self._d: OrderedDict[str, bytes] = OrderedDict()
        self._bytes = 0
        self._lock = threading.Lock()
        self.hits = self.misses = self.evictions = 0

    def get(self, key: str) -> bytes | None:
        with self._lock:
            v = self._d.get(key)
            if v is None:
                self.misses += 1
                return None
            self._d.move_to_end(key)
            self.hits += 1
            return v

    def peek(self, key: str) -> bytes | None:
        """Like get, but a miss is not counted (the caller will get() again where it renders)."""
        with self._lock:
            v = self._d.get(key)
            if v is not None:
                self._d.move_to_end(key)
                self.hits += 1
            return v

    def put(self, key: str, value: bytes) -> None:
        if len(value) > self.max_bytes:
            return  # would evict everything else and still not fit
        with self._lock:
            old = self._d.pop(key, None)
            if old is not None:
                self._bytes -= len(old)
            self._d[key] = value
            self._bytes += len(value)
            while self._bytes > self.max_bytes:
                _, v = self._d.popitem(last=False)
                self._bytes -= len(v)
                self.evictions += 1

    def stats(self) -> dict:
        with self._lock:
            return {"hits": self.hits, "misses": self.misses, "entries": len(self._d), "bytes": self._bytes,
                    "evictions": self.evictions, "max_bytes": self.max_bytes}


# -- fonts -----------------------------------------------------------------------

def _norm(s: str) -> str:
    """Name matching as the library does it: ignore case, spaces, hyphens and underscores."""
    return "".join(ch for ch in s.casefold() if ch not in " -_")


@dataclass(frozen=True)
class ServedFont:
    name: str          # file stem: the name clients use
    family: str
    style: str
    font: Font         # loaded once, default variation location
    path: str          # server side only; never sent to clients

    @property
    def digest(self) -> str:
        return self.font.identity[0]

    def describe(self) -> dict:
        return {"name": self.name, "family": self.family, "style": self.style,
                "num_glyphs": self.font.num_glyphs,
                "axes": [{"tag": a.tag, "name": a.name, "min": a.min, "default": a.default, "max": a.max}
                         for a in self.font.axes],
                "named_instances": [i.name for i in getattr(self.font, "named_instances", ())]}


class FontSet:
    """The fonts of one folder, loaded once; looked up by file stem or family name, never by path."""

    def __init__(self, folder: str, default: str):
        self.folder = Path(folder)
        fonts = []
        if self.folder.is_dir():
            for p in sorted(self.folder.iterdir()):
                if p.suffix.lower() not in FONT_SUFFIXES or not p.is_file():
                    continue
                try:
                    f = Font(p)
                except (ValueError, OSError):
                    continue  # an unreadable file is not served, as list_fonts skips it
                fonts.append(ServedFont(p.stem, f.family, f.style, f, str(p)))
        if not fonts:
            raise RuntimeError(f"no usable fonts in {self.folder} (set GLYPHMASK_FONTS to a folder of fonts)")
        self.fonts = fonts
        self._by_stem = {_norm(f.name): f for f in fonts}
        self._by_family: dict[str, ServedFont] = {}
        for f in sorted(fonts, key=lambda f: _norm(f.style) not in ("regular", "book")):
            self._by_family.setdefault(_norm(f.family), f)
        self.default = self.find(default) if self._lookup(default) else fonts[0]
        # What every text render may depend on (fallback fonts included): part of each ETag.
        self.digest = hashlib.blake2b("".join(f.digest for f in fonts).encode(), digest_size=8).hexdigest()
        self._variants: OrderedDict = OrderedDict()
        self._lock = threading.Lock()

    def _lookup(self, name: str) -> ServedFont | None:
        key = _norm(name)
        return self._by_stem.get(key) or self._by_family.get(key)

    def find(self, name: str | None) -> ServedFont:
        if name is None or name == "":
            return self.default
        f = self._lookup(name) if isinstance(name, str) else None
        if f is None:
            raise ServiceError(404, "unknown_font", f"font: {str(name)[:100]!r} is not served; "
                               f"available: {', '.join(f.name for f in self.fonts)} (see GET /v1/fonts)")
        return f

    def variant(self, served: ServedFont, variations) -> Font:
        """The font at a variation location; instances are kept (a small LRU) so their glyph caches are reused."""
        if not variations:
            return served.font
        key = (served.name, json.dumps(variations, sort_keys=True))
        with self._lock:
            f = self._variants.get(key)
            if f is not None:
                self._variants.move_to_end(key)
                return f
        f = Font(served.path, variations=variations)  # ValueError names "variations" on bad input
        with self._lock:
            self._variants[key] = f
            while len(self._variants) > 64:
                self._variants.popitem(last=False)
        return f


# -- request normalisation ---------------------------------------------------------

def _pairs(value, field: str) -> dict | str:
    """"liga=0,tnum" -> {"liga": 0, "tnum": 1}; a mapping passes through."""
    if isinstance(value, Mapping):
        return dict(value)
    out: dict[str, Any] = {}
    for item in filter(None, (t.strip() for t in str(value).split(","))):
        tag, sep, val = item.partition("=")
        v = val.strip().lower()
        if not sep or v in ("1", "on", "true"):
            out[tag.strip()] = 1 if field == "features" else v
        elif v in ("0", "off", "false"):
            out[tag.strip()] = 0
        else:
            try:
                out[tag.strip()] = int(v) if field == "features" else float(v)
            except ValueError:
                raise _invalid(f"{field}: got {item!r}, expected TAG=NUMBER pairs separated by commas, "
                               f"e.g. {'liga=0,tnum' if field == 'features' else 'wght=700'}") from None
    return out


def _variations(value):
    """None, a named instance ("Bold"), "wght=700,..." or a dict -> what Font(variations=) accepts."""
    if value is None or value == "" or value == {}:
        return None
    if isinstance(value, str) and "=" not in value:
        return value.strip()
    return _pairs(value, "variations")


@dataclass(frozen=True)
class Rendered:
    body: bytes
    media_type: str
    etag: str
    cached: bool


def _etag(*parts) -> str:
    raw = json.dumps([glyphmask.__version__, *parts], sort_keys=True, separators=(",", ":"), default=repr)
    return '"' + hashlib.blake2b(raw.encode(), digest_size=16).hexdigest() + '"'


class Engine:
    """Renders text and scenes within the settings' limits, through the result and glyph caches."""

    def __init__(self, settings: Settings):
        self.settings = settings
        self.fonts = FontSet(settings.fonts, settings.default_font)
        self.glyph_cache = GlyphCache(settings.glyph_cache_bytes)
        self.results = ResultCache(settings.result_cache_bytes)

    def warm_up(self) -> None:
        """Compile (or load from numba's cache) every kernel a request can reach, before serving."""
        for samples in (16, 64):
            for fmt in MEDIA_TYPES:
                self._render_text(self.prepare_text({"text": "Hi", "samples": samples, "format": fmt}))
        items = [{"type": "triangle", "points": [[0, 0], [4, 0], [0, 4]]},
                 {"type": "mesh", "vertices": [[0, 0], [4, 0], [0, 4]], "triangles": [[0, 1, 2]], "colors": ["#f00"]},
                 {"type": "line", "from": [0, 0], "to": [4, 4], "width": 1, "cap": "round"},
                 {"type": "polyline", "points": [[0, 0], [3, 1], [1, 3]], "width": 0.5, "join": "round"},
                 {"type": "path", "d": "M0 0H2V2Z", "fill_rule": "evenodd"}]
        try:  # every kernel variant a scene can select: samples x compositing x edge masks
            for samples in (16, 64):
                for comp in ("source-over", "samples"):
                    for em in ("table", "exact"):
                        self.render_scene({"width": 4, "height": 4, "samples": samples, "compositing": comp,
                                           "edge_masks": em, "items": items}, "png", use_cache=False)
        except ServiceError as e:
            log.warning("scene warm-up failed, /v1/scene may be slow or unavailable: %s", e.detail)

    # -- text --------------------------------------------------------------------

    def prepare_text(self, fields: Mapping[str, Any]) -> tuple[str, dict, str]:
        """(etag, render_text keywords, format) for validated request fields; raises ServiceError."""
        s = self.settings
        text = fields.get("text")
        if not isinstance(text, str):
            raise _invalid("text: missing, expected a string")
        if len(text) > s.max_text_chars:
            raise _invalid(f"text: {len(text)} characters, at most {s.max_text_chars} are allowed")
        size = 16.0 if fields.get("size") is None else fields["size"]
        if not isinstance(size, (int, float)) or isinstance(size, bool) or not s.min_size <= size <= s.max_size:
            raise _invalid(f"size: got {size!r}, expected a number of px per em in {s.min_size:g}..{s.max_size:g}")
        for name in ("width", "height"):
            v = fields.get(name)
            if v is not None and not 1 <= v <= s.max_side:
                raise _invalid(f"{name}: got {v!r}, expected an integer in 1..{s.max_side} (px)")
        if fields.get("width") and fields.get("height") and fields["width"] * fields["height"] > s.max_pixels:
            raise _invalid(f"width x height: {fields['width']}x{fields['height']} px, at most {s.max_pixels} px allowed")
        padding = fields.get("padding", 0) or 0
        if not 0 <= padding <= s.max_side:
            raise _invalid(f"padding: got {padding!r}, expected an integer in 0..{s.max_side} (px)")
        fmt = fields.get("format") or "png"
        if fmt not in MEDIA_TYPES:
            raise _invalid(f"format: got {fmt!r}, expected 'png' or 'webp'")
        served = self.fonts.find(fields.get("font"))
        try:
            variations = _variations(fields.get("variations"))
            font = self.fonts.variant(served, variations)
            color = fields.get("color") or "#000000"
            bg = fields.get("background")
            background = None if bg in (None, "") else bg
            # Parsed only for the cache key ("#000" and "#000000ff" are one image); the renderer gets the text.
            rgba = parse_color(color, "color"), None if background is None else parse_color(background, "background")
        except ValueError as e:
            raise _invalid(str(e)) from None
        def get(name, default):
            v = fields.get(name)
            return default if v is None else v

        features = fields.get("features")
        kw = dict(font=font, size=float(size), color=color, background=background,
                  width=fields.get("width"), height=fields.get("height"), max_width=fields.get("max_width"),
                  align=fields.get("align") or "left", line_height=float(get("line_height", 1.0)),
                  letter_spacing=float(get("letter_spacing", 0.0)), padding=int(padding),
                  features=None if features in (None, "", {}) else _pairs(features, "features"),
                  direction=fields.get("direction") or None, language=fields.get("language") or None,
                  samples=int(get("samples", 16)), gamma=float(get("gamma", 1.0)),
                  linear=bool(get("linear", False)),
                  fallback=tuple(f.font for f in self.fonts.fonts if f is not served) if s.fallback else ())
        # Text is normalised to NFC so canonically equal strings share a cache entry (HarfBuzz shapes them alike).
        kw_text = unicodedata.normalize("NFC", text)
        key = {k: v for k, v in kw.items() if k not in ("font", "fallback")}
        try:
            key["features"] = check_features(kw["features"])  # {"liga": False} and "liga=0" are one request
        except ValueError as e:
            raise _invalid(str(e)) from None
        key.update(color=rgba[0], background=rgba[1], text=kw_text, font=served.name, location=font.location, fonts=self.fonts.digest,
                   fallback=s.fallback, format=fmt)
        return _etag("text", key), {"text": kw_text, **kw}, fmt

    def _check_output(self, width: int, height: int, what: str) -> None:
        s = self.settings
        if width > s.max_side or height > s.max_side or width * height > s.max_pixels:
            raise _invalid(f"{what}: the image would be {width}x{height} px; at most {s.max_side} px per side and "
                           f"{s.max_pixels} px in all are allowed (pass max_width to wrap, or a smaller size)")

    def _precheck_text(self, kw: dict) -> None:
        """Refuse oversized output from the layout alone, before any pixel is allocated."""
        if kw["width"] is not None and kw["height"] is not None:
            return  # checked with the fields
        lay = layout_text(kw["text"], kw["font"], kw["size"], max_width=kw["max_width"], align=kw["align"],
                          line_height=kw["line_height"], letter_spacing=kw["letter_spacing"],
                          features=kw["features"], direction=kw["direction"], language=kw["language"],
                          fallback=kw["fallback"])
        x0, y0, x1, y1 = lay.ink_bounds or lay.bounds
        pad = kw["padding"]
        # The ink box plus padding, as render_text sizes its canvas (within a pixel).
        w = kw["width"] or math.ceil(x1) - math.floor(x0) + 2 * pad
        h = kw["height"] or math.ceil(y1) - math.floor(y0) + 2 * pad
        self._check_output(int(w), int(h), "width x height")

    def _render_text(self, prepared) -> bytes:
        _, kw, fmt = prepared
        try:
            self._precheck_text(kw)
            img = render_text(cache=self.glyph_cache, **kw)
            self._check_output(img.width, img.height, "width x height")
            return img.encode(fmt)
        except ValueError as e:
            raise _invalid(str(e)) from None

    def cached(self, prepared) -> Rendered | None:
        """The cached answer to a prepared text request, or None (the miss is counted when it renders)."""
        etag, _, fmt = prepared
        body = self.results.peek(etag)
        return None if body is None else Rendered(body, MEDIA_TYPES[fmt], etag, True)

    def render_text(self, prepared) -> Rendered:
        """Render (or fetch) a prepared text request; runs in a worker thread."""
        etag, _, fmt = prepared
        body = self.results.get(etag)
        if body is not None:
            return Rendered(body, MEDIA_TYPES[fmt], etag, True)
        body = self._render_text(prepared)
        self.results.put(etag, body)
        return Rendered(body, MEDIA_TYPES[fmt], etag, False)

    # -- scenes -------------------------------------------------------------------

    def _check_scene(self, scene: dict) -> None:
        s = self.settings
        items = scene.get("items", [])
        if isinstance(items, list) and len(items) > s.max_scene_items:
            raise _invalid(f"items: {len(items)} items, at most {s.max_scene_items} are allowed")
        w, h = scene.get("width"), scene.get("height")
        if all(isinstance(v, int) and not isinstance(v, bool) for v in (w, h)) and w >= 1 and h >= 1:
            self._check_output(w, h, "width x height")
        for k, it in enumerate(items if isinstance(items, list) else ()):
            # Text items name fonts: only served names may reach the library, never a path.
            if isinstance(it, dict) and it.get("type") == "text" and it.get("font") is not None:
                if not isinstance(it["font"], str):
                    raise _invalid(f"items[{k}].font: got {it['font']!r}, expected a served font name")
                # The library resolves scene fonts by name in GLYPHMASK_FONTS (the served folder under
                # `glyphmask serve`); hand it the canonical file stem, which that lookup matches first.
                it["font"] = self.fonts.find(it["font"]).name

    def render_scene(self, scene: dict, fmt: str = "png", *, use_cache: bool = True) -> Rendered:
        """Validate limits, then render (or fetch) a scene dict; runs in a worker thread."""
        if fmt not in MEDIA_TYPES:
            raise _invalid(f"format: got {fmt!r}, expected 'png' or 'webp'")
        if not isinstance(scene, dict):
            raise _invalid("scene: expected a JSON object")
        self._check_scene(scene)
        etag = _etag("scene", scene, self.fonts.digest, fmt)
        body = self.results.get(etag) if use_cache else None
        if body is not None:
            return Rendered(body, MEDIA_TYPES[fmt], etag, True)
        render_scene = _scene_renderer()
        try:
            img = render_scene(scene)
            body = img.encode(fmt)
        except ValueError as e:
            raise _invalid(str(e)) from None
        if use_cache:
            self.results.put(etag, body)
        return Rendered(body, MEDIA_TYPES[fmt], etag, False)


def _scene_renderer():
    # Imported lazily: the service starts (and serves text) even where scenes are missing or broken.
    try:
        from glyphmask.scene import render_scene
    except Exception as e:  # ImportError, or an error inside a module being written
        raise ServiceError(503, "scenes_unavailable",
                           f"scene rendering is not available in this build ({type(e).__name__})") from None
    return render_scene
