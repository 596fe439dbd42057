"""Fonts: loading, validation, metrics, variations and glyph outlines in font units.

A :class:`Font` wraps one face of a TrueType (glyf), OpenType CFF or CFF2 file,
a TTC collection member, or a WOFF/WOFF2 file, optionally at a point of its
variation design space. Opening reads the table directory and the few small
tables every use needs (head, maxp, hhea, OS/2); everything else (cmap, glyph
names, name strings, outlines) is read on first use, and a corrupt table
raises FontError there. Outlines are read by glyphmask.outline straight from
the table bytes into packed arrays, many glyphs per kernel call, once per glyph,
and kept in font units (y up, untransformed); the sfnt version decides which
outlines a font has ('OTTO': CFF/CFF2, else glyf), as FreeType and HarfBuzz
do. Pixel placement is the caller's job: font point (u, v) lands at
(px + u*s, py - v*s), s = size / units_per_em.

>>> f = default_font()
>>> f.family, f.units_per_em
('DejaVu Sans', 2048)
>>> gid = f.glyph_id("A")
>>> f.advance(gid), f.glyph_path(gid).bounds()[2] > 0
(1401.0, True)
"""

from __future__ import annotations

import errno
import hashlib
import io
import math
import os
import struct
import threading
import weakref
from collections.abc import Mapping
from functools import lru_cache
from pathlib import Path as FsPath
from typing import Any, NamedTuple

import numpy as np
from fontTools.ttLib import TTFont

from . import config
from . import outline as _outline
from .lru import LRUCache
from .path import Path

__all__ = [
    "BUNDLED",
    "FONT_SUFFIXES",
    "Axis",
    "Font",
    "FontError",
    "FontIndex",
    "FontInfo",
    "FontMetrics",
    "GlyphPoints",
    "NamedInstance",
    "VerticalMetrics",
    "bundled_fallback",
    "default_font",
    "emoji_font",
    "font_dir",
    "list_fonts",
    "norm_name",
    "resolve_font",
]

#: File suffixes considered fonts by :func:`list_fonts` and :func:`resolve_font`.
FONT_SUFFIXES = (".ttf", ".otf", ".ttc", ".otc", ".woff", ".woff2")
#: The bundled default font (file name in :func:`font_dir`).
DEFAULT_FONT_FILE = "DejaVuSans.ttf"

# Tables a usable font must have (checked in the table directory when it is opened).
_REQUIRED = ("head", "maxp", "hhea", "hmtx", "cmap")

# Font files read recently, by (size, mtime, inode, device): reopening one neither reads nor hashes it
# again (Font.identity is a hash of the bytes), bounded by bytes like every cache.
_FILES = LRUCache("font files", max_bytes=config.FONT_FILE_CACHE_BYTES, sizeof=lambda v: len(v[0]) + 128)


def _read_font_file(path: str) -> tuple[bytes, str]:
    """(bytes, content hash) of a font file."""
    try:
        st = os.stat(path)
        key = (st.st_size, st.st_mtime_ns, st.st_ino, st.st_dev)
        hit = _FILES.get(key)
        if hit is not None:
            return hit
        with open(path, "rb") as fh:
            data = fh.read()
    except (FileNotFoundError, IsADirectoryError, NotADirectoryError):
        raise FileNotFoundError(errno.ENOENT, "font file not found", path) from None
    v = (data, hashlib.blake2b(data, digest_size=12).hexdigest())
    if len(data) == st.st_size:
        _FILES.put(key, v)
    return v


# Outline readers hold only parsed, immutable table arrays: fonts of the same bytes share one.
_READERS: weakref.WeakValueDictionary = weakref.WeakValueDictionary()


_UNSET = object()


class FontError(ValueError):
    """Bytes that are not a usable font: unknown format, truncated or corrupt tables."""


class Axis(NamedTuple):
    """One variation axis: design-space range and its name (from the name table)."""

    tag: str
    min: float
    default: float
    max: float
    name: str


class NamedInstance(NamedTuple):
    """A named instance of a variable font: subfamily name and design coordinates."""

    name: str
    coordinates: dict
    postscript_name: str | None


class VerticalMetrics(NamedTuple):
    """One source's line metrics, font units, y up: the descender is negative below the baseline."""

    ascender: float
    descender: float
    line_gap: float


class FontMetrics(NamedTuple):
    """A font's line metrics from each source (:attr:`Font.metrics`), font units, values as stored.

    ``hhea``: the hhea ascender, descender, lineGap. ``typo``: OS/2 sTypoAscender, sTypoDescender,
    sTypoLineGap (None without an OS/2 table). ``win``: OS/2 usWinAscent and usWinDescent as
    (ascent, -descent, 0.0), so that it reads like the others (OS/2 stores the descent positive and has no
    win line gap; None without OS/2). ``use_typo_metrics``: OS/2 fsSelection bit 7. ``source``: which one
    glyphmask's line spacing uses: "typo" when USE_TYPO_METRICS is set, else "hhea", else (hhea ascender
    and descender both 0) "typo", else "default" (0.8 / -0.2 em). ``used``: the values taken from it, as
    :attr:`Font.ascender`, :attr:`Font.descender` (made negative) and :attr:`Font.line_gap` (at least 0);
    ``line_spacing`` = ascender - descender + line gap of ``used``, baseline to baseline at line_height 1.
    The values are the default instance's at every variation location (MVAR is not applied).
    """

    units_per_em: int
    hhea: VerticalMetrics
    typo: VerticalMetrics | None
    win: VerticalMetrics | None
    use_typo_metrics: bool
    source: str
    used: VerticalMetrics
    line_spacing: float


