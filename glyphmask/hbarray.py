"""HarfBuzz shaping with array output: the library uharfbuzz ships, called through ctypes.

uharfbuzz hands glyph infos and positions back as one Python object per
glyph; turning those into arrays cost more than the shaping itself. Here a
run is shaped by the same HarfBuzz (uharfbuzz's own shared library, so the
results are those of ``uharfbuzz.shape``) into a per-thread reused buffer, and
its infos and positions are copied out as one (n, 5) uint32 / int32 block
each. Where a runaway GSUB/GPOS/morx lookup (one that recurses, re-triggers
itself or grows the buffer) meets HarfBuzz's operation, nesting or length limit,
HarfBuzz ends it and flags the buffer (hb_buffer_allocation_successful false,
uharfbuzz's MemoryError); the buffer then holds a defined, bounded result (at
most HarfBuzz's max-length factor times the input), the one hb-shape prints and
every HarfBuzz-based engine draws. It is read like any other, flagged ``limited``;
only a buffer left holding no glyphs is reported as ShapingFailed.

Fonts get their own hb_font_t, built from the same bytes, face index, scale
(units per em) and variation values as :attr:`glyphmask.font.Font.hb_font`.
"""

from __future__ import annotations

import ctypes
import functools
import threading
import types
import weakref
from typing import NamedTuple

import numpy as np
import uharfbuzz

from .fonttables import FontTable

__all__ = ["NATIVE", "Shaped", "ShapingFailed", "shape_run", "shape_run_uharfbuzz"]

_P = ctypes.c_void_p
_U = ctypes.c_uint
_SIGNATURES = (
    ("hb_blob_create", _P, (ctypes.c_char_p, _U, ctypes.c_int, _P, _P)),
    ("hb_blob_destroy", None, (_P,)),
    ("hb_face_create", _P, (_P, _U)),
    ("hb_face_destroy", None, (_P,)),
    ("hb_font_create", _P, (_P,)),
    ("hb_font_destroy", None, (_P,)),
    ("hb_font_set_scale", None, (_P, ctypes.c_int, ctypes.c_int)),
    ("hb_font_set_variations", None, (_P, _P, _U)),
    ("hb_buffer_create", _P, ()),
    ("hb_buffer_destroy", None, (_P,)),
    ("hb_buffer_clear_contents", None, (_P,)),
    ("hb_buffer_add_utf32", None, (_P, ctypes.c_char_p, ctypes.c_int, _U, ctypes.c_int)),
    ("hb_buffer_guess_segment_properties", None, (_P,)),
    ("hb_buffer_set_direction", None, (_P, ctypes.c_int)),
    ("hb_buffer_set_script", None, (_P, ctypes.c_uint32)),
    ("hb_buffer_set_language", None, (_P, _P)),
    ("hb_buffer_allocation_successful", ctypes.c_int, (_P,)),
    ("hb_buffer_get_content_type", ctypes.c_int, (_P,)),
    ("hb_buffer_get_glyph_infos", _P, (_P, ctypes.POINTER(_U))),
    ("hb_buffer_get_glyph_positions", _P, (_P, ctypes.POINTER(_U))),
    ("hb_shape", None, (_P, _P, _P, _U)),
    ("hb_script_from_string", ctypes.c_uint32, (ctypes.c_char_p, ctypes.c_int)),
    ("hb_language_from_string", _P, (ctypes.c_char_p, ctypes.c_int)),
    ("hb_tag_from_string", ctypes.c_uint32, (ctypes.c_char_p, ctypes.c_int)),
)


#: The bound functions, by name without the hb_ prefix (empty where _bind failed).
_hb = types.SimpleNamespace()


