"""Fonts: loading, validation, metrics, variations and glyph outlines in font units.

A :class:`Font` wraps one face of a TrueType (glyf), OpenType CFF or CFF2 file,
a TTC collection member, or a WOFF/WOFF2 file, optionally at a point of its
variation design space. Outlines come from fontTools' glyph set through the pen
protocol into :class:`glyphmask.path.Path`, parsed once per glyph and kept in
font units (y up, untransformed). Pixel placement is the caller's job:
font point (u, v) lands at (px + u*s, py - v*s), s = size / units_per_em.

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
from functools import lru_cache
from pathlib import Path as FsPath
from typing import Mapping, NamedTuple

from fontTools.pens.boundsPen import BoundsPen
from fontTools.ttLib import TTFont, TTLibError

from .path import Path, PathPen

__all__ = [
    "FontError", "Font", "Axis", "NamedInstance", "FontInfo",
    "default_font", "font_dir", "list_fonts", "resolve_font", "FONT_SUFFIXES",
]

#: File suffixes considered fonts by :func:`list_fonts` and :func:`resolve_font`.
FONT_SUFFIXES = (".ttf", ".otf", ".ttc", ".otc", ".woff", ".woff2")
#: The bundled default font (file name in :func:`font_dir`).
DEFAULT_FONT_FILE = "DejaVuSans.ttf"

# Tables decoded at construction, so corrupt or truncated data fails here with a
# FontError instead of later, deep inside fontTools, in the middle of a render.
_REQUIRED = ("head", "maxp", "hhea", "hmtx", "cmap")
_OPTIONAL = ("OS/2", "name", "post", "fvar", "avar", "HVAR", "loca", "glyf", "gvar", "STAT")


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


class FontInfo(NamedTuple):
    """A bundled font as :func:`list_fonts` reports it."""
    name: str          # file stem, as accepted by resolve_font
    family: str
    style: str
    path: str
    num_glyphs: int
    axes: tuple        # tuple of Axis; empty for static fonts


def _norm_name(s: str) -> str:
    """Case, space, hyphen and underscore insensitive form used for name matching."""
    return "".join(ch for ch in s.casefold() if ch not in " -_")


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
            raise FontError(f"{label}: truncated font: table {name!r} needs bytes up to {toff + tlen}, "
                            f"file has {len(data)}")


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
            self.path: str | None = None
            label = "<bytes>"
        elif isinstance(source, (str, os.PathLike)):
            p = os.fspath(source)
            if not isinstance(p, str):
                p = os.fsdecode(p)
            if not os.path.isfile(p):
                raise FileNotFoundError(errno.ENOENT, "font file not found", p)
            with open(p, "rb") as fh:
                data = fh.read()
            self.path = os.path.abspath(p)
            label = p
        else:
            raise ValueError(f"font source: got {type(source).__name__}, expected a path (str or os.PathLike) or bytes")
        if isinstance(index, bool) or not isinstance(index, int) or index < 0:
            raise ValueError(f"index: got {index!r}, expected an integer >= 0 (face number in a collection)")
        self._label = label
        self._lock = threading.RLock()
        self._paths: dict[int, Path] = {}
        self._bounds: dict[int, tuple | None] = {}
        self._advances: dict[int, float] = {}
        self._hb = None
        self._identity = (hashlib.blake2b(data, digest_size=12).hexdigest(), index)
        self._tt, self._sfnt = self._load(data, index, label)
        try:
            self._read_metadata()
        except Exception as e:
            raise FontError(f"{label}: corrupt font metadata ({type(e).__name__}: {e})"[:400]) from None
        self._set_location(variations)

    # -- loading and validation -------------------------------------------

    @staticmethod
    def _load(data: bytes, index: int, label: str):
        """Parse and validate; return (TTFont, plain sfnt bytes for HarfBuzz)."""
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
            _check_sfnt_directory(data, struct.unpack_from(">L", data, 12 + 4 * index)[0], label)
        elif sig in (b"\x00\x01\x00\x00", b"OTTO", b"true"):
            if index != 0:
                raise ValueError(f"index: got {index}, expected 0 (not a font collection)")
            _check_sfnt_directory(data, 0, label)
        elif sig in (b"wOFF", b"wOF2"):
            if index != 0:
                raise ValueError(f"index: got {index}, expected 0 (not a font collection)")
            if sig == b"wOF2":
                try:
                    import brotli  # noqa: F401  (fontTools needs it for WOFF2)
                except ImportError:
                    raise FontError(f"{label}: WOFF2 needs the 'brotli' package (pip install brotli)") from None
        else:
            raise FontError(f"{label}: not a font file (unknown signature {sig!r})")
        try:
            tt = TTFont(io.BytesIO(data), fontNumber=index if sig == b"ttcf" else -1, lazy=True)
            for tag in _REQUIRED:
                if tag not in tt:
                    raise FontError(f"{label}: not a usable font: required table {tag!r} is missing")
                tt[tag]
            for tag in _OPTIONAL:
                if tag in tt:
                    tt[tag]
            if not any(t in tt for t in ("glyf", "CFF ", "CFF2")):
                raise FontError(f"{label}: font has no outlines (no glyf, CFF or CFF2 table)")
            if "glyf" in tt and "loca" not in tt:
                raise FontError(f"{label}: not a usable font: glyf table without loca")
            if tt["head"].unitsPerEm <= 0 or not (16 <= tt["head"].unitsPerEm <= 16384):
                raise FontError(f"{label}: unitsPerEm {tt['head'].unitsPerEm} outside 16..16384")
            # CFF: decompile the charstring index now (glyph bodies stay lazy).
            for tag in ("CFF ", "CFF2"):
                if tag in tt:
                    tt[tag].cff.topDictIndex[0].CharStrings
            tt.getGlyphOrder()
            tt.getBestCmap()
            if sig in (b"wOFF", b"wOF2"):
                # HarfBuzz reads sfnt only: re-serialise the decompressed tables.
                buf = io.BytesIO()
                raw = TTFont(io.BytesIO(data), lazy=True)
                raw.flavor = None
                raw.save(buf, reorderTables=False)
                sfnt = buf.getvalue()
            else:
                sfnt = data
        except FontError:
            raise
        except (MemoryError, RecursionError):
            raise FontError(f"{label}: corrupt font (parsing exhausted memory or recursion)") from None
        except Exception as e:  # fontTools raises many types on bad data: make it one clear error
            raise FontError(f"{label}: corrupt or unsupported font ({type(e).__name__}: {e})"[:400]) from None
        return tt, sfnt

    def _read_metadata(self) -> None:
        tt = self._tt
        self.units_per_em = int(tt["head"].unitsPerEm)
        self.num_glyphs = len(tt.getGlyphOrder())
        self._glyph_order = tt.getGlyphOrder()
        self._name_to_gid = {n: i for i, n in enumerate(self._glyph_order)}
        cmap = tt.getBestCmap() or {}
        self._cmap = {cp: self._name_to_gid.get(name, 0) for cp, name in cmap.items()}
        hhea, os2 = tt["hhea"], tt.get("OS/2")
        # USE_TYPO_METRICS (fsSelection bit 7) says the typo values are the real ones;
        # otherwise hhea, as HarfBuzz, FreeType and browsers on macOS/Linux use.
        if os2 is not None and (os2.fsSelection & (1 << 7)):
            asc, desc, gap = os2.sTypoAscender, os2.sTypoDescender, os2.sTypoLineGap
        elif hhea.ascent or hhea.descent:
            asc, desc, gap = hhea.ascent, hhea.descent, hhea.lineGap
        elif os2 is not None:
            asc, desc, gap = os2.sTypoAscender, os2.sTypoDescender, os2.sTypoLineGap
        else:
            asc, desc, gap = self.units_per_em * 0.8, -self.units_per_em * 0.2, 0
        self.ascender = float(asc)
        self.descender = float(-abs(desc))   # negative: below the baseline
        self.line_gap = float(max(gap, 0))
        name = tt.get("name")
        fam = name.getBestFamilyName() if name is not None else None
        sub = name.getBestSubFamilyName() if name is not None else None
        self.family = fam or (FsPath(self.path).stem if self.path else "Unknown")
        self._default_style = sub or "Regular"
        axes, instances = [], []
        if "fvar" in tt:
            fvar = tt["fvar"]
            for a in fvar.axes:
                an = name.getDebugName(a.axisNameID) if name is not None else None
                axes.append(Axis(a.axisTag, float(a.minValue), float(a.defaultValue), float(a.maxValue), an or a.axisTag))
            for inst in fvar.instances:
                iname = name.getDebugName(inst.subfamilyNameID) if name is not None else None
                ps = name.getDebugName(inst.postscriptNameID) if (name is not None and inst.postscriptNameID != 0xFFFF) else None
                instances.append(NamedInstance(iname or f"instance {len(instances)}",
                                               {k: float(v) for k, v in inst.coordinates.items()}, ps))
        self.axes: tuple[Axis, ...] = tuple(axes)
        self.named_instances: tuple[NamedInstance, ...] = tuple(instances)

    def _set_location(self, variations) -> None:
        axes = {a.tag: a for a in self.axes}
        if variations is None or (isinstance(variations, Mapping) and not variations):
            user = {}
        elif isinstance(variations, str):
            want = _norm_name(variations)
            match = [i for i in self.named_instances
                     if _norm_name(i.name) == want or (i.postscript_name and _norm_name(i.postscript_name) == want)]
            if not match:
                if not self.axes and want == _norm_name(self._default_style):
                    user = {}
                else:
                    names = ", ".join(repr(i.name) for i in self.named_instances) or "none (not a variable font)"
                    raise ValueError(f"variations: named instance {variations!r} not in {self.family}; "
                                     f"available: {names}")
            else:
                user = dict(match[0].coordinates)
        elif isinstance(variations, Mapping):
            if not self.axes:
                raise ValueError(f"variations: got {dict(variations)!r}, but {self.family} is not a variable font (no axes)")
            user = {}
            for tag, value in variations.items():
                if tag not in axes:
                    have = ", ".join(f"{a.tag} {a.min:g}..{a.max:g}" for a in self.axes)
                    raise ValueError(f"variations: unknown axis {tag!r} in {self.family}; axes: {have}")
                a = axes[tag]
                if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                    raise ValueError(f"variations[{tag!r}]: got {value!r}, expected a number in {a.min:g}..{a.max:g} ({a.name})")
                if not (a.min <= value <= a.max):
                    raise ValueError(f"variations[{tag!r}]: got {value!r}, outside the axis range "
                                     f"{a.min:g}..{a.max:g} ({a.name}, default {a.default:g})")
                user[tag] = float(value)
        else:
            raise ValueError(f"variations: got {type(variations).__name__}, expected None, a dict of axis values "
                             f"or a named instance name")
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
        loc = dict(self.location)
        # Glyph set at the location; fontTools applies gvar/CFF2 blends and HVAR.
        try:
            self._glyphset = self._tt.getGlyphSet(location=loc or None, normalized=True)
        except Exception as e:
            raise FontError(f"{self._label}: corrupt outline tables ({type(e).__name__}: {e})"[:400]) from None
        self._hmtx = self._tt["hmtx"].metrics
        self._use_hmtx = not loc
        self.style = self._default_style
        if loc:
            self.style = next((i.name for i in self.named_instances if all(
                abs(self.variations[t] - v) < 1e-6 for t, v in i.coordinates.items() if t in self.variations)),
                self._default_style)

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
        return hash(self.key)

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
        return self._glyph_order[self._check_gid(gid)]

    def _check_gid(self, gid) -> int:
        if isinstance(gid, bool) or not hasattr(gid, "__index__"):
            raise ValueError(f"gid: got {gid!r}, expected an integer glyph id 0..{self.num_glyphs - 1}")
        g = int(gid)
        if not 0 <= g < self.num_glyphs:
            raise ValueError(f"gid: got {g}, expected 0..{self.num_glyphs - 1} ({self.family})")
        return g

    def glyph_path(self, gid: int) -> Path:
        """The outline of glyph ``gid`` in font units (y up, pen at the origin), parsed once.

        Components are decomposed; the returned Path is shared: do not modify its arrays.
        """
        p = self._paths.get(gid)
        if p is not None:
            return p
        g = self._check_gid(gid)
        with self._lock:  # fontTools glyph sets keep drawing state: one drawer at a time
            p = self._paths.get(g)
            if p is None:
                name = self._glyph_order[g]
                pen = PathPen(self._glyphset)
                try:
                    self._glyphset[name].draw(pen)
                    p = pen.path
                except Exception as e:
                    raise FontError(f"{self._label}: glyph {g} ({name!r}) is corrupt "
                                    f"({type(e).__name__}: {e})"[:400]) from None
                p.verbs.setflags(write=False)
                p.points.setflags(write=False)
                self._paths[g] = p
        return p

    def glyph_bounds(self, gid: int) -> tuple | None:
        """Tight (xmin, ymin, xmax, ymax) of the outline in font units, or None for an empty glyph."""
        if gid in self._bounds:
            return self._bounds[gid]
        path = self.glyph_path(gid)
        b = None
        if len(path.points):
            pen = BoundsPen(None)
            _replay(path, pen)
            b = tuple(float(v) for v in pen.bounds) if pen.bounds else None
        self._bounds[int(gid)] = b
        return b

    def advance(self, gid: int) -> float:
        """Horizontal advance of glyph ``gid`` in font units, at this font's location."""
        a = self._advances.get(gid)
        if a is not None:
            return a
        g = self._check_gid(gid)
        name = self._glyph_order[g]
        if self._use_hmtx:
            a = float(self._hmtx[name][0])
        else:
            with self._lock:
                try:
                    # HarfBuzz rounds varied advances to whole units; match it.
                    a = float(math.floor(self._glyphset[name].width + 0.5))
                except Exception as e:
                    raise FontError(f"{self._label}: metrics of glyph {g} ({name!r}) are corrupt "
                                    f"({type(e).__name__}: {e})"[:400]) from None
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