class GlyphPoints(NamedTuple):
    """A TrueType glyph's points in the font's own order (:meth:`Font.glyph_points`), font units, y up."""

    coordinates: np.ndarray  # (N, 2) float64
    flags: np.ndarray  # (N,) uint8: 0x01 on-curve, 0x40 overlap, 0x80 cubic (fontTools' keepFlags)
    end_points: np.ndarray  # (C,) int64: the index of each contour's last point


class FontInfo(NamedTuple):
    """A bundled font as :func:`list_fonts` reports it."""

    name: str  # file stem, as accepted by resolve_font
    family: str
    style: str
    path: str
    num_glyphs: int
    axes: tuple  # tuple of Axis; empty for static fonts


def norm_name(s: str) -> str:
    """The one form font names are matched in: case, spaces, hyphens and underscores ignored.

    >>> norm_name("Noto Sans-Arabic_Regular")
    'notosansarabicregular'
    """
    return "".join(ch for ch in s.casefold() if ch not in " -_")


_norm_name = norm_name


class FontIndex:
    """The one font look-up by name: faces (objects with ``name``, the file stem, ``family`` and
    ``style``, as FontInfo) by normalised file stem, then by family preferring the regular style.

    Used by :func:`resolve_font` (the bundled fonts) and the service (the fonts it serves).

    >>> idx = FontIndex(list_fonts())
    >>> idx.find("dejavu-sans").name, idx.find("NotoSansArabic-Regular").family, idx.find("nope")
    ('DejaVuSans', 'Noto Sans Arabic', None)
    """

    def __init__(self, faces):
        self.faces = list(faces)
        self.by_stem: dict = {}
        self.by_family: dict = {}
        for f in self.faces:
            self.by_stem.setdefault(norm_name(f.name), f)
        for f in sorted(self.faces, key=lambda f: norm_name(f.style) not in ("regular", "book")):
            self.by_family.setdefault(norm_name(f.family), f)

    def find(self, name: str):
        """The face ``name`` names (a stem beats a family), or None."""
        key = norm_name(name)
        return self.by_stem.get(key) or self.by_family.get(key)


def _check_sfnt_directory(data: bytes, offset: int, label: str) -> None:
    """Reject truncated sfnt data: every table record must lie inside the bytes.

    fontTools reads tables lazily and silently returns short reads, so a file cut
    in half would otherwise load and fail (or draw garbage) much later.
    """
    if len(data) < offset + 12:
        raise FontError(f"{label}: truncated font (table directory cut off at {len(data)} bytes)")
    num_tables = struct.unpack_from(">H", data, offset + 4)[0]
    end_dir = offset + 12 + 16 * num_tables
    if num_tables == 0 or len(data) < end_dir:
        raise FontError(f"{label}: truncated or empty table directory ({num_tables} tables, {len(data)} bytes)")
    for k in range(num_tables):
        tag, _, toff, tlen = struct.unpack_from(">4sLLL", data, offset + 12 + 16 * k)
        if toff + tlen > len(data):
            name = tag.decode("latin-1", "replace")
            raise FontError(
                f"{label}: truncated font: table {name!r} needs bytes up to {toff + tlen}, file has {len(data)}"
            )


def _fvar_header(b: bytes, label: str):
    axes_off, _, n_axes, axis_size, n_inst, inst_size = struct.unpack_from(">HHHHHH", b, 4)
    if axis_size < 20 or inst_size < 4 + 4 * n_axes or axes_off + n_axes * axis_size + n_inst * inst_size > len(b):
        raise FontError(
            f"{label}: corrupt fvar table ({n_axes} axes of {axis_size} bytes, {n_inst} instances "
            f"of {inst_size} bytes at {axes_off}, table of {len(b)} bytes)"
        )
    return axes_off, n_axes, axis_size, n_inst, inst_size


def _fvar_axes(b: bytes, label: str):
    """(tag, min, default, max, nameID) per fvar axis (16.16 values as fontTools converts them)."""
    off, n, size, _, _ = _fvar_header(b, label)
    for k in range(n):
        tag, lo, default, hi, _, name_id = struct.unpack_from(">4slllHH", b, off + k * size)
        yield tag.decode("latin-1"), lo / 65536, default / 65536, hi / 65536, name_id


def _fvar_instances(b: bytes, label: str):
    """(subfamilyNameID, coordinates, postScriptNameID or 0xFFFF) per named instance."""
    off, n, size, m, isize = _fvar_header(b, label)
    base = off + n * size
    for k in range(m):
        p = base + k * isize
        sub_id = struct.unpack_from(">H", b, p)[0]
        coords = [v / 65536 for v in struct.unpack_from(f">{n}l", b, p + 4)]
        ps_id = struct.unpack_from(">H", b, p + 4 + 4 * n)[0] if isize >= 6 + 4 * n else 0xFFFF
        yield sub_id, coords, ps_id


