"""The Font: one face of a font file at one variation location; metrics, cmap, glyph names and outlines.

See the package docstring (glyphmask.font) for what opening reads and what is read on first use.
"""

from __future__ import annotations

import hashlib
import io
import math
import os
import struct
import threading
import weakref
from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import Path as FsPath
from typing import TYPE_CHECKING, Any, NamedTuple, TypeVar, cast

import numpy as np

from .. import outline as _outline
from ..path import Path
from .names import DebugNames, norm_name
from .sfnt import REQUIRED, FontError, load_sfnt, read_font_file
from .variations import Axis, NamedInstance, fvar_axes, fvar_instances

if TYPE_CHECKING:
    from fontTools.ttLib import TTFont

__all__ = ["Font", "FontMetrics", "FontSource", "GlyphPoints", "VerticalMetrics"]

#: What a Font opens: a path or the file's bytes.
FontSource = str | os.PathLike[Any] | bytes | bytearray | memoryview
_T = TypeVar("_T")

# Outline readers hold only parsed, immutable table arrays: fonts of the same bytes share one.
_READERS: weakref.WeakValueDictionary = weakref.WeakValueDictionary()


_UNSET = object()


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
    >>> from glyphmask.font import font_dir
    >>> inter = Font(os.path.join(font_dir(), "InterVariable.ttf"), variations={"wght": 700})
    >>> [a.tag for a in inter.axes], inter.location
    (['wght'], (('wght', 0.60003662109375),))
    >>> inter.style
    'Bold'
    >>> Font(b"not a font at all")
    Traceback (most recent call last):
    ...
    glyphmask.font.sfnt.FontError: <bytes>: not a font file (unknown signature b'not ')
    """

    def __init__(
        self, source: FontSource, *, index: int = 0, variations: Mapping[str, float] | str | None = None
    ) -> None:
        if isinstance(source, (bytes, bytearray, memoryview)):
            data = bytes(source)
            digest = hashlib.blake2b(data, digest_size=12).hexdigest()
            self.path: str | None = None
            label = "<bytes>"
        elif isinstance(source, (str, os.PathLike)):
            p = os.fspath(source)
            if not isinstance(p, str):
                p = os.fsdecode(p)
            data, digest = read_font_file(p)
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
        self._sfnt, self._dir_offset = load_sfnt(data, index, label, digest if self.path else None)
        try:
            self._read_metadata()
        except FontError:
            raise
        except Exception as e:
            raise FontError(f"{label}: corrupt font metadata ({type(e).__name__}: {e})"[:400]) from None
        self._set_location(variations)

    # -- loading and validation -------------------------------------------

    def _table(self, tag: str, size: int) -> bytes:
        """Raw bytes of a table that must hold at least ``size`` bytes."""
        off, n = self._tables[tag]
        if n < size:
            raise FontError(f"{self._label}: table {tag!r} too short ({n} bytes, expected at least {size})")
        return self._sfnt[off : off + n]

    def _read_metadata(self) -> None:
        label = self._label
        self._tables = _outline.sfnt_tables(self._sfnt, self._dir_offset)
        for tag in REQUIRED:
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
            names = DebugNames(self._sfnt, self._tables.get("name"))
            for tag, lo, default, hi, name_id in fvar_axes(self._table("fvar", 16), label):
                axes.append(Axis(tag, lo, default, hi, names.get(name_id) or tag))
            for sub_id, coords, ps_id in fvar_instances(self._table("fvar", 16), label):
                ps = names.get(ps_id) if ps_id != 0xFFFF else None
                instances.append(
                    NamedInstance(
                        names.get(sub_id) or f"instance {len(instances)}", {a.tag: v for a, v in zip(axes, coords)}, ps
                    )
                )
        self.axes: tuple[Axis, ...] = tuple(axes)
        self.named_instances: tuple[NamedInstance, ...] = tuple(instances)

    # -- lazily read parts (each read once; a corrupt table raises FontError on first use) --------

    def _once(self, key: str, make: Callable[[], _T]) -> _T:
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
        return cast(_T, v)

    @property
    def _tt(self) -> TTFont:
        """fontTools' lazy view of the face (metadata, fallbacks and tests)."""
        from fontTools.ttLib import TTFont  # imported when first needed: a new process's text calls seldom do

        return self._once(
            "sfnt",
            lambda: TTFont(
                io.BytesIO(self._sfnt), lazy=True, fontNumber=self._index if self._sfnt[:4] == b"ttcf" else -1
            ),
        )

    def _decoded(self, tag: str) -> Any:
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
        def make() -> tuple[str, str]:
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
        def make() -> list[str]:
            order = self._tt.getGlyphOrder()
            if len(order) != self.num_glyphs:
                raise FontError(f"{self._label}: glyph order has {len(order)} names, maxp says {self.num_glyphs}")
            return order

        return self._once("glyph order", make)

    @property
    def _cmap(self) -> dict[int, int]:
        def make() -> dict[int, int]:
            cmap = self._tt.getBestCmap() or {}
            to_gid = {n: i for i, n in enumerate(self._glyph_order)}
            return {cp: to_gid.get(name, 0) for cp, name in cmap.items()}

        return self._once("cmap", make)

    @property
    def _glyphset(self) -> Any:
        """fontTools' glyph set at this location (the reference the outline reader matches)."""

        def make() -> Any:
            return self._tt.getGlyphSet(
                location=dict(self.location) or None, normalized=True, preferCFF=self._outline_tag != "glyf"
            )

        return self._once("glyph set", make)

    @property
    def _reader(self) -> Any:
        def make() -> Any:
            key = (self._identity, self._outline_tag, self.location)
            r = _READERS.get(key)
            if r is None:
                r = make_reader()
                _READERS[key] = r
            return r

        def make_reader() -> Any:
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

    def _set_location(self, variations: Any) -> None:
        axes = {a.tag: a for a in self.axes}
        user: dict[str, float]
        if variations is None or (isinstance(variations, Mapping) and not variations):
            user = {}
        elif isinstance(variations, str):
            want = norm_name(variations)
            match = [
                i
                for i in self.named_instances
                if norm_name(i.name) == want or (i.postscript_name and norm_name(i.postscript_name) == want)
            ]
            if not match:
                if not self.axes and want == norm_name(self._default_style):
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

    def __eq__(self, other: object) -> bool:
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
    def hb_font(self) -> Any:
        """A uharfbuzz Font at this location, scale = units_per_em (shaping in font units)."""
        return self._hb

    # -- glyphs -------------------------------------------------------------

    @property
    def cmap(self) -> Mapping[int, int]:
        """Code point -> glyph id (read-only view)."""
        return _ReadOnly(self._cmap)

    def glyph_id(self, char: str | int) -> int:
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
        def make() -> tuple[str, ...]:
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

    def _check_gid(self, gid: Any) -> int:
        if isinstance(gid, bool) or not hasattr(gid, "__index__"):
            raise ValueError(f"gid: got {gid!r}, expected an integer glyph id 0..{self.num_glyphs - 1}")
        g = int(gid)
        if not 0 <= g < self.num_glyphs:
            raise ValueError(f"gid: got {g}, expected 0..{self.num_glyphs - 1} ({self.family})")
        return g

    def _check_gids(self, gids: Any) -> np.ndarray:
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

    def _read_outlines(self, gids: Sequence[int]) -> _outline.Packed | None:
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

    def glyph_outlines(self, gids: Sequence[int] | np.ndarray) -> _outline.Packed:
        """Outlines of many glyphs packed for the rasterizer (see glyphmask.outline.Packed), font units, y up.

        Glyphs not read yet are read in one kernel call; a corrupt or oversized glyph raises FontError.

        >>> from glyphmask.font import default_font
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


class _ReadOnly(Mapping[int, int]):
    __slots__ = ("_d",)

    def __init__(self, d: dict[int, int]) -> None:
        self._d = d

    def __getitem__(self, k: int) -> int:
        return self._d[k]

    def __iter__(self) -> Iterator[int]:
        return iter(self._d)

    def __len__(self) -> int:
        return len(self._d)