def _replay(path: Path, pen) -> None:
    """Draw a Path into a fontTools pen (used for exact bounds)."""
    pts = path.points.tolist()
    i = 0
    open_ = False
    for v in path.verbs.tolist():
        if v == 0:
            if open_:
                pen.closePath()
            pen.moveTo(pts[i]); i += 1; open_ = True
        elif v == 1:
            pen.lineTo(pts[i]); i += 1
        elif v == 2:
            pen.qCurveTo(pts[i], pts[i + 1]); i += 2
        elif v == 3:
            pen.curveTo(pts[i], pts[i + 1], pts[i + 2]); i += 3
        else:
            pen.closePath(); open_ = False
    if open_:
        pen.closePath()


# -- bundled fonts -------------------------------------------------------------

def font_dir() -> FsPath:
    """Folder of the bundled fonts.

    ``GLYPHMASK_FONTS`` (environment) wins; else ``glyphmask/fonts`` inside the
    installed package (a wheel maps the repository's fonts/ there); else the
    repository's ``fonts/`` beside the package (source checkout, editable install).

    >>> (font_dir() / "DejaVuSans.ttf").is_file()
    True
    """
    return _font_dir_for(os.environ.get("GLYPHMASK_FONTS") or "")


@lru_cache(maxsize=8)
def _font_dir_for(env: str) -> FsPath:
    # Cached: default_font() is on every layout call's path, and stat calls are slow.
    if env:
        return FsPath(env)
    here = FsPath(__file__).resolve().parent
    for cand in (here / "fonts", here.parent / "fonts"):
        if cand.is_dir():
            return cand
    try:  # an editable install may map glyphmask.fonts elsewhere
        from importlib.resources import files
        res = files("glyphmask.fonts")
        if res.is_dir():
            return FsPath(str(res))
    except Exception:
        pass
    return here.parent / "fonts"