class _DebugNames:
    """fontTools' name.getDebugName(nameID) from the raw name table, decoding only the records asked for."""

    def __init__(self, data: bytes, where):
        self._recs = []
        if where is None:
            return
        off, n = where
        b = data[off : off + n]
        if len(b) < 6:
            return
        count, strings = struct.unpack_from(">HH", b, 2)
        count = min(count, (len(b) - 6) // 12)
        self._b, self._strings = b, strings
        self._recs = [struct.unpack_from(">HHHHHH", b, 6 + 12 * k) for k in range(count)]

    def get(self, name_id: int) -> str | None:
        from fontTools.ttLib.tables._n_a_m_e import NameRecord

        some = None
        for plat, enc, lang, nid, length, off in self._recs:
            if nid != name_id:
                continue
            rec = NameRecord()
            rec.platformID, rec.platEncID, rec.langID, rec.nameID = plat, enc, lang, nid
            rec.string = self._b[self._strings + off : self._strings + off + length]
            try:
                text = rec.toUnicode()
            except UnicodeDecodeError:
                continue
            some = text
            if (plat, lang) in ((1, 0), (3, 0x409)):
                return text
        return some


class Font:
    """One font face, at one variation location, with cached outlines and advances.

    ``source`` is a path (str or os.PathLike) or the file's bytes. ``index``
    picks a face in a TTC/OTC collection. ``variations`` is None (the default
    location), a mapping of axis tag to design value (``{"wght": 700}``; other
    axes stay at their defaults), or a named instance's name (``"Bold"``,
    ``"Semi Bold"``; matched ignoring case, spaces and hyphens; the instance's
    PostScript name is accepted too).

    Fonts compare equal (and hash) by :attr:`key` = (identity, location), so two
    loads of the same file at the same location are interchangeable in caches.
    Glyph outlines and advances are cached per Font; all methods are thread-safe.

    >>> import os
    >>> inter = Font(os.path.join(font_dir(), "InterVariable.ttf"), variations={"wght": 700})
    >>> [a.tag for a in inter.axes], inter.location
    (['wght'], (('wght', 0.60003662109375),))
    >>> inter.style
    'Bold'
    >>> Font(b"not a font at all")
    Traceback (most recent call last):
    ...
    glyphmask.font.FontError: <bytes>: not a font file (unknown signature b'not ')
    """

    def __init__(self, source, *, index: int = 0, variations=None):
        if isinstance(source, (bytes, bytearray, memoryview)):
            data = bytes(source)
            digest = hashlib.blake2b(data, digest_size=12).hexdigest()
            self.path: str | None = None
            label = "<bytes>"
        elif isinstance(source, (str, os.PathLike)):
            p = os.fspath(source)
            if not isinstance(p, str):
                p = os.fsdecode(p)
            data, digest = _read_font_file(p)
            self.path = os.path.abspath(p)
            label = p
        else:
            raise ValueError(f"font source: got {type(source).__name__}, expected a path (str or os.PathLike) or bytes")
        if isinstance(index, bool) or not isinstance(index, int) or index < 0:
            raise ValueError(f"index: got {index!r}, expected an integer >= 0 (face number in a collection)")
        self._label = label
        self._lock = threading.RLock()
        self._paths: dict[int, Path] = {}
        self._outlines: dict[int, tuple] = {}  # gid -> (verbs, points, bounds) views into packed batches
        self._advances: dict[int, float] = {}
        self._lazy: dict[str, object] = {}
        self._hb: Any = None  # the uharfbuzz Font (uharfbuzz loads lazily), set by _set_location
        self._identity = (digest, index)
        self._index = index
        self._sfnt, self._dir_offset = self._load(data, index, label)
        try:
            self._read_metadata()
        except FontError:
            raise
        except Exception as e:
            raise FontError(f"{label}: corrupt font metadata ({type(e).__name__}: {e})"[:400]) from None
        self._set_location(variations)

    # -- loading and validation -------------------------------------------

    @staticmethod
    def _load(data: bytes, index: int, label: str):
        """Check the container and table directory; return (plain sfnt bytes, directory offset)."""
        sig = data[:4]
        if len(data) < 12:
            raise FontError(f"{label}: not a font, or truncated: only {len(data)} bytes")
        if sig in (b"ttcf",):
            if len(data) < 16:
                raise FontError(f"{label}: truncated font collection header")
            n = struct.unpack_from(">L", data, 8)[0]
            if index >= n:
                raise ValueError(f"index: got {index}, expected 0..{n - 1} (faces in this collection)")
            if len(data) < 12 + 4 * n:
                raise FontError(f"{label}: truncated font collection header")
            off = struct.unpack_from(">L", data, 12 + 4 * index)[0]
            _check_sfnt_directory(data, off, label)
            return data, off
        if sig in (b"\x00\x01\x00\x00", b"OTTO", b"true"):
            if index != 0:
                raise ValueError(f"index: got {index}, expected 0 (not a font collection)")
            _check_sfnt_directory(data, 0, label)
            return data, 0
        if sig in (b"wOFF", b"wOF2"):
            if index != 0:
                raise ValueError(f"index: got {index}, expected 0 (not a font collection)")
            if sig == b"wOF2":
                try:
                    import brotli  # noqa: F401  (fontTools needs it for WOFF2)
                except ImportError:
                    raise FontError(f"{label}: WOFF2 needs the 'brotli' package (pip install brotli)") from None
            try:
                # HarfBuzz and the outline reader read sfnt only: re-serialise the decompressed tables.
                buf = io.BytesIO()
                raw = TTFont(io.BytesIO(data), lazy=True)
                raw.flavor = None
                raw.save(buf, reorderTables=False)
            except (MemoryError, RecursionError):
                raise FontError(f"{label}: corrupt font (parsing exhausted memory or recursion)") from None
            except Exception as e:
                raise FontError(f"{label}: corrupt or unsupported font ({type(e).__name__}: {e})"[:400]) from None
            sfnt = buf.getvalue()
            _check_sfnt_directory(sfnt, 0, label)
            return sfnt, 0
        raise FontError(f"{label}: not a font file (unknown signature {sig!r})")

    def _table(self, tag: str, size: int) -> bytes:
        """Raw bytes of a table that must hold at least ``size`` bytes."""
        off, n = self._tables[tag]
        if n < size:
            raise FontError(f"{self._label}: table {tag!r} too short ({n} bytes, expected at least {size})")
        return self._sfnt[off : off + n]

    def _read_metadata(self) -> None:
        label = self._label
        self._tables = _outline.sfnt_tables(self._sfnt, self._dir_offset)
        for tag in _REQUIRED:
            if tag not in self._tables:
                raise FontError(f"{label}: not a usable font: required table {tag!r} is missing")
        version = self._sfnt[self._dir_offset : self._dir_offset + 4]
        have = [t for t in ("glyf", "CFF ", "CFF2") if t in self._tables]
        if not have and not ("CBDT" in self._tables or "sbix" in self._tables):
            raise FontError(f"{label}: font has no outlines (no glyf, CFF or CFF2 table)")
        # The sfnt version decides the outline format ('OTTO' = CFF/CFF2), as FreeType and HarfBuzz do.
        cff = [t for t in ("CFF ", "CFF2") if t in self._tables]
        if not have:  # a bitmap-only colour font (CBDT Noto Color Emoji): every outline is empty
            self._outline_tag = None
        elif version == b"OTTO":
            self._outline_tag = cff[0] if cff else "glyf"
        else:
            self._outline_tag = "glyf" if "glyf" in self._tables else cff[0]
        if self._outline_tag == "glyf" and "loca" not in self._tables:
            raise FontError(f"{label}: not a usable font: glyf table without loca")
        upem = struct.unpack_from(">H", self._table("head", 54), 18)[0]
        if not (16 <= upem <= 16384):
            raise FontError(f"{label}: unitsPerEm {upem} outside 16..16384")
        self.units_per_em = int(upem)
        self.num_glyphs = int(struct.unpack_from(">H", self._table("maxp", 6), 4)[0])
        if self.num_glyphs == 0:
            raise FontError(f"{label}: maxp numGlyphs is 0")
        hhea = self._table("hhea", 36)
        h = VerticalMetrics(*(float(v) for v in struct.unpack_from(">hhh", hhea, 4)))
        typo = win = None
        use_typo = False
        if "OS/2" in self._tables:
            b = self._table("OS/2", 78)
            use_typo = bool(struct.unpack_from(">H", b, 62)[0] & (1 << 7))
            typo = VerticalMetrics(*(float(v) for v in struct.unpack_from(">hhh", b, 68)))
            w_asc, w_desc = struct.unpack_from(">HH", b, 74)
            win = VerticalMetrics(float(w_asc), -float(w_desc), 0.0)
        # USE_TYPO_METRICS (fsSelection bit 7) says the typo values are the real ones;
        # otherwise hhea, as HarfBuzz, FreeType and browsers on macOS/Linux use.
        if typo is not None and use_typo:
            source, (asc, desc, gap) = "typo", typo
        elif h.ascender or h.descender:
            source, (asc, desc, gap) = "hhea", h
        elif typo is not None:
            source, (asc, desc, gap) = "typo", typo
        else:
            source, (asc, desc, gap) = "default", (self.units_per_em * 0.8, -self.units_per_em * 0.2, 0.0)
        self.ascender = float(asc)
        self.descender = float(-abs(desc))  # negative: below the baseline
        self.line_gap = float(max(gap, 0))
        used = VerticalMetrics(self.ascender, self.descender, self.line_gap)
        self.metrics = FontMetrics(
            self.units_per_em, h, typo, win, use_typo, source, used, self.ascender - self.descender + self.line_gap
        )
        axes: list[Axis] = []
        instances: list[NamedInstance] = []
        if "fvar" in self._tables:
            names = _DebugNames(self._sfnt, self._tables.get("name"))
            for tag, lo, default, hi, name_id in _fvar_axes(self._table("fvar", 16), label):
                axes.append(Axis(tag, lo, default, hi, names.get(name_id) or tag))
            for sub_id, coords, ps_id in _fvar_instances(self._table("fvar", 16), label):
                ps = names.get(ps_id) if ps_id != 0xFFFF else None
                instances.append(
                    NamedInstance(
                        names.get(sub_id) or f"instance {len(instances)}", {a.tag: v for a, v in zip(axes, coords)}, ps
                    )
                )
        self.axes: tuple[Axis, ...] = tuple(axes)
        self.named_instances: tuple[NamedInstance, ...] = tuple(instances)

    # -- lazily read parts (each read once; a corrupt table raises FontError on first use) --------

    def _once(self, key: str, make):
        v = self._lazy.get(key, _UNSET)
        if v is _UNSET:
            with self._lock:
                v = self._lazy.get(key, _UNSET)
                if v is _UNSET:
                    try:
                        v = make()
                    except FontError:
                        raise
                    except (MemoryError, RecursionError):
                        raise FontError(
                            f"{self._label}: corrupt font ({key}: parsing exhausted memory or recursion)"
                        ) from None
                    except Exception as e:  # fontTools raises many types on bad data: make it one clear error
                        raise FontError(
                            f"{self._label}: corrupt or unsupported font ({key}: {type(e).__name__}: {e})"[:400]
                        ) from None
                    self._lazy[key] = v
        return v

    @property
    def _tt(self) -> TTFont:
        """fontTools' lazy view of the face (metadata, fallbacks and tests)."""
        return self._once(
            "sfnt",
            lambda: TTFont(
                io.BytesIO(self._sfnt), lazy=True, fontNumber=self._index if self._sfnt[:4] == b"ttcf" else -1
            ),
        )

    def _decoded(self, tag: str):
        return self._once(f"table {tag!r}", lambda: self._tt[tag])

    @property
    def family(self) -> str:
        """Family name (name table: typographic family, else family), or the file stem."""
        return self._names[0]

    @property
    def _default_style(self) -> str:
        return self._names[1]

    @property
    def _names(self) -> tuple[str, str]:
        def make():
            name = self._decoded("name") if "name" in self._tables else None
            fam = name.getBestFamilyName() if name is not None else None
            sub = name.getBestSubFamilyName() if name is not None else None
            return (fam or (FsPath(self.path).stem if self.path else "Unknown"), sub or "Regular")

        return self._once("names", make)

    @property
    def style(self) -> str:
        """Subfamily name; at a variation location the named instance there, if any."""
        loc = self.location
        if not loc:
            return self._default_style
        return next(
            (
                i.name
                for i in self.named_instances
                if all(abs(self.variations[t] - v) < 1e-6 for t, v in i.coordinates.items() if t in self.variations)
            ),
            self._default_style,
        )

    @property
    def _glyph_order(self) -> list[str]:
        def make():
            order = self._tt.getGlyphOrder()
            if len(order) != self.num_glyphs:
                raise FontError(f"{self._label}: glyph order has {len(order)} names, maxp says {self.num_glyphs}")
            return order

        return self._once("glyph order", make)

    @property
    def _cmap(self) -> dict[int, int]:
        def make():
            cmap = self._tt.getBestCmap() or {}
            to_gid = {n: i for i, n in enumerate(self._glyph_order)}
            return {cp: to_gid.get(name, 0) for cp, name in cmap.items()}

        return self._once("cmap", make)

    @property
    def _glyphset(self):
        """fontTools' glyph set at this location (the reference the outline reader matches)."""

        def make():
            return self._tt.getGlyphSet(
                location=dict(self.location) or None, normalized=True, preferCFF=self._outline_tag != "glyf"
            )

        return self._once("glyph set", make)

    @property
    def _reader(self):
        def make():
            key = (self._identity, self._outline_tag, self.location)
            r = _READERS.get(key)
            if r is None:
                r = make_reader()
                _READERS[key] = r
            return r

        def make_reader():
            if self._outline_tag is None:
                return _outline.NoOutlines()
            if self._outline_tag == "glyf":
                try:
                    return _outline.GlyfReader(
                        self._sfnt, self._tables, self.num_glyphs, tuple(a.tag for a in self.axes)
                    )
                except _outline.OutlineError as e:
                    raise FontError(f"{self._label}: {e}") from None
            try:
                return _outline.CffReader(
                    self._sfnt,
                    self._tables,
                    self._outline_tag,
                    self.num_glyphs,
                    tuple(a.tag for a in self.axes),
                    self._coords,
                )
            except _outline.OutlineError as e:
                raise FontError(f"{self._label}: {e}") from None

        return self._once("outline reader", make)

    def _set_location(self, variations) -> None:
        axes = {a.tag: a for a in self.axes}
        user: dict[str, float]
        if variations is None or (isinstance(variations, Mapping) and not variations):
            user = {}
        elif isinstance(variations, str):
            want = _norm_name(variations)
            match = [
                i
                for i in self.named_instances
                if _norm_name(i.name) == want or (i.postscript_name and _norm_name(i.postscript_name) == want)
            ]
            if not match:
                if not self.axes and want == _norm_name(self._default_style):
                    user = {}
                else:
                    names = ", ".join(repr(i.name) for i in self.named_instances) or "none (not a variable font)"
                    raise ValueError(
                        f"variations: named instance {variations!r} not in {self.family}; available: {names}"
                    )
            else:
                user = dict(match[0].coordinates)
        elif isinstance(variations, Mapping):
            if not self.axes:
                raise ValueError(
                    f"variations: got {dict(variations)!r}, but {self.family} is not a variable font (no axes)"
                )
            user = {}
            for tag, value in variations.items():
                if isinstance(tag, str) and 1 <= len(tag) < 4:
                    tag = tag.ljust(4)  # "M1" is the axis "M1  " (OpenType, CSS font-variation-settings)
                if tag not in axes:
                    have = ", ".join(f"{a.tag} {a.min:g}..{a.max:g}" for a in self.axes)
                    raise ValueError(f"variations: unknown axis {tag!r} in {self.family}; axes: {have}")
                a = axes[tag]
                if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                    raise ValueError(
                        f"variations[{tag!r}]: got {value!r}, expected a number in {a.min:g}..{a.max:g} ({a.name})"
                    )
                if not (a.min <= value <= a.max):
                    raise ValueError(
                        f"variations[{tag!r}]: got {value!r}, outside the axis range "
                        f"{a.min:g}..{a.max:g} ({a.name}, default {a.default:g})"
                    )
                user[tag] = float(value)
        else:
            raise ValueError(
                f"variations: got {type(variations).__name__}, expected None, a dict of axis values "
                f"or a named instance name"
            )
        self.variations: dict[str, float] = {a.tag: user.get(a.tag, a.default) for a in self.axes}
        import uharfbuzz as hb

        try:
            face = hb.Face(hb.Blob(self._sfnt), self._identity[1])
            f = hb.Font(face)
        except Exception as e:
            raise FontError(f"{self._label}: HarfBuzz cannot load this font ({type(e).__name__}: {e})") from None
        f.scale = (self.units_per_em, self.units_per_em)
        if self.axes:
            f.set_variations(self.variations)
            # HarfBuzz normalises (avar included) in fixed point; take its F2Dot14
            # coordinates as the one location both outlines and shaping use.
            self._norm = dict(zip((a.tag for a in self.axes), f.get_var_coords_normalized()))
        else:
            self._norm = {}
        self._hb = f
        self.location: tuple = tuple(sorted((t, v) for t, v in self._norm.items() if v != 0.0))
        self._coords = np.array([self._norm[a.tag] for a in self.axes], np.float64)

    # -- identity ----------------------------------------------------------

    @property
    def identity(self) -> tuple:
        """(hash of the file bytes, face index): unique per font data, stable across loads."""
        return self._identity

    @property
    def key(self) -> tuple:
        """(identity, location): what glyph outlines depend on; used in cache keys."""
        return (self._identity, self.location)

    def __eq__(self, other) -> bool:
        return isinstance(other, Font) and self.key == other.key

    def __hash__(self) -> int:
        h = self.__dict__.get("_key_hash")  # the key is fixed at open; Fonts are hashed in every cache key
        if h is None:
            h = self.__dict__["_key_hash"] = hash(self.key)
        return h

    def __repr__(self) -> str:
        loc = "".join(f" {t}={v:g}" for t, v in self.variations.items())
        return f"<Font {self.family} {self.style}{loc} ({self.num_glyphs} glyphs)>"

    @property
    def line_spacing(self) -> float:
        """ascender - descender + line_gap, font units."""
        return self.ascender - self.descender + self.line_gap

    @property
    def sfnt_data(self) -> bytes:
        """The font as plain sfnt bytes (WOFF/WOFF2 decompressed), as HarfBuzz reads it."""
        return self._sfnt

    @property
    def hb_font(self):
        """A uharfbuzz Font at this location, scale = units_per_em (shaping in font units)."""
        return self._hb

    # -- glyphs -------------------------------------------------------------

    @property
    def cmap(self) -> Mapping[int, int]:
        """Code point -> glyph id (read-only view)."""
        return _ReadOnly(self._cmap)

    def glyph_id(self, char) -> int:
        """Glyph id for a character (str of length 1) or code point (int); 0 (.notdef) if unmapped."""
        cp = ord(char) if isinstance(char, str) and len(char) == 1 else char
        if isinstance(cp, bool) or not isinstance(cp, int):
            raise ValueError(f"char: got {char!r}, expected one character or an integer code point")
        return self._cmap.get(cp, 0)

    def glyph_name(self, gid: int) -> str:
        """The glyph's name in fontTools' glyph order (see :meth:`glyph_name_source` for where it comes from)."""
        return self._glyph_order[self._check_gid(gid)]

    def glyph_name_source(self, gid: int) -> str:
        """Where :meth:`glyph_name` comes from: "post" (the font's post table, format 1 or 2), "cff" (the
        font's CFF charset) or "generated" (made up by fontTools: from the cmap and the Adobe Glyph List
        (``uni0041``, ``A``), as ``glyph00012``, or a duplicate name renamed ``a.1``; so for post format 3,
        CID-keyed CFF and CFF2 fonts without post names). fontTools takes the names from ``CFF `` when the
        font has that table, else from post, as glyphmask does for every name it shows.
        """
        return self._name_sources[self._check_gid(gid)]

    @property
    def _name_sources(self) -> tuple[str, ...]:
        def make():
            order = self._glyph_order  # first: fontTools decides where names come from while building it
            n = self.num_glyphs
            if "CFF " in self._tables:
                top = self._decoded("CFF ").cff.topDictIndex[0]
                return ("generated" if hasattr(top, "ROS") else "cff",) * n  # CID fonts: "cid00012"
            post = self._decoded("post") if "post" in self._tables else None
            fmt = getattr(post, "formatType", None)
            if fmt == 2.0 or (fmt == 1.0 and n <= 258):  # format 1 beyond 258 glyphs: fontTools uses the cmap
                renamed = getattr(post, "mapping", {})  # fontTools' name -> the post name it replaced
                return tuple("generated" if name in renamed else "post" for name in order)
            return ("generated",) * n

        return self._once("glyph name sources", make)

    def glyph_points(self, gid: int) -> GlyphPoints:
        """A TrueType glyph's points as the glyf table has them: coordinates, on/off-curve flags and contour
        end points in the font's own point order, components decomposed depth first (each transformed, then
        moved by its offset), gvar deltas (with IUP) applied at this font's location; what fontTools'
        ``glyph.getCoordinates(glyf)`` returns. The drawn outline (:meth:`glyph_path`) is the same points,
        moved by lsb - xMin at the top level as fontTools' glyph set and FreeType do (0 in most fonts).

        A CFF or CFF2 font has no TrueType points: ValueError (its curves are in :meth:`glyph_path`).
        """
        g = self._check_gid(gid)
        if self._outline_tag != "glyf":
            raise ValueError(
                f"gid: got {g}, but {self.family} has {(self._outline_tag or 'no').strip()} outlines, which have "
                "no TrueType points and flags; glyph_path(gid) gives their curves"
            )
        try:
            xy, flags, ends = self._reader.points(g, self._coords)
        except _outline.OutlineError as e:
            raise FontError(f"{self._label}: {e}"[:400]) from None
        return GlyphPoints(xy, flags, ends)

    def _check_gid(self, gid) -> int:
        if isinstance(gid, bool) or not hasattr(gid, "__index__"):
            raise ValueError(f"gid: got {gid!r}, expected an integer glyph id 0..{self.num_glyphs - 1}")
        g = int(gid)
        if not 0 <= g < self.num_glyphs:
            raise ValueError(f"gid: got {g}, expected 0..{self.num_glyphs - 1} ({self.family})")
        return g

    def _check_gids(self, gids) -> np.ndarray:
        try:
            a = np.asarray(gids)
            ok = a.ndim == 1 and (a.dtype.kind in "iu" or a.size == 0)
        except (TypeError, ValueError):
            ok = False
        if ok and (a.size == 0 or (int(a.min()) >= 0 and int(a.max()) < self.num_glyphs)):
            return a.astype(np.int64, copy=False)
        for g in gids if not isinstance(gids, (str, bytes)) else [gids]:
            self._check_gid(g)  # raises for the first bad one
        raise ValueError(f"gids: got {gids!r:.80}, expected a sequence of integer glyph ids")

    def _read_outlines(self, gids) -> _outline.Packed | None:
        """Read the outlines of ``gids`` not read yet, in one reader call, into the per-glyph store.

        Returns the reader's packed result when it is exactly ``gids`` (all new and distinct), else None.
        """
        store = self._outlines
        todo = [g for g in dict.fromkeys(gids) if g not in store]
        if not todo:
            return None
        with self._lock:
            todo = [g for g in todo if g not in store]
            if not todo:
                return None
            try:
                pk = self._reader.read(np.array(todo, np.int64), self._coords, self._name_or_gid, self._pen_reader)
            except _outline.OutlineError as e:
                # Read the others so one bad glyph does not make its batch unreadable, then raise for it.
                if len(todo) > 1:
                    for g in todo:
                        try:
                            self._read_outlines([g])
                        except FontError:
                            pass
                raise FontError(f"{self._label}: {e}"[:400]) from None
            vo, po, bounds = pk.verb_off.tolist(), pk.point_off.tolist(), pk.bounds.tolist()
            verbs, points = pk.verbs, pk.points
            for i, g in enumerate(todo):
                b = bounds[i]
                store[g] = (verbs[vo[i] : vo[i + 1]], points[po[i] : po[i + 1]], None if b[0] != b[0] else tuple(b))
        return pk if len(todo) == len(gids) else None

    def _pen_reader(self) -> _outline.PenReader:
        """fontTools' drawing, for the rare outline features the kernels leave to it (CFF seac)."""
        return _outline.PenReader(lambda: self._glyphset, lambda: self._glyph_order, self._lock)

    def _name_or_gid(self, gid: int) -> str:
        try:
            return self._glyph_order[gid]
        except FontError:
            return f"glyph{gid}"

    def glyph_outlines(self, gids) -> _outline.Packed:
        """Outlines of many glyphs packed for the rasterizer (see glyphmask.outline.Packed), font units, y up.

        Glyphs not read yet are read in one kernel call; a corrupt or oversized glyph raises FontError.

        >>> f = default_font()
        >>> pk = f.glyph_outlines([f.glyph_id("A"), f.glyph_id(" ")])
        >>> pk.verb_off.tolist(), pk.bounds[1].tolist()
        ([0, 13, 13], [nan, nan, nan, nan])
        """
        gl = self._check_gids(gids).tolist()
        pk = self._read_outlines(gl)
        if pk is not None:
            return pk
        store = self._outlines
        ent = [store[g] for g in gl]
        n = len(ent)
        verb_off = np.zeros(n + 1, np.int64)
        point_off = np.zeros(n + 1, np.int64)
        np.cumsum([e[0].size for e in ent], out=verb_off[1:])
        np.cumsum([e[1].shape[0] for e in ent], out=point_off[1:])
        verbs = np.concatenate([e[0] for e in ent]) if n else np.zeros(0, np.uint8)
        points = np.concatenate([e[1] for e in ent]) if n else np.zeros((0, 2))
        bounds = np.array([e[2] or (np.nan,) * 4 for e in ent], np.float64).reshape(n, 4)
        return _outline.Packed(verbs, verb_off, points, point_off, bounds)

    def glyph_path(self, gid: int) -> Path:
        """The outline of glyph ``gid`` in font units (y up, pen at the origin), read once.

        Components are decomposed; the returned Path is shared: do not modify its arrays.
        """
        p = self._paths.get(gid)
        if p is not None:
            return p
        g = self._check_gid(gid)
        self._read_outlines([g])
        verbs, points, _ = self._outlines[g]
        p = Path(verbs, points)
        self._paths[g] = p
        return p

    def glyph_bounds(self, gid: int) -> tuple | None:
        """Tight (xmin, ymin, xmax, ymax) of the outline in font units, or None for an empty glyph."""
        e = self._outlines.get(gid)
        if e is None:
            g = self._check_gid(gid)
            self._read_outlines([g])
            e = self._outlines[g]
        return e[2]

    def advance(self, gid: int) -> float:
        """Horizontal advance of glyph ``gid`` in font units, at this font's location (HarfBuzz's, rounded)."""
        a = self._advances.get(gid)
        if a is not None:
            return a
        g = self._check_gid(gid)
        a = float(self._hb.get_glyph_h_advance(g))
        self._advances[g] = a
        return a


class _ReadOnly(Mapping):
    __slots__ = ("_d",)

    def __init__(self, d):
        self._d = d

    def __getitem__(self, k):
        return self._d[k]

    def __iter__(self):
        return iter(self._d)

    def __len__(self):
        return len(self._d)


# -- bundled fonts -------------------------------------------------------------


def font_dir() -> FsPath:
    """Folder of the bundled fonts.

    ``GLYPHMASK_FONTS`` (environment) wins; else ``glyphmask/fonts`` inside the
    package (the same folder in a checkout, an editable install and a wheel).

    >>> (font_dir() / "DejaVuSans.ttf").is_file()
    True
    """
    return _font_dir_for(os.environ.get("GLYPHMASK_FONTS") or "")


@lru_cache(maxsize=8)
def _font_dir_for(env: str) -> FsPath:
    # Cached: default_font() is on every layout call's path, and stat calls are slow.
    if env:
        return FsPath(env)
    return FsPath(__file__).resolve().parent / "fonts"


@lru_cache(maxsize=1)
def _default_font_cached(directory: str) -> Font:
    return Font(os.path.join(directory, DEFAULT_FONT_FILE))


def default_font() -> Font:
    """The bundled DejaVu Sans (loaded once per font directory).

    >>> default_font() is default_font()
    True
    """
    return _default_font_cached(str(font_dir()))


#: The bundled colour emoji font (Noto Color Emoji, COLR v1): the documented emoji fallback.
EMOJI_FONT = "NotoColorEmoji.woff2"


def emoji_font() -> Font:
    """The bundled Noto Color Emoji (COLR v1), for ``fallback=[emoji_font()]``; loaded once per font directory.

    >>> emoji_font().family, emoji_font() is emoji_font()
    ('Noto Color Emoji', True)
    """
    p = font_dir() / EMOJI_FONT
    return _open_cached(str(p), p.stat().st_mtime)  # the object resolve_font and bundled_fallback hand out


class _Bundled:
    """The default ``fallback``: the bundled fonts (see bundled_fallback)."""

    def __repr__(self) -> str:
        return "BUNDLED"


#: ``fallback=BUNDLED`` (the default of every text call): the bundled fonts, as the service falls back.
BUNDLED = _Bundled()


def bundled_fallback() -> tuple:
    """The default fallback chain: the bundled colour emoji font first (as the service orders its own:
    emoji presentation goes to it, UTS #51), then the other bundled fonts by file name. Fonts that fail
    to open are left out; loaded once per font directory (the emoji font's file is decompressed then).

    >>> [f.family for f in bundled_fallback()][:3]
    ['Noto Color Emoji', 'Cantarell', 'DejaVu Sans']
    """
    return _bundled_chain(str(font_dir()))


@lru_cache(maxsize=4)
def _bundled_chain(directory: str) -> tuple:
    files = sorted(_font_files(FsPath(directory)), key=lambda p: (p.name != EMOJI_FONT, p.name))
    out = []
    for p in files:
        try:
            out.append(_open_cached(str(p), p.stat().st_mtime))
        except (FontError, ValueError, OSError):
            continue
    return tuple(out)


def _font_files(directory: FsPath) -> list[FsPath]:
    if not directory.is_dir():
        return []
    return sorted(p for p in directory.iterdir() if p.suffix.lower() in FONT_SUFFIXES and p.is_file())


@lru_cache(maxsize=64)
def _info(path: str, mtime: float) -> FontInfo:
    f = Font(path)
    return FontInfo(FsPath(path).stem, f.family, f._default_style, path, f.num_glyphs, f.axes)


def list_fonts() -> list[FontInfo]:
    """The fonts in :func:`font_dir`, sorted by file name (unreadable files are skipped).

    >>> sorted(i.name for i in list_fonts())[0]
    'Cantarell-Regular'
    """
    out = []
    for p in _font_files(font_dir()):
        try:
            out.append(_info(str(p), p.stat().st_mtime))
        except (FontError, ValueError, OSError):
            continue
    return out


@lru_cache(maxsize=4)
def _bundled_index(infos: tuple) -> FontIndex:
    return FontIndex(infos)


@lru_cache(maxsize=64)
def _open_cached(path: str, mtime: float) -> Font:
    return Font(path)


def resolve_font(name_or_path) -> Font:
    """A Font from a Font, a path, a bundled file stem or a bundled family name.

    Names match case-insensitively, ignoring spaces, hyphens and underscores
    ("dejavu sans", "DejaVuSans", "Noto Sans Arabic"); a stem beats a family.
    A string with a path separator or a font suffix is taken as a path (a bare
    file name not found in the working directory is looked up in font_dir()). Fonts
    opened here are cached per path, so repeated look-ups share parsed glyphs.

    >>> resolve_font("dejavu sans").family
    'DejaVu Sans'
    """
    if isinstance(name_or_path, Font):
        return name_or_path
    if name_or_path is None:
        return default_font()
    if isinstance(name_or_path, (bytes, bytearray, memoryview)):
        return Font(name_or_path)
    if not isinstance(name_or_path, (str, os.PathLike)):
        raise ValueError(f"font: got {type(name_or_path).__name__}, expected a Font, a path or a bundled font name")
    s = os.fspath(name_or_path)
    looks_like_path = (
        isinstance(name_or_path, os.PathLike) or os.sep in s or "/" in s or s.lower().endswith(FONT_SUFFIXES)
    )
    if looks_like_path and not os.path.isfile(s) and os.path.basename(s) == s:
        bundled = font_dir() / s  # a bare file name: try the bundled fonts too
        if bundled.is_file():
            s = str(bundled)
    if looks_like_path or os.path.isfile(s):
        if not os.path.isfile(s):
            raise FileNotFoundError(errno.ENOENT, "font file not found", s)
        p = os.path.abspath(s)
        return _open_cached(p, os.stat(p).st_mtime)
    want = norm_name(s)
    for fp in _font_files(font_dir()):  # a stem is found among file names before any font is opened
        if norm_name(fp.stem) == want:
            return _open_cached(str(fp), fp.stat().st_mtime)
    infos = list_fonts()
    face = _bundled_index(tuple(infos)).find(s)
    if face is not None:
        return _open_cached(face.path, os.stat(face.path).st_mtime)
    names = ", ".join(i.name for i in infos) or f"none found in {font_dir()}"
    raise ValueError(f"font: {s!r} is neither a font file nor a bundled font; bundled: {names}")
