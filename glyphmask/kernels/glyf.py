"""TrueType outlines: glyf/loca bytes (and gvar deltas) -> packed verbs and points, in one call per batch.

The result is what fontTools' glyph set draws into a pen, point for point
(the test oracle, tests/test_outline.py):

- a simple glyph's contour starts at its first on-curve point; between two
  off-curve points lies the implied on-curve midpoint 0.5 * (p + q), computed
  after the component transforms; a final line back to the start is left to
  CLOSE; a contour without on-curve points starts at the midpoint of its last
  and first points;
- components are decomposed depth first with the composed matrix of their
  ancestors (fontTools' Transform.transform order); a component's offset is
  added after its matrix, or goes through it where the component sets
  SCALED_COMPONENT_OFFSET (0x800; fontTools' getCoordinates and FreeType
  decide so, FreeType also with UNSCALED_COMPONENT_OFFSET set beside it;
  fontTools' glyph set alone hands its pen the raw offset);
- at a variation location every glyph of the tree gets its own gvar deltas
  (IUP for points without one, fontTools' arithmetic), and a top-level simple
  glyph is moved by its phantom-point offset (lsb - xMin, as fontTools does).

Cost is linear in the decomposed outline and bounded by ``limits`` (points,
contours, composite depth, total components per glyph); a glyph past a bound,
or with any byte out of place, gets a status code instead of an outline.
"""

import math

import numpy as np

from ._jit import jit

__all__ = [
    "LIMIT_FIELDS",
    "OPERATOR",
    "REFUSED_OPERATORS",
    "STATUS",
    "glyf_outlines",
    "outline_bounds",
    "status_message",
]

#: Status codes per glyph (0 = outline read) -> what went wrong.
STATUS = {
    1: "corrupt glyph data (a field points outside the glyph's bytes)",
    2: "decomposed outline has too many points",
    3: "decomposed outline has too many contours",
    4: "composite glyph nests too deep",
    5: "composite glyph has too many components in total",
    6: "component attached by point numbers (unsupported)",
    7: "cubic TrueType outline flags (unsupported)",
    8: "component glyph id out of range",
    9: "corrupt gvar variation data",
    10: "charstring runs too many operations",
    11: "charstring subroutines nest too deep",
    12: "corrupt charstring",
    13: "seac accent composition (needs the fontTools fallback)",
}
#: A status of OPERATOR + op: the CFF reader refused charstring operator op (op = 1200 + x for the escaped 12 x).
OPERATOR = 1000
#: Charstring operators the CFF reader refuses, by number (Type 2 spec, Appendix A; 12 8 and 12 13 are the
#: removed store and load): fontTools' T2 interpreter has no handler for them either, and no font in the
#: project's test data uses them (tests/test_outline.py reads every glyph of each).
_ESCAPED = (
    "3 and 4 or 5 not 8 store 9 abs 10 add 11 sub 12 div 13 load 14 neg 15 eq 18 drop 20 put 21 get 22 ifelse "
    "23 random 24 mul 26 sqrt 27 dup 28 exch 29 index 30 roll"
).split()
REFUSED_OPERATORS = {
    15: "vsindex (in a CFF1 charstring)",
    16: "blend (in a CFF1 charstring)",
    **{1200 + int(x): f"12 {x} {name}" for x, name in zip(_ESCAPED[::2], _ESCAPED[1::2])},
}


def status_message(code: int) -> str:
    """What a reader's per-glyph status says, the refused operator named."""
    if code >= OPERATOR:
        op = REFUSED_OPERATORS.get(code - OPERATOR, str(code - OPERATOR))
        return f"charstring operator {op} is not supported (fontTools refuses it too)"
    return STATUS.get(code, "unreadable")


#: Order of the ``limits`` array the kernels take.
LIMIT_FIELDS = ("points", "contours", "depth", "components", "operations", "subr_depth")

_ON, _XSHORT, _YSHORT, _REPEAT, _XSAME, _YSAME, _CUBIC = 1, 2, 4, 8, 16, 32, 128
_SCALED = 1 << 16  # on a component stack glyph id: its offset goes through its own matrix


@jit
def _grow1(a, need):
    """``a``, or a copy with room for ``need`` items where it has less (amortized doubling)."""
    return a if need <= a.shape[0] else _regrow1(a, need)


