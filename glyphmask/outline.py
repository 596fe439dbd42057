"""Outline readers: a font's outline tables -> packed outlines of many glyphs in one kernel call.

The packed form is what the rasterizer takes (glyphmask.raster.fill_packed and
flatten.flatten_batch): ``verbs`` uint8 (MOVE LINE QUAD CUBIC CLOSE, see
glyphmask.path), ``points`` float64 (P, 2), and per glyph offsets ``verb_off``,
``point_off`` (int64, n + 1), in font units, y up, as fontTools' glyph set draws
them (the test oracle). ``bounds`` (n, 4) are BoundsPen's tight boxes, NaN for
an empty glyph.

Readers only see table bytes: :func:`sfnt_tables` finds them, a reader parses
the few headers it needs with numpy/struct and leaves every glyph to the numba
kernels (kernels/glyf.py for TrueType glyf + gvar, kernels/cff.py for CFF and
CFF2 charstrings). Work per glyph is bounded by ``config.MAX_OUTLINE_*``; a
corrupt or oversized glyph raises :class:`OutlineError` naming it.
"""

from __future__ import annotations

import struct
from typing import NamedTuple

import numpy as np

from . import config
from .kernels.glyf import STATUS, glyf_outlines, outline_bounds
from .path import PathPen

__all__ = ["Packed", "OutlineError", "sfnt_tables", "GlyfReader", "PenReader", "limits", "pack_paths"]


class OutlineError(ValueError):
    """A table or glyph the outline reader cannot read (font.py turns it into FontError)."""


class Packed(NamedTuple):
    """Outlines of n glyphs, concatenated (see the module docstring)."""
    verbs: np.ndarray
    verb_off: np.ndarray
    points: np.ndarray
    point_off: np.ndarray
    bounds: np.ndarray


def limits() -> np.ndarray:
    """The kernels' bounds (config.MAX_OUTLINE_*), in kernels.glyf.LIMIT_FIELDS order."""
    return np.array([config.MAX_OUTLINE_POINTS, config.MAX_OUTLINE_CONTOURS, config.MAX_COMPOSITE_DEPTH,
                     config.MAX_COMPOSITE_COMPONENTS, config.MAX_CHARSTRING_OPERATIONS,
                     config.MAX_SUBR_DEPTH], np.int64)


def sfnt_tables(data: bytes, offset: int = 0) -> dict[str, tuple[int, int]]:
    """Table tag -> (offset, length) from the sfnt directory at ``offset`` (already checked by Font)."""
    n = struct.unpack_from(">H", data, offset + 4)[0]
    out = {}
    for k in range(n):
        tag, _, toff, tlen = struct.unpack_from(">4sLLL", data, offset + 12 + 16 * k)
        out[tag.decode("latin-1")] = (toff, tlen)
    return out


def _u8(data: bytes, where: tuple[int, int]) -> np.ndarray:
    off, n = where
    return np.frombuffer(data, np.uint8, n, off)


def _be(buf: np.ndarray, dtype: str, count: int, start: int, what: str) -> np.ndarray:
    size = np.dtype(dtype).itemsize
    if start < 0 or start + count * size > buf.size:
        raise OutlineError(f"{what}: needs {count} entries at byte {start}, table has {buf.size} bytes")
    return np.frombuffer(buf, dtype, count, start).astype(np.int64)


def finish(verbs, verb_off, points, point_off, status, gids, names) -> Packed:
    """Packed outlines with bounds; OutlineError for the first glyph a kernel refused."""
    bad = np.flatnonzero(status)
    if bad.size:
        i = int(bad[0])
        g = int(gids[i])
        raise OutlineError(f"glyph {g} ({names(g)!r}): {STATUS.get(int(status[i]), 'unreadable')}")
    for a in (verbs, verb_off, points, point_off):
        a.setflags(write=False)
    return Packed(verbs, verb_off, points, point_off, outline_bounds(verbs, verb_off, points, point_off))


