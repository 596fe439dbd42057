"""HarfBuzz shaping with array output: the library uharfbuzz ships, called through ctypes.

uharfbuzz hands glyph infos and positions back as one Python object per
glyph; turning those into arrays cost more than the shaping itself. Here a
run is shaped by the same HarfBuzz (uharfbuzz's own shared library, so the
results are those of ``uharfbuzz.shape``) into a per-thread reused buffer, and
its infos and positions are copied out as one (n, 5) uint32 / int32 block
each. A failed shape (HarfBuzz gives up on a hostile GSUB/GPOS/morx table at
its operation or buffer limit) is reported, never read.

Fonts get their own hb_font_t, built from the same bytes, face index, scale
(units per em) and variation values as :attr:`glyphmask.font.Font.hb_font`.
"""

from __future__ import annotations

import ctypes
import threading
import weakref

import numpy as np
import uharfbuzz

from .fonttables import FontTable

__all__ = ["shape_run", "ShapingFailed"]

_lib = ctypes.CDLL(uharfbuzz._harfbuzz.__file__)
_P = ctypes.c_void_p
_U = ctypes.c_uint
for _name, _res, _args in (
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
        ("hb_buffer_get_glyph_infos", _P, (_P, ctypes.POINTER(_U))),
        ("hb_buffer_get_glyph_positions", _P, (_P, ctypes.POINTER(_U))),
        ("hb_shape", None, (_P, _P, _P, _U)),
        ("hb_script_from_string", ctypes.c_uint32, (ctypes.c_char_p, ctypes.c_int)),
        ("hb_language_from_string", _P, (ctypes.c_char_p, ctypes.c_int)),
        ("hb_tag_from_string", ctypes.c_uint32, (ctypes.c_char_p, ctypes.c_int))):
    _f = getattr(_lib, _name)
    _f.restype, _f.argtypes = _res, _args
    globals()["_" + _name[3:]] = _f

_DIRECTIONS = {"ltr": 4, "rtl": 5}   # HB_DIRECTION_LTR, HB_DIRECTION_RTL
_READONLY = 1                        # HB_MEMORY_MODE_READONLY


class ShapingFailed(RuntimeError):
    """HarfBuzz could not finish (hb_buffer_allocation_successful is false after hb_shape)."""


class _Variation(ctypes.Structure):
    _fields_ = [("tag", ctypes.c_uint32), ("value", ctypes.c_float)]


class _Feature(ctypes.Structure):
    _fields_ = [("tag", ctypes.c_uint32), ("value", ctypes.c_uint32), ("start", _U), ("end", _U)]


class _HbFont:
    """An hb_font_t for one glyphmask Font (keeps the font bytes alive while HarfBuzz reads them)."""

    def __init__(self, font):
        self._data = font.sfnt_data
        self._blob = _blob_create(self._data, len(self._data), _READONLY, None, None)
        self._face = _face_create(self._blob, font.identity[1])
        self.ptr = _font_create(self._face)
        upem = int(font.units_per_em)
        _font_set_scale(self.ptr, upem, upem)
        if font.axes:
            items = list(font.variations.items())
            arr = (_Variation * len(items))(*[_Variation(_tag(t), v) for t, v in items])
            _font_set_variations(self.ptr, ctypes.cast(arr, _P), len(items))
        weakref.finalize(self, _destroy_font, self.ptr, self._face, self._blob)


def _destroy_font(font, face, blob) -> None:
    _font_destroy(font)
    _face_destroy(face)
    _blob_destroy(blob)


def _tag(s: str) -> int:
    b = s.encode("ascii")
    return _tag_from_string(b, len(b))


_hb_fonts = FontTable(_HbFont)


class _Buffer:
    """An hb_buffer_t, cleared and reused for every run of one thread."""

    def __init__(self):
        self.ptr = _buffer_create()
        self.n = _U(0)
        self.nref = ctypes.byref(self.n)
        weakref.finalize(self, _buffer_destroy, self.ptr)


_tls = threading.local()


def _thread_buffer() -> _Buffer:
    b = getattr(_tls, "buffer", None)
    if b is None:
        b = _tls.buffer = _Buffer()
    return b

_scripts: dict = {}
_languages: dict = {}
_features: dict = {}


def _feature_array(feats: tuple):
    """(tag, value) pairs -> a cached hb_feature_t array applying each to the whole run (as uharfbuzz does)."""
    a = _features.get(feats)
    if a is None:
        a = (_Feature * max(1, len(feats)))(*[_Feature(_tag(t), v, 0, 0xFFFFFFFF) for t, v in feats])
        _features[feats] = a
    return a


def _copy(addr: int, n: int, dtype) -> np.ndarray:
    """n rows of 5 32-bit words at ``addr``, copied out of HarfBuzz's buffer (read-only)."""
    if not n:
        return np.zeros((0, 5), dtype)
    return np.frombuffer(ctypes.string_at(addr, n * 20), dtype).reshape(n, 5)


def shape_run(font, utf32: bytes, n_chars: int, start: int, end: int, direction: str, script: str | None,
              language: str | None, feats: tuple) -> tuple[np.ndarray, np.ndarray]:
    """Shape characters [start, end) of a text (``utf32``, its UTF-32-LE code units, is the context).

    Returns (infos, positions): uint32 (n, 5) rows (codepoint = glyph id, mask, cluster, -, -) and
    int32 (n, 5) rows (x_advance, y_advance, x_offset, y_offset, -) in HarfBuzz's (visual) order,
    font units. Raises ShapingFailed where HarfBuzz gave up.
    """
    b = _thread_buffer()
    buf = b.ptr
    _buffer_clear_contents(buf)
    _buffer_add_utf32(buf, utf32, n_chars, start, end - start)
    _buffer_guess_segment_properties(buf)
    _buffer_set_direction(buf, _DIRECTIONS[direction])
    if script is not None:
        s = _scripts.get(script)
        if s is None:
            s = _scripts[script] = _script_from_string(script.encode("ascii"), 4)
        _buffer_set_script(buf, s)
    if language is not None:
        lang = _languages.get(language)
        if lang is None:
            lang = _languages[language] = _language_from_string(language.encode("ascii"), -1)
        _buffer_set_language(buf, lang)
    _shape(_hb_fonts(font).ptr, buf, ctypes.cast(_feature_array(feats), _P) if feats else None, len(feats))
    if not _buffer_allocation_successful(buf):
        raise ShapingFailed("HarfBuzz stopped (operation or memory limit)")
    infos = _copy(_buffer_get_glyph_infos(buf, b.nref), b.n.value, np.uint32)
    pos = _copy(_buffer_get_glyph_positions(buf, b.nref), b.n.value, np.int32)
    return infos, pos