@jit
def _grow2(a, need):
    """``a``, or a copy with room for ``need`` rows where it has less (amortized doubling)."""
    return a if need <= a.shape[0] else _regrow2(a, need)


# The rare copies live apart from the checks, which inline into every caller (with the copy inside, the
# checks were calls: glyphs read 20% slower); loops, as a slice assignment compiles numba's shape-mismatch
# message formatting.
@jit
def _regrow1(a, need):
    b = np.empty(max(need, 2 * a.shape[0]), a.dtype)
    for i in range(a.shape[0]):
        b[i] = a[i]
    return b


@jit
def _regrow2(a, need):
    b = np.empty((max(need, 2 * a.shape[0]), a.shape[1]), a.dtype)
    fa, fb = a.reshape(a.size), b.reshape(b.size)  # one flat loop over both columns
    for i in range(fa.size):
        fb[i] = fa[i]
    return b


@jit
def _buffers(n):
    """The growing outputs of an outline reader for n glyphs: (verbs, pts, verb_off, point_off, status)."""
    return (
        np.empty(4096, np.uint8),
        np.empty((4096, 2), np.float64),
        np.zeros(n + 1, np.int64),
        np.zeros(n + 1, np.int64),
        np.zeros(n, np.int64),
    )


@jit
def _end_glyph(err, gi, nv, npt, v0, p0, status, verb_off, point_off):
    """Close glyph gi, begun at (v0, p0): a failed one (err != 0) records its status and drops what it
    emitted. Returns the (nv, npt) the next glyph starts from."""
    if err:
        status[gi] = err
        nv, npt = v0, p0
    verb_off[gi + 1] = nv
    point_off[gi + 1] = npt
    return nv, npt


@jit
def _axis_scalar(lo, peak, hi, v):
    """fontTools' supportScalar factor of one axis of a region (lo, peak, hi) at normalized v: 1 where the axis
    does not restrict the region, 0 outside it (the region's scalar is the product over its axes)."""
    if peak == 0.0 or lo > peak or peak > hi or (lo < 0.0 and hi > 0.0) or v == peak:
        return 1.0
    if v <= lo or hi <= v:
        return 0.0
    if v < peak:
        return (v - lo) / (peak - lo)
    return (v - hi) / (peak - hi)


@jit
def _u16(b, p):
    return (np.int64(b[p]) << 8) | np.int64(b[p + 1])


@jit
def _i16(b, p):
    v = (np.int64(b[p]) << 8) | np.int64(b[p + 1])
    return v - 65536 if v >= 32768 else v


@jit
def _decode_simple(b, s, e, nc, X, Y, F, ENDS):
    """Points of a simple glyph (numberOfContours = nc > 0) at bytes [s, e). Returns (arrays, npts, status)."""
    p = s + 10
    if p + 2 * nc + 2 > e:
        return X, Y, F, ENDS, 0, 1
    ENDS = _grow1(ENDS, nc)
    last = -1
    for k in range(nc):
        v = _u16(b, p + 2 * k)
        if v <= last:
            return X, Y, F, ENDS, 0, 1
        ENDS[k] = v
        last = v
    p += 2 * nc
    n = last + 1
    p += 2 + _u16(b, p)  # instructions
    X = _grow1(X, n + 4)
    Y = _grow1(Y, n + 4)
    F = _grow1(F, n + 4)
    i = 0
    while i < n:
        if p >= e:
            return X, Y, F, ENDS, 0, 1
        f = b[p]
        p += 1
        r = 1
        if f & _REPEAT:
            if p >= e:
                return X, Y, F, ENDS, 0, 1
            r += b[p]
            p += 1
        if i + r > n:
            return X, Y, F, ENDS, 0, 1
        for _ in range(r):
            F[i] = f
            i += 1
    # flag bits as int64, not literals: _coords compiles once (kernels/_jit.py), and LLVM still folds the
    # constants into each inlined copy
    p = _coords(b, p, e, F, n, np.int64(_XSHORT), np.int64(_XSAME), X)
    if p >= 0:
        p = _coords(b, p, e, F, n, np.int64(_YSHORT), np.int64(_YSAME), Y)
    if p < 0:
        return X, Y, F, ENDS, 0, 1
    return X, Y, F, ENDS, n, 0