class GlyfReader:
    """TrueType outlines (glyf, loca, hmtx left side bearings, gvar) read by kernels/glyf.py."""

    kind = "glyf"
    shareable = True   # immutable parsed tables: fonts of the same bytes may share this reader

    def __init__(self, data: bytes, tables: dict, num_glyphs: int, axis_tags: tuple):
        if "loca" not in tables:
            raise OutlineError("glyf table without loca")
        for tag in ("head", "hhea", "hmtx"):
            if tag not in tables:
                raise OutlineError(f"required table {tag!r} is missing")
        head, hhea = _u8(data, tables["head"]), _u8(data, tables["hhea"])
        if head.size < 54 or hhea.size < 36:
            raise OutlineError("head or hhea table too short")
        self.glyf = _u8(data, tables["glyf"])
        loca = _u8(data, tables["loca"])
        ng = num_glyphs
        long_ = struct.unpack_from(">h", head, 50)[0] != 0
        have = loca.size // (4 if long_ else 2)
        loc = np.frombuffer(loca, ">u4" if long_ else ">u2", min(have, ng + 1)).astype(np.int64)
        if not long_:
            loc *= 2
        if loc.size < ng + 1:  # glyphs past the end of a short loca are unreadable, not empty
            loc = np.concatenate([loc, np.full(ng + 1 - loc.size, -1, np.int64)])
        self.loca = loc
        hmtx = _u8(data, tables["hmtx"])
        nh = struct.unpack_from(">H", hhea, 34)[0]
        if not 1 <= nh <= ng:
            raise OutlineError(f"hhea numberOfHMetrics: got {nh}, expected 1..{ng}")
        lsb = _be(hmtx, ">i2", 2 * nh, 0, "hmtx")[1::2]
        rest = _be(hmtx, ">i2", ng - nh, 4 * nh, "hmtx")
        self.lsb = np.ascontiguousarray(np.concatenate([lsb, rest]))
        self.gvar = np.zeros(0, np.uint8)
        self.gv_off = np.zeros(0, np.int64)
        self.shared = np.zeros((0, max(len(axis_tags), 1)), np.float64)
        if "gvar" in tables and axis_tags:
            self._read_gvar(_u8(data, tables["gvar"]), len(axis_tags), ng)

    def _read_gvar(self, gv: np.ndarray, axes: int, ng: int) -> None:
        if gv.size < 20:
            raise OutlineError(f"gvar: header needs 20 bytes, table has {gv.size}")
        _, _, n_axes, n_shared, shared_off, n_glyphs, flags, data_off = struct.unpack_from(">HHHHLHHL", gv, 0)
        if n_axes != axes:
            raise OutlineError(f"gvar axisCount: got {n_axes}, expected {axes} (the fvar axes)")
        offs = _be(gv, ">u4" if flags & 1 else ">u2", n_glyphs + 1, 20, "gvar offsets")
        if not flags & 1:
            offs *= 2
        offs = offs + data_off
        if n_glyphs and (np.any(np.diff(offs) < 0) or offs[-1] > gv.size):
            raise OutlineError("gvar: glyph variation data offsets out of order or past the table")
        self.gv_off = np.ascontiguousarray(offs[:min(n_glyphs, ng) + 1])
        self.shared = (_be(gv, ">i2", n_shared * axes, shared_off, "gvar shared tuples")
                       .reshape(n_shared, axes) / 16384.0)
        self.gvar = gv

    def read(self, gids: np.ndarray, coords: np.ndarray, names) -> Packed:
        varied = bool(coords.size and np.any(coords != 0) and self.gvar.size)
        out = glyf_outlines(self.glyf, self.loca, self.lsb, gids, self.gvar, self.gv_off, self.shared,
                            coords if varied else np.zeros(self.shared.shape[1]), varied, limits())
        return finish(*out, gids, names)


class PenReader:
    """Any outlines fontTools' glyph set can draw, through the pen protocol (Python per segment).

    The reference and the fallback for outline kinds no kernel reads; each glyph's
    drawing stops with OutlineError once it passes config.MAX_OUTLINE_POINTS.
    """

    kind = "pen"
    shareable = False  # draws through one font's glyph set

    def __init__(self, glyphset, order, lock):
        self._glyphset, self._order, self._lock = glyphset, order, lock

    def read(self, gids: np.ndarray, coords: np.ndarray, names) -> Packed:
        gs, order = self._glyphset(), self._order()
        paths = []
        with self._lock:  # fontTools glyph sets keep drawing state: one drawer at a time
            for g in gids.tolist():
                pen = _BoundedPen(gs)
                try:
                    gs[order[g]].draw(pen)
                except OutlineError:
                    raise
                except (RecursionError, MemoryError):
                    raise OutlineError(f"glyph {g} ({order[g]!r}): outline nests too deep") from None
                except Exception as e:
                    raise OutlineError(f"glyph {g} ({order[g]!r}) is corrupt ({type(e).__name__}: {e})") from None
                paths.append(pen.path)
        return finish(*pack_paths(paths), np.zeros(len(paths), np.int64), gids, names)


class _BoundedPen(PathPen):
    """PathPen that refuses an outline past config.MAX_OUTLINE_POINTS instead of growing without bound."""

    def _check(self):
        if len(self._points) > config.MAX_OUTLINE_POINTS:
            raise OutlineError(f"decomposed outline has more than {config.MAX_OUTLINE_POINTS} points")

    def _lineTo(self, pt):
        self._check()
        super()._lineTo(pt)

    def _qCurveToOne(self, pt1, pt2):
        self._check()
        super()._qCurveToOne(pt1, pt2)

    def _curveToOne(self, pt1, pt2, pt3):
        self._check()
        super()._curveToOne(pt1, pt2, pt3)


def pack_paths(paths) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Concatenate Path objects: (verbs, verb_off, points, point_off)."""
    n = len(paths)
    verb_off = np.zeros(n + 1, np.int64)
    point_off = np.zeros(n + 1, np.int64)
    np.cumsum([p.verbs.size for p in paths], out=verb_off[1:])
    np.cumsum([len(p.points) for p in paths], out=point_off[1:])
    verbs = np.concatenate([p.verbs for p in paths]) if n else np.zeros(0, np.uint8)
    points = np.concatenate([p.points for p in paths]) if n else np.zeros((0, 2))
    return verbs, verb_off, points, point_off
