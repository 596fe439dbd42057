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
from .kernels.cff import SEAC, cff_outlines
from .kernels.glyf import (
    _SCALED,
    _apply_gvar,
    _axis_scalar,
    _components,
    _decode_simple,
    glyf_outlines,
    outline_bounds,
    status_message,
)
from .path import Path, PathPen

__all__ = ["CffReader", "GlyfReader", "OutlineError", "Packed", "PenReader", "limits", "pack_paths", "sfnt_tables"]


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
    return np.array(
        [
            config.MAX_OUTLINE_POINTS,
            config.MAX_OUTLINE_CONTOURS,
            config.MAX_COMPOSITE_DEPTH,
            config.MAX_COMPOSITE_COMPONENTS,
            config.MAX_CHARSTRING_OPERATIONS,
            config.MAX_SUBR_DEPTH,
        ],
        np.int64,
    )


def sfnt_tables(data: bytes, offset: int = 0) -> dict[str, tuple[int, int]]:
    """Table tag -> (offset, length) from the sfnt directory at ``offset`` (already checked by Font)."""
    n = struct.unpack_from(">H", data, offset + 4)[0]
    out = {}
    for k in range(n):
        tag, _, toff, tlen = struct.unpack_from(">4sLLL", data, offset + 12 + 16 * k)
        out[tag.decode("latin-1")] = (toff, tlen)
    return out


# struct.unpack_from reads these uint8 arrays as buffers; numpy's stubs say an ndarray is one only for
# Python 3.12+ (PEP 688), hence the `type: ignore[arg-type]  # a buffer` on those calls.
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
        raise OutlineError(f"glyph {g} ({names(g)!r}): {status_message(int(status[i]))}")
    for a in (verbs, verb_off, points, point_off):
        a.setflags(write=False)
    return Packed(verbs, verb_off, points, point_off, outline_bounds(verbs, verb_off, points, point_off))