@jit
def _coords(b, p, e, F, n, short, same, out):
    """One coordinate array of a simple glyph (x or y, by its flag bits): deltas summed into ``out``.
    Returns the byte position after it, or -1 where the data is cut off."""
    v = 0
    for i in range(n):
        f = F[i]
        if f & short:
            if p >= e:
                return -1
            v += np.int64(b[p]) if f & same else -np.int64(b[p])
            p += 1
        elif not f & same:
            if p + 2 > e:
                return -1
            v += _i16(b, p)
            p += 2
        out[i] = v
    return p


@jit
def _scalar(gv, p, axes, coords, shared, flags):
    """fontTools' supportScalar of one tuple variation header (embedded or shared peak at p)."""
    q = p + 4
    if flags & 0x8000:
        peak_at = q
        q += 2 * axes
    else:
        idx = flags & 0x0FFF
        if idx >= shared.shape[0]:
            return np.nan
        peak_at = -1
    inter = (flags & 0x4000) != 0
    s = 1.0
    for a in range(axes):
        peak = _i16(gv, peak_at + 2 * a) / 16384.0 if peak_at >= 0 else shared[flags & 0x0FFF, a]
        if inter:
            lo = _i16(gv, q + 2 * a) / 16384.0
            hi = _i16(gv, q + 2 * axes + 2 * a) / 16384.0
        else:
            lo, hi = min(peak, 0.0), max(peak, 0.0)
        f = _axis_scalar(lo, peak, hi, coords[a])
        if f == 0.0:
            return 0.0
        s *= f
    return s


@jit
def _points(gv, p, e, npts, PTS):
    """Packed point numbers at p: (PTS, count (-1 = all points), new p, ok)."""
    if p >= e:
        return PTS, 0, p, False
    c = np.int64(gv[p])
    p += 1
    if c & 0x80:
        if p >= e:
            return PTS, 0, p, False
        c = ((c & 0x7F) << 8) | gv[p]
        p += 1
    if c == 0:
        return PTS, -1, p, True
    PTS = _grow1(PTS, c + 128)
    k = 0
    cur = 0
    while k < c:
        if p >= e:
            return PTS, 0, p, False
        h = gv[p]
        p += 1
        run = (h & 0x7F) + 1
        words = (h & 0x80) != 0
        if p + run * (2 if words else 1) > e:
            return PTS, 0, p, False
        PTS = _grow1(PTS, k + run)
        for _ in range(run):
            if words:
                cur += _u16(gv, p)
                p += 2
            else:
                cur += gv[p]
                p += 1
            PTS[k] = cur
            k += 1
    return PTS, k, p, True


@jit
def _deltas(gv, p, e, count, D):
    """``count`` packed deltas at p into D: (D, new p, ok)."""
    D = _grow1(D, count + 64)
    k = 0
    while k < count:
        if p >= e:
            return D, p, False
        h = gv[p]
        p += 1
        run = (h & 0x3F) + 1
        kind = h & 0xC0
        size = 0 if kind == 0x80 else 4 if kind == 0xC0 else 2 if kind == 0x40 else 1
        if p + run * size > e:
            return D, p, False
        D = _grow1(D, k + run)
        for _ in range(run):
            if size == 0:
                D[k] = 0.0
            elif size == 1:
                v = np.int64(gv[p])
                D[k] = v - 256 if v >= 128 else v
            elif size == 2:
                D[k] = _i16(gv, p)
            else:
                v = (np.int64(gv[p]) << 24) | (np.int64(gv[p + 1]) << 16) | (np.int64(gv[p + 2]) << 8) | gv[p + 3]
                D[k] = v - (1 << 32) if v >= (1 << 31) else v
            p += size
            k += 1
    return D, p, True


@jit
def _iup_segment(Q, DQ, a, b, r1, r2):
    """fontTools' iup_segment: deltas of points a..b-1 from references r1, r2 (one coordinate)."""
    x1, x2, d1, d2 = Q[r1], Q[r2], DQ[r1], DQ[r2]
    if x1 == x2:
        for i in range(a, b):
            DQ[i] = d1 if d1 == d2 else 0.0
        return
    if x1 > x2:
        x1, x2 = x2, x1
        d1, d2 = d2, d1
    scale = (d2 - d1) / (x2 - x1)
    for i in range(a, b):
        x = Q[i]
        if x <= x1:
            DQ[i] = d1
        elif x >= x2:
            DQ[i] = d2
        else:
            DQ[i] = d1 + (x - x1) * scale