def _bind() -> bool:
    """Bind the hb_* functions from uharfbuzz's extension module; False where it does not export them
    (another build or version of uharfbuzz), and shaping then goes through uharfbuzz's own API.

    Through ctypes.PyDLL, whose calls keep the GIL (ctypes.CDLL's release it): uharfbuzz builds its HarfBuzz
    with HB_NO_MT (plain, non-atomic reference counts and lazy loaders; its Cython calls never release the
    GIL), so two threads inside it at once corrupt the heap (a shared font's cached shape plan, freed while
    in use: the test suite's threaded shaping test crashed the process about one run in four)."""
    try:
        lib = ctypes.PyDLL(uharfbuzz._harfbuzz.__file__)
        found = {name: getattr(lib, name) for name, _, _ in _SIGNATURES}
    except (OSError, AttributeError):
        return False
    for name, res, args in _SIGNATURES:
        f = found[name]
        f.restype, f.argtypes = res, args
        setattr(_hb, name[3:], f)
    return True


#: Whether runs are shaped through ctypes (fast path) or uharfbuzz.shape (same HarfBuzz, slower).
NATIVE = _bind()

_DIRECTIONS = {"ltr": 4, "rtl": 5}  # HB_DIRECTION_LTR, HB_DIRECTION_RTL
_READONLY = 1  # HB_MEMORY_MODE_READONLY
_GLYPHS = 2  # HB_BUFFER_CONTENT_TYPE_GLYPHS


class ShapingFailed(RuntimeError):
    """HarfBuzz's limits stopped shaping and its buffer holds no glyphs to read."""


class Shaped(NamedTuple):
    """One shaped run as HarfBuzz's buffer holds it (see :func:`shape_run`)."""

    infos: np.ndarray  # uint32 (n, 5): glyph id, mask, cluster, -, -
    positions: np.ndarray  # int32 (n, 5): x_advance, y_advance, x_offset, y_offset, -
    limited: bool  # HarfBuzz's operation/nesting/length limit ended a lookup: the buffer as it left it


_NOTHING = "HarfBuzz stopped (operation or memory limit) and its buffer holds no glyphs"


class _Variation(ctypes.Structure):
    _fields_ = [("tag", ctypes.c_uint32), ("value", ctypes.c_float)]


class _Feature(ctypes.Structure):
    _fields_ = [("tag", ctypes.c_uint32), ("value", ctypes.c_uint32), ("start", _U), ("end", _U)]


class _HbFont:
    """An hb_font_t for one glyphmask Font (keeps the font bytes alive while HarfBuzz reads them)."""

    def __init__(self, font):
        self._data = font.sfnt_data
        self._blob = _hb.blob_create(self._data, len(self._data), _READONLY, None, None)
        self._face = _hb.face_create(self._blob, font.identity[1])
        self.ptr = _hb.font_create(self._face)
        upem = int(font.units_per_em)
        _hb.font_set_scale(self.ptr, upem, upem)
        if font.axes:
            items = list(font.variations.items())
            arr = (_Variation * len(items))(*[_Variation(_tag(t), v) for t, v in items])
            _hb.font_set_variations(self.ptr, ctypes.cast(arr, _P), len(items))
        weakref.finalize(self, _destroy_font, self.ptr, self._face, self._blob)


def _destroy_font(font, face, blob) -> None:
    _hb.font_destroy(font)
    _hb.face_destroy(face)
    _hb.blob_destroy(blob)


def _tag(s: str) -> int:
    b = s.encode("ascii")
    return _hb.tag_from_string(b, len(b))


_hb_fonts = FontTable(_HbFont)


class _Buffer:
    """An hb_buffer_t, cleared and reused for every run of one thread."""

    def __init__(self):
        self.ptr = _hb.buffer_create()
        self.n = _U(0)
        self.nref = ctypes.byref(self.n)
        weakref.finalize(self, _hb.buffer_destroy, self.ptr)


_tls = threading.local()


def _thread_buffer() -> _Buffer:
    b = getattr(_tls, "buffer", None)
    if b is None:
        b = _tls.buffer = _Buffer()
    return b


# Scripts, languages and feature lists come from callers (the service's clients): bounded caches.
@functools.lru_cache(maxsize=256)
def _script(script: str) -> int:
    return _hb.script_from_string(script.encode("ascii"), 4)


@functools.lru_cache(maxsize=256)
def _language(language: str):
    return _hb.language_from_string(language.encode("ascii"), -1)