@lru_cache(maxsize=1)
def _default_font_cached(directory: str) -> Font:
    return Font(os.path.join(directory, DEFAULT_FONT_FILE))


def default_font() -> Font:
    """The bundled DejaVu Sans (loaded once per font directory).

    >>> default_font() is default_font()
    True
    """
    return _default_font_cached(str(font_dir()))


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
    looks_like_path = (isinstance(name_or_path, os.PathLike) or os.sep in s or "/" in s
                       or s.lower().endswith(FONT_SUFFIXES))
    if looks_like_path and not os.path.isfile(s) and os.path.basename(s) == s:
        bundled = font_dir() / s          # a bare file name: try the bundled fonts too
        if bundled.is_file():
            s = str(bundled)
    if looks_like_path or os.path.isfile(s):
        if not os.path.isfile(s):
            raise FileNotFoundError(errno.ENOENT, "font file not found", s)
        p = os.path.abspath(s)
        return _open_cached(p, os.stat(p).st_mtime)
    want = _norm_name(s)
    files = _font_files(font_dir())
    for p in files:
        if _norm_name(p.stem) == want:
            return _open_cached(str(p), p.stat().st_mtime)
    infos = list_fonts()
    fam = [i for i in infos if _norm_name(i.family) == want]
    if fam:
        # Prefer the regular face when several files share a family.
        fam.sort(key=lambda i: _norm_name(i.style) not in ("regular", "book"))
        return _open_cached(fam[0].path, os.stat(fam[0].path).st_mtime)
    names = ", ".join(i.name for i in infos) or f"none found in {font_dir()}"
    raise ValueError(f"font: {s!r} is neither a font file nor a bundled font; bundled: {names}")