@jit
def _iup(OX, OY, DX, DY, HAS, lo, hi):
    """Interpolate the missing deltas of contour [lo, hi) in place (fontTools' iup_contour)."""
    first = last = lo - 1  # not -1: see kernels/_jit.py on literals
    cnt = 0
    for i in range(lo, hi):
        if HAS[i]:
            cnt += 1
            last = i
            if first < lo:
                first = i
    if cnt == hi - lo:
        return
    if cnt == 0:
        for i in range(lo, hi):
            DX[i] = 0.0
            DY[i] = 0.0
        return
    if first > lo:
        _iup_segment(OX, DX, lo, first, first, last)
        _iup_segment(OY, DY, lo, first, first, last)
    prev = first
    for i in range(first + 1, last + 1):
        if HAS[i]:
            if i - prev > 1:
                _iup_segment(OX, DX, prev + 1, i, prev, i)
                _iup_segment(OY, DY, prev + 1, i, prev, i)
            prev = i
    if last < hi - 1:
        _iup_segment(OX, DX, last + 1, hi, last, first)
        _iup_segment(OY, DY, last + 1, hi, last, first)


@jit
def _apply_gvar(gv, s, e, axes, coords, shared, npts, X, Y, ENDS, nc, composite, OX, OY, DX, DY, HAS, PTS, D):
    """Add the gvar deltas of one glyph (npts points incl. 4 phantoms) to X, Y. Returns (scratch..., ok)."""
    OX = _grow1(OX, npts)
    OY = _grow1(OY, npts)
    DX = _grow1(DX, npts)
    DY = _grow1(DY, npts)
    HAS = _grow1(HAS, npts)
    if e - s < 4:
        return OX, OY, DX, DY, HAS, PTS, D, e == s
    for i in range(npts):
        OX[i] = X[i]
        OY[i] = Y[i]
    tc = _u16(gv, s)
    count = tc & 0x0FFF
    data = s + _u16(gv, s + 2)
    h = s + 4
    sp_n = 0  # tuples without private points and no shared ones have no deltas
    p = data
    shared_pts = (tc & 0x8000) != 0
    SPTS = np.empty(0, np.int64)
    if shared_pts:
        PTS, sp_n, p, ok = _points(gv, p, e, npts, PTS)
        if not ok:
            return OX, OY, DX, DY, HAS, PTS, D, False
        SPTS = PTS[: max(sp_n, 0)].copy()
    for _ in range(count):
        if h + 4 > e:
            return OX, OY, DX, DY, HAS, PTS, D, False
        size = _u16(gv, h)
        flags = _u16(gv, h + 2)
        hsize = 4 + (2 * axes if flags & 0x8000 else 0) + (4 * axes if flags & 0x4000 else 0)
        if h + hsize > e:
            return OX, OY, DX, DY, HAS, PTS, D, False
        sc = _scalar(gv, h, axes, coords, shared, flags)
        if sc != sc:
            return OX, OY, DX, DY, HAS, PTS, D, False
        tend = p + size
        if tend > e:
            return OX, OY, DX, DY, HAS, PTS, D, False
        if sc != 0.0:
            q = p
            if flags & 0x2000:
                PTS, pn, q, ok = _points(gv, q, tend, npts, PTS)
                if not ok:
                    return OX, OY, DX, DY, HAS, PTS, D, False
                P = PTS
            else:
                pn = sp_n
                P = SPTS
            m = npts if pn < 0 else pn
            D, q, ok = _deltas(gv, q, tend, 2 * m, D)
            if not ok:
                return OX, OY, DX, DY, HAS, PTS, D, False
            for i in range(npts):
                HAS[i] = pn < 0
                DX[i] = 0.0
                DY[i] = 0.0
            for k in range(m):
                j = k if pn < 0 else P[k]
                if 0 <= j < npts:
                    DX[j] = D[k]
                    DY[j] = D[m + k]
                    HAS[j] = True
            if pn >= 0:
                if composite:
                    for i in range(npts):
                        if not HAS[i]:
                            DX[i] = 0.0
                            DY[i] = 0.0
                else:
                    lo = np.int64(0)
                    for c in range(nc):
                        _iup(OX, OY, DX, DY, HAS, lo, ENDS[c] + 1)
                        lo = ENDS[c] + 1
                    for i in range(npts - 4, npts):
                        if not HAS[i]:
                            DX[i] = 0.0
                            DY[i] = 0.0
            for i in range(npts):
                X[i] += DX[i] * sc
                Y[i] += DY[i] * sc
        p = tend
        h += hsize
    return OX, OY, DX, DY, HAS, PTS, D, True