@functools.lru_cache(maxsize=256)
def _feature_array(feats: tuple):
    """(tag, value) pairs -> an hb_feature_t array applying each to the whole run (as uharfbuzz does)."""
    return (_Feature * max(1, len(feats)))(*[_Feature(_tag(t), v, 0, 0xFFFFFFFF) for t, v in feats])


def _copy(addr: int, n: int, dtype) -> np.ndarray:
    """n rows of 5 32-bit words at ``addr``, copied out of HarfBuzz's buffer (read-only)."""
    if not n:
        return np.zeros((0, 5), dtype)
    return np.frombuffer(ctypes.string_at(addr, n * 20), dtype).reshape(n, 5)


def shape_run(
    font,
    utf32: bytes,
    n_chars: int,
    start: int,
    end: int,
    direction: str,
    script: str | None,
    language: str | None,
    feats: tuple,
) -> Shaped:
    """Shape characters [start, end) of a text (``utf32``, its UTF-32-LE code units, is the context).

    Returns (infos, positions, limited): uint32 (n, 5) rows (codepoint = glyph id, mask, cluster, -, -)
    and int32 (n, 5) rows (x_advance, y_advance, x_offset, y_offset, -) in HarfBuzz's (visual) order,
    font units; ``limited`` where HarfBuzz's limits ended a runaway lookup (the rows are what its buffer
    holds, as hb-shape prints them). Raises ShapingFailed where that buffer holds no glyphs.
    """
    if not NATIVE:
        return shape_run_uharfbuzz(font, utf32, n_chars, start, end, direction, script, language, feats)
    b = _thread_buffer()
    buf = b.ptr
    _hb.buffer_clear_contents(buf)
    _hb.buffer_add_utf32(buf, utf32, n_chars, start, end - start)
    _hb.buffer_guess_segment_properties(buf)
    _hb.buffer_set_direction(buf, _DIRECTIONS[direction])
    if script is not None:
        _hb.buffer_set_script(buf, _script(script))
    if language is not None:
        _hb.buffer_set_language(buf, _language(language))
    fa = _feature_array(feats) if feats else None  # held here: the LRU may drop it meanwhile
    _hb.shape(_hb_fonts(font).ptr, buf, None if fa is None else ctypes.cast(fa, _P), len(feats))
    limited = not _hb.buffer_allocation_successful(buf)
    if limited and _hb.buffer_get_content_type(buf) != _GLYPHS:
        raise ShapingFailed(_NOTHING)  # stopped before the characters became glyphs
    ia = _hb.buffer_get_glyph_infos(buf, b.nref)
    pa = _hb.buffer_get_glyph_positions(buf, b.nref)
    n = b.n.value
    if n and (not ia or not pa):
        raise ShapingFailed(_NOTHING)
    return Shaped(_copy(ia, n, np.uint32), _copy(pa, n, np.int32), limited)


def shape_run_uharfbuzz(
    font,
    utf32: bytes,
    n_chars: int,
    start: int,
    end: int,
    direction: str,
    script: str | None,
    language: str | None,
    feats: tuple,
) -> Shaped:
    """:func:`shape_run` through uharfbuzz's Python API (the fallback, and the tests' reference)."""
    buf = uharfbuzz.Buffer()
    buf.add_codepoints(np.frombuffer(utf32, "<u4", n_chars).tolist(), start, end - start)
    buf.guess_segment_properties()
    buf.direction = direction
    if script is not None:
        buf.script = script
    if language is not None:
        buf.language = language
    try:
        uharfbuzz.shape(font.hb_font, buf, dict(feats))
        limited = False
    except MemoryError:  # uharfbuzz's report of the buffer's flag: the buffer still holds HarfBuzz's result
        limited = True
    gi, gp = buf.glyph_infos, buf.glyph_positions
    if limited and int(buf.content_type) != _GLYPHS or gp is None or len(gp) != len(gi):
        raise ShapingFailed(_NOTHING)
    infos = np.array([(i.codepoint, i.flags, i.cluster, 0, 0) for i in gi], np.uint32).reshape(-1, 5)
    pos = np.array([(p.x_advance, p.y_advance, p.x_offset, p.y_offset, 0) for p in gp], np.int32).reshape(-1, 5)
    return Shaped(infos, pos, limited)