class GlyfReader:
    """TrueType outlines (glyf, loca, hmtx left side bearings, gvar) read by kernels/glyf.py."""

    kind = "glyf"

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
        long_ = struct.unpack_from(">h", head, 50)[0] != 0  # type: ignore[arg-type]  # a buffer
        have = loca.size // (4 if long_ else 2)
        loc = np.frombuffer(loca, ">u4" if long_ else ">u2", min(have, ng + 1)).astype(np.int64)
        if not long_:
            loc *= 2
        if loc.size < ng + 1:  # glyphs past the end of a short loca are unreadable, not empty
            loc = np.concatenate([loc, np.full(ng + 1 - loc.size, -1, np.int64)])
        self.loca = loc
        hmtx = _u8(data, tables["hmtx"])
        nh = struct.unpack_from(">H", hhea, 34)[0]  # type: ignore[arg-type]  # a buffer
        if not 1 <= nh <= ng:
            raise OutlineError(f"hhea numberOfHMetrics: got {nh}, expected 1..{ng}")
        lsb = _be(hmtx, ">i2", 2 * nh, 0, "hmtx")[1::2]
        rest = _be(hmtx, ">i2", ng - nh, 4 * nh, "hmtx")
        self.lsb = np.ascontiguousarray(np.concatenate([lsb, rest]))
        self.gvar = np.frombuffer(b"", np.uint8)  # read-only, as a gvar table is: one kernel signature
        self.gv_off = np.zeros(0, np.int64)
        self.shared = np.zeros((0, max(len(axis_tags), 1)), np.float64)
        if "gvar" in tables and axis_tags:
            self._read_gvar(_u8(data, tables["gvar"]), len(axis_tags), ng)

    def _read_gvar(self, gv: np.ndarray, axes: int, ng: int) -> None:
        if gv.size < 20:
            raise OutlineError(f"gvar: header needs 20 bytes, table has {gv.size}")
        _, _, n_axes, n_shared, shared_off, n_glyphs, flags, data_off = struct.unpack_from(">HHHHLHHL", gv, 0)  # type: ignore[arg-type]  # a buffer
        if n_axes != axes:
            raise OutlineError(f"gvar axisCount: got {n_axes}, expected {axes} (the fvar axes)")
        offs = _be(gv, ">u4" if flags & 1 else ">u2", n_glyphs + 1, 20, "gvar offsets")
        if not flags & 1:
            offs *= 2
        offs = offs + data_off
        if n_glyphs and (np.any(np.diff(offs) < 0) or offs[-1] > gv.size):
            raise OutlineError("gvar: glyph variation data offsets out of order or past the table")
        self.gv_off = np.ascontiguousarray(offs[: min(n_glyphs, ng) + 1])
        self.shared = (
            _be(gv, ">i2", n_shared * axes, shared_off, "gvar shared tuples").reshape(n_shared, axes) / 16384.0
        )
        self.gvar = gv

    def read(self, gids: np.ndarray, coords: np.ndarray, names, fallback=None) -> Packed:
        varied = bool(coords.size and np.any(coords != 0) and self.gvar.size)
        out = glyf_outlines(
            self.glyf,
            self.loca,
            self.lsb,
            gids,
            self.gvar,
            self.gv_off,
            self.shared,
            coords if varied else np.zeros(self.shared.shape[1]),
            varied,
            limits(),
        )
        return finish(*out, gids, names)  # type: ignore[call-arg]  # out: the kernel's 5 arrays

    def points(self, gid: int, coords: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """One glyph's points in the glyf table's order: (coordinates (N, 2) float64, flags (N,) uint8 masked
        to on-curve/overlap/cubic, contour end points (C,) int64), composites decomposed as glyf_outlines
        does (each component transformed, then moved by its offset, itself transformed where the component
        sets SCALED_COMPONENT_OFFSET), gvar deltas applied at
        ``coords``, no phantom-point shift (fontTools' glyph.getCoordinates). Same bounds as the outlines.

        Not a hot path (tools compare outlines point for point): composites are walked here, each simple
        glyph is decoded, and each glyph's deltas added, by the outline kernel's own helpers.
        """
        varied = bool(coords.size and np.any(coords != 0) and self.gvar.size)
        lim = limits()
        max_pts, max_cont, max_depth, max_comp = (int(v) for v in lim[:4])
        glyf, loca, ng = self.glyf, self.loca, self.loca.size - 1
        xy, flags, ends = [], [], []
        total = {"points": 0, "contours": 0, "components": 0}
        scratch = [np.empty(n, np.float64) for n in (64,) * 4] + [
            np.empty(64, np.bool_),
            np.empty(64, np.int64),
            np.empty(128, np.float64),
        ]

        def fail(code: int):
            raise OutlineError(f"glyph {gid}: {status_message(code)}")

        def deltas(g, X, Y, ENDS, nc, npts, composite):
            gvs, gve = (int(self.gv_off[g]), int(self.gv_off[g + 1])) if varied and g + 1 < self.gv_off.size else (0, 0)
            if gve <= gvs:
                return
            if gve > self.gvar.size:
                fail(9)
            *_, ok = _apply_gvar(
                self.gvar, gvs, gve, coords.size, coords, self.shared, npts, X, Y, ENDS, nc, composite, *scratch
            )
            if not ok:
                fail(9)

        def visit(g: int, m: tuple, depth: int) -> None:
            if not 0 <= g < ng:
                fail(8)
            s, e = int(loca[g]), int(loca[g + 1])
            if s < 0 or e < s or e > glyf.size or 0 < e - s < 10:
                fail(1)
            if e == s:
                return
            nc = struct.unpack_from(">h", glyf, s)[0]  # type: ignore[arg-type]  # a buffer
            if nc > 0:
                X, Y, F, ENDS, cnt, err = _decode_simple(
                    glyf, s, e, nc, np.empty(64), np.empty(64), np.empty(64, np.uint8), np.empty(16, np.int64)
                )
                if err:
                    fail(1)
                total["points"] += cnt
                total["contours"] += nc
                if total["points"] > max_pts:
                    fail(2)
                if total["contours"] > max_cont:
                    fail(3)
                X[cnt : cnt + 4] = 0.0
                Y[cnt : cnt + 4] = 0.0
                deltas(g, X, Y, ENDS, nc, cnt + 4, False)
                x, y = X[:cnt], Y[:cnt]
                xx, xy_, yx, yy, dx, dy = m
                xy.append(np.stack([xx * x + yx * y + dx, xy_ * x + yy * y + dy], axis=1))
                flags.append(F[:cnt] & 0xC1)
                ends.append(ENDS[:nc] + (total["points"] - cnt))
            elif nc < 0:
                if depth >= max_depth:
                    fail(4)
                CG, CM, k, err = _components(
                    glyf, s + 10, e, np.empty(8, np.int64), np.empty((8, 6)), 0, max_comp - total["components"]
                )
                if err:
                    fail(err)
                total["components"] += k
                X = np.zeros(k + 4)
                Y = np.zeros(k + 4)
                X[:k], Y[:k] = CM[:k, 4], CM[:k, 5]
                deltas(g, X, Y, np.zeros(1, np.int64), 0, k + 4, True)
                a2, b2, c2, d2, e2, f2 = m
                for i in range(k):
                    a1, b1, c1, d1 = CM[i, :4].tolist()
                    e1, f1 = float(X[i]), float(Y[i])
                    if CG[i] & _SCALED:  # SCALED_COMPONENT_OFFSET: the offset goes through the matrix too
                        e1, f1 = a1 * e1 + c1 * f1, b1 * e1 + d1 * f1
                    # parent.transform(child), as glyf_outlines composes them
                    visit(
                        int(CG[i] & 0xFFFF),
                        (
                            a1 * a2 + b1 * c2,
                            a1 * b2 + b1 * d2,
                            c1 * a2 + d1 * c2,
                            c1 * b2 + d1 * d2,
                            a2 * e1 + c2 * f1 + e2,
                            b2 * e1 + d2 * f1 + f2,
                        ),
                        depth + 1,
                    )

        visit(int(gid), (1.0, 0.0, 0.0, 1.0, 0.0, 0.0), 0)
        if not xy:
            return np.zeros((0, 2)), np.zeros(0, np.uint8), np.zeros(0, np.int64)
        return np.concatenate(xy), np.concatenate(flags).astype(np.uint8), np.concatenate(ends).astype(np.int64)


def _index(buf: np.ndarray, pos: int, cff2: bool, what: str) -> tuple[np.ndarray, int]:
    """A CFF INDEX at ``pos``: (absolute offsets of its count + 1 entries, position after it)."""
    hdr = 4 if cff2 else 2
    if pos < 0 or pos + hdr > buf.size:
        raise OutlineError(f"{what}: INDEX at byte {pos} lies outside the table ({buf.size} bytes)")
    count = int.from_bytes(bytes(buf[pos : pos + hdr]), "big")
    if count == 0:
        return np.full(1, pos + hdr, np.int64), pos + hdr
    if pos + hdr + 1 > buf.size:
        raise OutlineError(f"{what}: INDEX header cut off")
    osz = int(buf[pos + hdr])
    if not 1 <= osz <= 4:
        raise OutlineError(f"{what}: INDEX offSize: got {osz}, expected 1..4")
    start = pos + hdr + 1
    stop = start + (count + 1) * osz
    if stop > buf.size:
        raise OutlineError(f"{what}: INDEX of {count} entries needs bytes up to {stop}, table has {buf.size}")
    if osz == 3:
        raw = np.asarray(buf[start:stop], np.int64).reshape(count + 1, 3)
        offs = (raw[:, 0] << 16) | (raw[:, 1] << 8) | raw[:, 2]
    else:
        offs = np.frombuffer(buf, (">u1", ">u2", None, ">u4")[osz - 1], count + 1, start).astype(np.int64)
    offs += stop - 1
    if np.any(np.diff(offs) < 0) or offs[0] != stop or offs[-1] > buf.size:
        raise OutlineError(f"{what}: INDEX offsets out of order or past the table")
    return offs, int(offs[-1])


#: A DICT real's nibbles 0x0..0xe (0xd is reserved; 0xf ends the number).
_REAL = tuple("0123456789.E") + ("E-", "", "-")


def _dict(buf: np.ndarray, start: int, end: int, what: str, cff2: bool = False, blend=None) -> dict[int, list[float]]:
    """A CFF or CFF2 DICT: operator (12 x as 1200 + x) -> operands.

    CFF2 adds vsindex (22), blend (23) and vstore (24); ``blend`` is (scalars, nregions) of the
    VariationStore at this font's location: a blend's n default operands get sum(delta * scalar)
    added, in fontTools' order, and the deltas leave the stack (a DICT's vsindex picks the row).
    """
    if start < 0 or end > buf.size or end < start:
        raise OutlineError(f"{what}: DICT at {start}..{end} lies outside the table")
    b = bytes(buf[start:end])
    out: dict[int, list[float]] = {}
    ops: list[float] = []
    i = vsi = 0
    try:
        while i < len(b):
            b0 = b[i]
            i += 1
            if b0 <= 21 or (cff2 and b0 in (22, 24)):
                op = b0
                if b0 == 12:
                    op, i = 1200 + b[i], i + 1
                if op == 22:
                    vsi = int(_op({22: ops}, 22, 1, what)[0])
                out[op], ops = ops, []
            elif b0 == 23 and cff2:
                ops = _dict_blend(ops, vsi, blend, what)
            elif b0 == 28:
                ops.append(struct.unpack_from(">h", b, i)[0])
                i += 2
            elif b0 == 29:
                ops.append(struct.unpack_from(">l", b, i)[0])
                i += 4
            elif b0 == 30:  # real number: nibbles up to 0xf
                text = ""
                while True:
                    hi, lo = b[i] >> 4, b[i] & 0x0F
                    i += 1
                    if hi == 0x0F:
                        break
                    text += _REAL[hi] if hi != 0x0D else "?"
                    if lo == 0x0F:
                        break
                    text += _REAL[lo] if lo != 0x0D else "?"
                try:
                    ops.append(float(text))
                except ValueError:
                    raise OutlineError(f"{what}: DICT real number {text!r} is malformed") from None
            elif 32 <= b0 <= 246:
                ops.append(b0 - 139)
            elif 247 <= b0 <= 250:
                ops.append((b0 - 247) * 256 + b[i] + 108)
                i += 1
            elif 251 <= b0 <= 254:
                ops.append(-(b0 - 251) * 256 - b[i] - 108)
                i += 1
            else:
                raise OutlineError(f"{what}: DICT byte {b0} is reserved")
    except (IndexError, struct.error):
        raise OutlineError(f"{what}: DICT cut off") from None
    return out


def _dict_blend(ops: list, vsi: int, blend, what: str) -> list:
    """A CFF2 DICT blend: the operand stack after it (n defaults + their deltas + n -> n blended values)."""
    if blend is None:
        raise OutlineError(f"{what}: DICT blend (operator 23) in a font without a VariationStore")
    scalars, nregions = blend
    if not ops or not 0 <= vsi < nregions.size:
        raise OutlineError(f"{what}: DICT blend: vsindex {vsi} of {nregions.size}, {len(ops)} operands")
    n, k = ops[-1], int(nregions[vsi])
    if not isinstance(n, int) or n < 0 or n * (k + 1) > len(ops) - 1:
        raise OutlineError(f"{what}: DICT blend of {n!r} values needs {n!r} * {k + 1} operands, got {len(ops) - 1}")
    a = len(ops) - 1 - n * (k + 1)
    out = ops[:a]
    for j in range(n):
        d = 0.0
        for r in range(k):
            d += ops[a + n + j * k + r] * float(scalars[vsi, r])
        out.append(ops[a + j] + d)
    return out


def _op(d: dict, op: int, n: int, what: str, default=None) -> list:
    v = d.get(op, default)
    if v is None or len(v) < n:
        raise OutlineError(f"{what}: DICT operator {op} needs {n} operand(s), got {v!r}")
    return v


class CffReader:
    """CFF and CFF2 outlines read by kernels/cff.py (charstrings, subroutines, FDSelect, blends)."""

    kind = "cff"

    def __init__(self, data: bytes, tables: dict, tag: str, num_glyphs: int, axis_tags: tuple, coords):
        self.cff = buf = _u8(data, tables[tag])
        self.cff2 = cff2 = tag == "CFF2"
        if buf.size < 5:
            raise OutlineError(f"{tag}: header cut off")
        hdr = int(buf[2])
        if cff2:
            top_len = struct.unpack_from(">H", buf, 3)[0]  # type: ignore[arg-type]  # a buffer
            top = _dict(buf, hdr, hdr + top_len, "CFF2 Top DICT", True)
            self.gs_off, _ = _index(buf, hdr + top_len, True, "CFF2 global subrs")
        else:
            _, p = _index(buf, hdr, False, "CFF names")
            tops, p = _index(buf, p, False, "CFF Top DICTs")
            if tops.size < 2:
                raise OutlineError("CFF: no Top DICT")
            top = _dict(buf, int(tops[0]), int(tops[1]), "CFF Top DICT")
            _, p = _index(buf, p, False, "CFF strings")
            self.gs_off, _ = _index(buf, p, False, "CFF global subrs")
            if top.get(1206, [2])[0] != 2:
                raise OutlineError(f"CFF CharstringType: got {top[1206][0]}, expected 2")
        self.cs_off, _ = _index(buf, int(_op(top, 17, 1, "Top DICT CharStrings")[0]), cff2, "CharStrings")
        if self.cs_off.size - 1 != num_glyphs:
            raise OutlineError(f"CharStrings: {self.cs_off.size - 1} glyphs, maxp says {num_glyphs}")
        self.scalars, self.nregions = np.zeros((1, 1)), np.zeros(1, np.int64)
        blend = None
        if cff2 and 24 in top:
            self.scalars, self.nregions = _blend_scalars(buf, int(top[24][0]), len(axis_tags), coords)
            blend = (self.scalars, self.nregions)
        # Font dicts: CFF2 and CID-keyed CFF have an FDArray (and FDSelect); a plain CFF has one Private.
        if 1236 in top:
            fds, _ = _index(buf, int(top[1236][0]), cff2, "FDArray")
            privs = [
                _op(_dict(buf, int(fds[k]), int(fds[k + 1]), "Font DICT", cff2), 18, 2, "Font DICT Private")
                for k in range(fds.size - 1)
            ]
        else:
            privs = [_op(top, 18, 2, "Top DICT Private")]
        if not privs:
            raise OutlineError("FDArray is empty")
        ls: list[np.ndarray] = []
        base, count, vsi = [], [], []
        for size, off in privs:
            off, size = int(off), int(size)
            pd = _dict(buf, off, off + size, "Private DICT", cff2, blend)
            base.append(sum(a.size for a in ls))
            if 19 in pd:
                offs, _ = _index(buf, off + int(pd[19][0]), cff2, "local subrs")
            else:
                offs = np.zeros(1, np.int64)
            ls.append(offs)
            count.append(offs.size - 1)
            vsi.append(int(pd.get(22, [0])[0]))
        self.ls_off = np.concatenate(ls)
        self.ls_base, self.ls_count = np.array(base, np.int64), np.array(count, np.int64)
        self.fd_vsindex = np.array(vsi, np.int64)
        self.fd_of = self._fd_select(buf, top, num_glyphs, len(privs), cff2)

    @staticmethod
    def _fd_select(buf, top, ng, nfd, cff2) -> np.ndarray:
        if 1237 not in top:
            if nfd != 1:
                raise OutlineError(f"FDArray has {nfd} font dicts but there is no FDSelect")
            return np.zeros(ng, np.int64)
        p = int(top[1237][0])
        if p < 0 or p >= buf.size:
            raise OutlineError("FDSelect lies outside the table")
        fmt = int(buf[p])
        if fmt == 0:
            fd = _be(buf, ">u1", ng, p + 1, "FDSelect")
        elif fmt in (3, 4):
            w = 2 if fmt == 3 else 4
            nr = int(_be(buf, f">u{w}", 1, p + 1, "FDSelect")[0])
            rec = np.dtype([("first", f">u{w}"), ("fd", ">u1" if fmt == 3 else ">u2")])
            q = p + 1 + w
            if q + nr * rec.itemsize + w > buf.size:
                raise OutlineError("FDSelect ranges cut off")
            r = np.frombuffer(buf, rec, nr, q)
            sentinel = int(_be(buf, f">u{w}", 1, q + nr * rec.itemsize, "FDSelect")[0])
            firsts = np.append(r["first"].astype(np.int64), sentinel)
            if nr == 0 or firsts[0] != 0 or np.any(np.diff(firsts) <= 0) or sentinel < ng:
                raise OutlineError("FDSelect ranges do not cover the glyphs in order")
            fd = np.repeat(r["fd"].astype(np.int64), np.diff(firsts))[:ng]
        else:
            raise OutlineError(f"FDSelect format: got {fmt}, expected 0, 3 or 4")
        if fd.size and int(fd.max()) >= nfd:
            raise OutlineError(f"FDSelect: font dict {int(fd.max())} of {nfd}")
        return np.ascontiguousarray(fd, np.int64)

    def _outlines(self, gids: np.ndarray):
        """The reader kernel on this font's tables: (verbs, verb_off, points, point_off, status)."""
        return cff_outlines(
            self.cff,
            self.cs_off,
            self.gs_off,
            self.ls_off,
            self.ls_base,
            self.ls_count,
            self.fd_of,
            self.fd_vsindex,
            self.scalars,
            self.nregions,
            self.cff2,
            gids,
            limits(),
        )

    def read(self, gids: np.ndarray, coords: np.ndarray, names, fallback=None) -> Packed:
        verbs, verb_off, points, point_off, status = self._outlines(gids)
        seac = np.flatnonzero(status == SEAC)
        if seac.size and fallback is not None:  # endchar's accent composition: fontTools draws it (deprecated)
            self._check_seac_components(names)
            pen = fallback().read(gids[seac], coords, names)
            parts = []
            for i in range(gids.size):
                src, j = (pen, int(np.searchsorted(seac, i))) if status[i] == SEAC else (None, i)
                if src is None:
                    parts.append(Path(verbs[verb_off[i] : verb_off[i + 1]], points[point_off[i] : point_off[i + 1]]))
                else:
                    parts.append(
                        Path(
                            src.verbs[src.verb_off[j] : src.verb_off[j + 1]],
                            src.points[src.point_off[j] : src.point_off[j + 1]],
                        )
                    )
            status[seac] = 0
            verbs, verb_off, points, point_off = pack_paths(parts)
        return finish(verbs, verb_off, points, point_off, status, gids, names)

    def _check_seac_components(self, names) -> None:
        """Before fontTools (whose interpreter has no operation or depth limits) draws a seac glyph, every
        glyph it could compose (a StandardEncoding name) must read within this reader's bounds, once per font."""
        bad = getattr(self, "_seac_bad", None)
        if bad is None:
            from fontTools.encodings.StandardEncoding import StandardEncoding

            std = set(StandardEncoding) - {".notdef"}
            cand = np.array([g for g in range(self.cs_off.size - 1) if names(g) in std], np.int64)
            status = self._outlines(cand)[4]
            i = np.flatnonzero(status)  # a component that is itself seac is refused too (no nesting)
            bad = self._seac_bad = (
                ""
                if not i.size
                else (
                    f"glyph {int(cand[i[0]])} ({names(int(cand[i[0]]))!r}), which seac accents may compose: "
                    f"{status_message(int(status[i[0]]))}"
                )
            )
        if bad:
            raise OutlineError(bad)


def _blend_scalars(buf: np.ndarray, off: int, axes: int, coords) -> tuple[np.ndarray, np.ndarray]:
    """CFF2 VariationStore: per vsindex, the scalar of each of its regions at ``coords``."""
    base = off + 2  # a 16-bit length precedes the ItemVariationStore
    if base + 8 > buf.size:
        raise OutlineError("CFF2 VariationStore cut off")
    _, region_off, n_data = struct.unpack_from(">HLH", buf, base)  # type: ignore[arg-type]  # a buffer
    data_offs = _be(buf, ">u4", n_data, base + 8, "CFF2 VariationStore")
    n_axes, n_regions = (int(v) for v in _be(buf, ">u2", 2, base + region_off, "CFF2 regions"))
    if n_axes != axes:
        raise OutlineError(f"CFF2 VariationStore axisCount: got {n_axes}, expected {axes} (the fvar axes)")
    reg = _be(buf, ">i2", n_regions * n_axes * 3, base + region_off + 4, "CFF2 regions")
    reg = reg.reshape(n_regions, n_axes, 3) / 16384.0
    loc = np.zeros(axes) if coords is None or not len(coords) else np.asarray(coords, np.float64)
    region_scalar = np.array([_support_scalar(loc, reg[r]) for r in range(n_regions)])
    counts, rows = [], []
    for d in data_offs.tolist():
        _, _, n = (int(v) for v in _be(buf, ">u2", 3, base + d, "CFF2 ItemVariationData"))
        idx = _be(buf, ">u2", n, base + d + 6, "CFF2 ItemVariationData")
        if n and int(idx.max()) >= n_regions:
            raise OutlineError("CFF2 ItemVariationData names a region that does not exist")
        counts.append(n)
        rows.append(region_scalar[idx])
    width = max(counts, default=0)
    scalars = np.zeros((max(len(rows), 1), max(width, 1)))
    for k, r in enumerate(rows):
        scalars[k, : r.size] = r
    return scalars, np.array(counts or [0], np.int64)


def _support_scalar(loc: np.ndarray, region: np.ndarray) -> float:
    """fontTools' supportScalar (OpenType rules) of one region (axes, 3) at normalized ``loc``: the gvar
    kernel's per-axis rule, run as Python (a few regions per font location; nothing to compile)."""
    s = 1.0
    for a in range(region.shape[0]):
        lo, peak, hi = map(float, region[a])
        f = _axis_scalar.py_func(lo, peak, hi, float(loc[a]))
        if f == 0.0:
            return 0.0
        s *= f
    return s


class PenReader:
    """Any outlines fontTools' glyph set can draw, through the pen protocol (Python per segment).

    The reference and the fallback for outline kinds no kernel reads; each glyph's
    drawing stops with OutlineError once it passes config.MAX_OUTLINE_POINTS.
    """

    kind = "pen"

    def __init__(self, glyphset, order, lock):
        self._glyphset, self._order, self._lock = glyphset, order, lock

    def read(self, gids: np.ndarray, coords: np.ndarray, names, fallback=None) -> Packed:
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


class NoOutlines:
    """The reader of a font without outline tables (bitmap colour glyphs only): every glyph is empty."""

    kind = "none"

    def read(self, gids: np.ndarray, coords: np.ndarray, names, fallback=None) -> Packed:
        n = len(gids)
        return finish(
            np.zeros(0, np.uint8),
            np.zeros(n + 1, np.int64),
            np.zeros((0, 2)),
            np.zeros(n + 1, np.int64),
            np.zeros(n, np.int64),
            gids,
            names,
        )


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