@jit
def _emit(X, Y, F, ENDS, nc, m, ident, verbs, nv, pts, npt):
    """Contours of one decoded glyph under matrix m into the packed output (fontTools' pen order)."""
    n = ENDS[nc - 1] + 1
    verbs = _grow1(verbs, nv + 2 * n + 2 * nc)
    pts = _grow2(pts, npt + 2 * n + 2 * nc)
    if not ident:
        xx, xy, yx, yy, dx, dy = m[0], m[1], m[2], m[3], m[4], m[5]
        for i in range(n):
            x, y = X[i], Y[i]
            X[i] = xx * x + yx * y + dx
            Y[i] = xy * x + yy * y + dy
    s = 0
    for c in range(nc):
        e = ENDS[c] + 1
        cnt = e - s
        first = -1
        for i in range(s, e):
            if F[i] & _ON:
                first = i
                break
        if first < 0:
            # no on-curve point: start at the midpoint of the last and first off-curve points
            sx = 0.5 * (X[e - 1] + X[s])
            sy = 0.5 * (Y[e - 1] + Y[s])
            verbs[nv] = 0
            pts[npt, 0], pts[npt, 1] = sx, sy
            nv += 1
            npt += 1
            for i in range(s, e):
                verbs[nv] = 2
                pts[npt, 0], pts[npt, 1] = X[i], Y[i]
                if i + 1 < e:
                    pts[npt + 1, 0] = 0.5 * (X[i] + X[i + 1])
                    pts[npt + 1, 1] = 0.5 * (Y[i] + Y[i + 1])
                else:
                    pts[npt + 1, 0], pts[npt + 1, 1] = sx, sy
                nv += 1
                npt += 2
        else:
            verbs[nv] = 0
            pts[npt, 0], pts[npt, 1] = X[first], Y[first]
            nv += 1
            npt += 1
            run = 0  # off-curve points pending since the last on-curve one
            for k in range(1, cnt + 1):
                i = s + (first - s + k) % cnt
                if F[i] & _ON:
                    if run == 0:
                        if k < cnt:
                            verbs[nv] = 1
                            pts[npt, 0], pts[npt, 1] = X[i], Y[i]
                            nv += 1
                            npt += 1
                    else:
                        for r in range(run):
                            j = s + (first - s + k - run + r) % cnt
                            verbs[nv] = 2
                            pts[npt, 0], pts[npt, 1] = X[j], Y[j]
                            if r + 1 < run:
                                j2 = s + (first - s + k - run + r + 1) % cnt
                                pts[npt + 1, 0] = 0.5 * (X[j] + X[j2])
                                pts[npt + 1, 1] = 0.5 * (Y[j] + Y[j2])
                            else:
                                pts[npt + 1, 0], pts[npt + 1, 1] = X[i], Y[i]
                            nv += 1
                            npt += 2
                    run = 0
                else:
                    run += 1
        verbs[nv] = 4
        nv += 1
        s = e
    return verbs, nv, pts, npt


@jit
def _components(b, p, e, CG, CM, ctop, budget):
    """Parse a composite's component records at p..e onto the component stack at ctop: CG the glyph id
    (| _SCALED when the offset is to be transformed by the component's matrix), CM its matrix
    (xx, xy, yx, yy, dx, dy). Returns (CG, CM, new ctop, status); more than ``budget`` components is 5."""
    more = True
    n = 0
    while more:
        if p + 4 > e:
            return CG, CM, ctop, 1
        fl = _u16(b, p)
        cg = _u16(b, p + 2)
        p += 4
        if not fl & 2:
            return CG, CM, ctop, 6
        if fl & 1:
            if p + 4 > e:
                return CG, CM, ctop, 1
            dx, dy = _i16(b, p), _i16(b, p + 2)
            p += 4
        else:
            if p + 2 > e:
                return CG, CM, ctop, 1
            dx, dy = np.int64(b[p]), np.int64(b[p + 1])
            dx = dx - 256 if dx >= 128 else dx
            dy = dy - 256 if dy >= 128 else dy
            p += 2
        xx, xy, yx, yy = 1.0, 0.0, 0.0, 1.0
        size = 2 if fl & 0x8 else 4 if fl & 0x40 else 8 if fl & 0x80 else 0
        if p + size > e:
            return CG, CM, ctop, 1
        if fl & 0x8:
            xx = yy = _i16(b, p) / 16384.0
        elif fl & 0x40:
            xx, yy = _i16(b, p) / 16384.0, _i16(b, p + 2) / 16384.0
        elif fl & 0x80:
            xx, xy = _i16(b, p) / 16384.0, _i16(b, p + 2) / 16384.0
            yx, yy = _i16(b, p + 4) / 16384.0, _i16(b, p + 6) / 16384.0
        p += size
        n += 1
        if n > budget:
            return CG, CM, ctop, 5
        CG = _grow1(CG, ctop + 1)
        CM = _grow2(CM, ctop + 1)
        # SCALED_COMPONENT_OFFSET (0x800) wins over UNSCALED_COMPONENT_OFFSET (0x1000), as in FreeType's
        # default build (fontTools refuses both set); neither set means unscaled, as both decide
        CG[ctop] = cg | (_SCALED if fl & 0x800 else 0)
        CM[ctop, 0], CM[ctop, 1], CM[ctop, 2], CM[ctop, 3] = xx, xy, yx, yy
        CM[ctop, 4], CM[ctop, 5] = dx, dy
        ctop += 1
        more = (fl & 0x20) != 0
    return CG, CM, ctop, 0


@jit
def glyf_outlines(glyf, loca, lsb, gids, gvar, gv_off, shared, coords, varied, limits):
    """Decomposed outlines of ``gids``: (verbs, verb_off, points, point_off, status).

    glyf: table bytes (uint8); loca: int64 offsets (num_glyphs + 1); lsb: hmtx left side
    bearings (int64, num_glyphs); gvar: table bytes (empty if none), gv_off: absolute offsets
    of each glyph's variation data (num_glyphs + 1, or empty), shared: shared peak tuples
    (S, axes), coords: normalized location (axes,); varied: apply gvar. limits: int64,
    in LIMIT_FIELDS order.
    """
    ng = loca.size - 1
    n = gids.size
    axes = coords.size
    max_pts, max_cont, max_depth, max_comp = limits[0], limits[1], limits[2], limits[3]
    verbs, pts, verb_off, point_off, status = _buffers(n)
    X = np.empty(256, np.float64)
    Y = np.empty(256, np.float64)
    F = np.empty(256, np.uint8)
    ENDS = np.empty(64, np.int64)
    OX = np.empty(256, np.float64)
    OY = np.empty(256, np.float64)
    DX = np.empty(256, np.float64)
    DY = np.empty(256, np.float64)
    HAS = np.empty(256, np.bool_)
    PTS = np.empty(256, np.int64)
    D = np.empty(512, np.float64)
    # composite stack: per level the glyph's parsed components live at [cbase, cbase + ccount) of C*
    ident_m = np.empty(6, np.float64)
    st_base = np.empty(max_depth + 2, np.int64)
    st_next = np.empty(max_depth + 2, np.int64)
    st_end = np.empty(max_depth + 2, np.int64)
    CG = np.empty(64, np.int64)
    CM = np.empty((64, 6), np.float64)
    nv = np.int64(0)  # not a literal 0: see kernels/_jit.py
    npt = np.int64(0)
    for gi in range(n):
        g0 = gids[gi]
        v0, p0 = nv, npt
        err = np.int64(0)
        total_comp = 0
        ncont = 0
        depth = 0
        cur = g0
        cur_m = ident_m
        cur_ident = True
        ctop = np.int64(0)
        while True:
            # -- visit glyph `cur` under matrix cur_m (identity at the top level)
            if cur < 0 or cur >= ng:
                err = 8
                break
            s, e = loca[cur], loca[cur + 1]
            if s < 0 or e < s or e > glyf.size or 0 < e - s < 10:
                err = 1
                break
            if e > s:
                nc = _i16(glyf, s)
                gvs, gve = np.int64(0), np.int64(0)
                if varied and cur + 1 < gv_off.size:
                    gvs, gve = gv_off[cur], gv_off[cur + 1]
                    if gve < gvs or gve > gvar.size:
                        err = 9
                        break
                composite = nc < 0
                cnt = 0  # points of a simple glyph, components of a composite (phantoms follow them)
                base = ctop
                if nc > 0:
                    X, Y, F, ENDS, cnt, err = _decode_simple(glyf, s, e, nc, X, Y, F, ENDS)
                    if err:
                        break
                    for i in range(cnt):
                        if F[i] & _CUBIC:
                            err = 7
                            break
                    if err:
                        break
                    ncont += nc
                    if ncont > max_cont:
                        err = 3
                        break
                    if (npt - p0) + cnt > max_pts:
                        err = 2
                        break
                elif composite:
                    if depth >= max_depth:
                        err = 4
                        break
                    # parse every component of this composite into the component stack
                    CG, CM, ctop, err = _components(glyf, s + 10, e, CG, CM, ctop, max_comp - total_comp)
                    if err:
                        break
                    cnt = ctop - base
                    total_comp += cnt
                    if varied:  # the offsets get deltas (a static font's composites skip the copy: 25% faster)
                        X = _grow1(X, cnt + 4)
                        Y = _grow1(Y, cnt + 4)
                        for i in range(cnt):
                            X[i], Y[i] = CM[base + i, 4], CM[base + i, 5]
                if nc > 0 or varied:
                    for i in range(cnt, cnt + 4):  # phantom points: only the left one matters here
                        X[i] = 0.0
                        Y[i] = 0.0
                    if not composite:
                        X[cnt] = _i16(glyf, s + 2) - lsb[cur]
                    if varied and gve > gvs:
                        OX, OY, DX, DY, HAS, PTS, D, ok = _apply_gvar(
                            gvar, gvs, gve, axes, coords, shared, cnt + 4, X, Y, ENDS, nc, composite,
                            OX, OY, DX, DY, HAS, PTS, D,
                        )  # fmt: skip
                        if not ok:
                            err = 9
                            break
                if nc > 0:
                    offset = 0.0
                    if depth == 0:
                        xmin = _i16(glyf, s + 2)
                        offset = lsb[cur] - xmin
                        if varied:
                            lo = X[0]
                            for i in range(1, cnt):
                                lo = min(lo, X[i])
                            xmin_r = math.floor(lo + 0.5)
                            offset = math.floor((xmin_r - X[cnt]) + 0.5) - xmin_r
                    if offset != 0.0:
                        for i in range(cnt):
                            X[i] += offset
                    verbs, nv, pts, npt = _emit(X, Y, F, ENDS, nc, cur_m, cur_ident, verbs, nv, pts, npt)
                    if npt - p0 > max_pts:
                        err = 2
                        break
                elif composite:
                    for i in range(cnt):  # offsets after their deltas; a scaled one through its matrix
                        j = base + i
                        ox, oy = (X[i], Y[i]) if varied else (CM[j, 4], CM[j, 5])
                        if CG[j] & _SCALED:
                            CM[j, 4], CM[j, 5] = CM[j, 0] * ox + CM[j, 2] * oy, CM[j, 1] * ox + CM[j, 3] * oy
                        else:
                            CM[j, 4], CM[j, 5] = ox, oy
                    # turn each component's matrix into the composed one (parent.transform(child))
                    if not cur_ident:
                        a2, b2, c2, d2, e2, f2 = cur_m[0], cur_m[1], cur_m[2], cur_m[3], cur_m[4], cur_m[5]
                        for i in range(base, ctop):
                            a1, b1, c1, d1, e1, f1 = CM[i, 0], CM[i, 1], CM[i, 2], CM[i, 3], CM[i, 4], CM[i, 5]
                            CM[i, 0] = a1 * a2 + b1 * c2
                            CM[i, 1] = a1 * b2 + b1 * d2
                            CM[i, 2] = c1 * a2 + d1 * c2
                            CM[i, 3] = c1 * b2 + d1 * d2
                            CM[i, 4] = a2 * e1 + c2 * f1 + e2
                            CM[i, 5] = b2 * e1 + d2 * f1 + f2
                    st_base[depth] = base
                    st_next[depth] = base
                    st_end[depth] = ctop
                    depth += 1
            # -- next component: pop finished levels, then descend into the next sibling
            while depth > 0 and st_next[depth - 1] >= st_end[depth - 1]:
                depth -= 1
                ctop = st_base[depth]
            if depth == 0:
                break
            i = st_next[depth - 1]
            st_next[depth - 1] = i + 1
            cur = CG[i] & 0xFFFF
            cur_m = CM[i]
            cur_ident = False
        nv, npt = _end_glyph(err, gi, nv, npt, v0, p0, status, verb_off, point_off)
    return verbs[:nv].copy(), verb_off, pts[:npt].copy(), point_off, status


@jit
def _bounds_quad(x0, y0, x1, y1, x2, y2, b):
    # fontTools calcQuadraticBounds
    cx, cy = x0, y0
    bx, by = (x1 - cx) * 2.0, (y1 - cy) * 2.0
    ax, ay = x2 - cx - bx, y2 - cy - by
    for j in range(2):
        a2 = (ax if j == 0 else ay) * 2.0
        if a2 != 0:
            t = -(bx if j == 0 else by) / a2
            if 0 <= t < 1:
                px = ax * t * t + bx * t + cx
                py = ay * t * t + by * t + cy
                b[0], b[1], b[2], b[3] = min(b[0], px), min(b[1], py), max(b[2], px), max(b[3], py)


@jit
def _roots(a, b, c, out):
    if abs(a) < 1e-10:
        if abs(b) < 1e-10:
            return 0
        out[0] = -c / b
        return 1
    dd = b * b - 4.0 * a * c
    if dd >= 0.0:
        r = math.sqrt(dd)
        out[0] = (-b + r) / 2.0 / a
        out[1] = (-b - r) / 2.0 / a
        return 2
    return 0


@jit
def _bounds_cubic(x0, y0, x1, y1, x2, y2, x3, y3, b, tmp):
    # fontTools calcCubicBounds
    cx, cy = (x1 - x0) * 3.0, (y1 - y0) * 3.0
    bx, by = (x2 - x1) * 3.0 - cx, (y2 - y1) * 3.0 - cy
    ax, ay = x3 - x0 - cx - bx, y3 - y0 - cy - by
    for j in range(2):
        k = _roots(ax * 3.0, bx * 2.0, cx, tmp) if j == 0 else _roots(ay * 3.0, by * 2.0, cy, tmp)
        for r in range(k):
            t = tmp[r]
            if 0 <= t < 1:
                px = ax * t * t * t + bx * t * t + cx * t + x0
                py = ay * t * t * t + by * t * t + cy * t + y0
                b[0], b[1], b[2], b[3] = min(b[0], px), min(b[1], py), max(b[2], px), max(b[3], py)


@jit
def outline_bounds(verbs, verb_off, points, point_off):
    """Tight (xmin, ymin, xmax, ymax) per outline as fontTools' BoundsPen computes them; NaN when empty."""
    n = verb_off.size - 1
    out = np.full((n, 4), np.nan)
    tmp = np.empty(2, np.float64)
    b = np.empty(4, np.float64)
    for g in range(n):
        ip = point_off[g]
        have = False
        cx = cy = mx = my = 0.0
        for k in range(verb_off[g], verb_off[g + 1]):
            v = verbs[k]
            if v == 0:  # BoundsPen counts every move, even one no segment follows
                mx, my = points[ip, 0], points[ip, 1]
                cx, cy = mx, my
                ip += 1
                if not have:
                    b[0], b[1], b[2], b[3] = mx, my, mx, my
                    have = True
                else:
                    b[0], b[1], b[2], b[3] = min(b[0], mx), min(b[1], my), max(b[2], mx), max(b[3], my)
                continue
            if v == 4:
                cx, cy = mx, my
                continue
            np_ = 1 if v == 1 else 2 if v == 2 else 3
            ex, ey = points[ip + np_ - 1, 0], points[ip + np_ - 1, 1]
            b[0], b[1], b[2], b[3] = min(b[0], ex), min(b[1], ey), max(b[2], ex), max(b[3], ey)
            if v >= 2:
                inside = True
                for q in range(np_ - 1):
                    qx, qy = points[ip + q, 0], points[ip + q, 1]
                    if not (b[0] <= qx <= b[2] and b[1] <= qy <= b[3]):
                        inside = False
                if not inside:
                    if v == 2:
                        _bounds_quad(cx, cy, points[ip, 0], points[ip, 1], ex, ey, b)
                    else:
                        _bounds_cubic(
                            cx, cy, points[ip, 0], points[ip, 1], points[ip + 1, 0], points[ip + 1, 1], ex, ey, b, tmp
                        )
            cx, cy = ex, ey
            ip += np_
        if have:
            out[g, 0], out[g, 1], out[g, 2], out[g, 3] = b[0], b[1], b[2], b[3]
    return out
