"""CFF and CFF2 outlines: Type 2 charstrings -> packed verbs and points, in one call per batch.

An interpreter of the path, hint, subroutine and (CFF2) blend operators with
fontTools' T2OutlineExtractor semantics, so the result equals what fontTools'
glyph set draws, point for point: relative coordinates accumulate in the same
order, a line or curve before any move starts at (0, 0), every contour is
closed when the next move or the end of the glyph comes, ``return`` and
``endchar`` do not stop the reading of a charstring (its bytes do), blends add
sum(delta_r * scalar_r) to their default operand.

Cost is bounded by ``limits`` (operators executed, subroutine depth, points,
contours; kernels/glyf.py LIMIT_FIELDS): a subroutine tree that doubles at
every call is refused after that many operators, not after 2^depth. The
arithmetic operators (and, add, ifelse, ...) are refused as fontTools refuses
them (the glyph's status is OPERATOR + the operator, which kernels/glyf.py's
status_message names); a glyph that uses endchar's seac accent composition gets status 13 and is
drawn by the caller's fallback.
"""

import numpy as np

from ._jit import jit
from .glyf import OPERATOR, REFUSED_OPERATORS, _buffers, _end_glyph, _grow1, _grow2

__all__ = ["SEAC", "cff_outlines"]

#: Status of a glyph whose endchar composes an accented glyph (seac): drawn by fontTools instead.
SEAC = 13

_STACK = 513  # CFF2's maximum (CFF's is 48)

#: Escaped operators 12 x that fontTools refuses (and, or, not, abs, add, ..., index, roll).
_ARITH = np.zeros(256, np.bool_)
_ARITH[[op - 1200 for op in REFUSED_OPERATORS if op >= 1200]] = True


@jit
def _bias(n):
    return 107 if n < 1240 else 1131 if n < 33900 else 32768


@jit
def cff_outlines(
    cff, cs_off, gs_off, ls_off, ls_base, ls_count, fd_of, fd_vsindex, scalars, nregions, cff2, gids, limits
):
    """Outlines of ``gids``: (verbs, verb_off, points, point_off, status).

    cff: table bytes; cs_off: absolute charstring offsets (num_glyphs + 1); gs_off: global
    subrs (count + 1); ls_off: every font dict's local subrs concatenated, dict k's are
    ls_off[ls_base[k]:ls_base[k] + ls_count[k] + 1]; fd_of: font dict per glyph; fd_vsindex:
    each font dict's default vsindex; scalars (vsindexes, regions) and nregions: CFF2 blend
    region scalars at the location. limits: kernels.glyf.LIMIT_FIELDS order.
    """
    max_pts, max_cont, max_ops, max_depth = limits[0], limits[1], limits[4], limits[5]
    n = gids.size
    ng = cs_off.size - 1
    n_g = gs_off.size - 1
    verbs, pts, verb_off, point_off, status = _buffers(n)
    st = np.empty(_STACK + 1, np.float64)
    ret_pos = np.empty(max_depth + 1, np.int64)
    ret_end = np.empty(max_depth + 1, np.int64)
    gbias = _bias(n_g)
    nv = np.int64(0)  # not a literal 0: see kernels/_jit.py
    npt = np.int64(0)
    for gi in range(n):
        g = gids[gi]
        v0, p0 = nv, npt
        err = np.int64(0)
        if g < 0 or g >= ng:
            err = 12
        else:
            fd = fd_of[g]
            lbase, lcount = ls_base[fd], ls_count[fd]
            lbias = _bias(lcount)
            vsi = fd_vsindex[fd]
            pos, end = cs_off[g], cs_off[g + 1]
            if pos < 0 or end < pos or end > cff.size:
                err = 12
            sp = 0
            depth = 0
            ops = 0
            x = y = 0.0
            saw_move = False
            got_width = cff2
            hints = 0
            mask_bytes = 0
            ncont = 0
            while err == 0:
                if pos >= end:
                    if depth == 0:
                        break
                    depth -= 1
                    pos, end = ret_pos[depth], ret_end[depth]
                    continue
                b0 = np.int64(cff[pos])
                pos += 1
                if b0 >= 32 or b0 == 28:
                    if sp >= _STACK:
                        err = 12
                        break
                    if b0 <= 246 and b0 != 28:
                        st[sp] = b0 - 139
                    elif b0 == 28:
                        if pos + 2 > end:
                            err = 12
                            break
                        v = (np.int64(cff[pos]) << 8) | cff[pos + 1]
                        st[sp] = v - 65536 if v >= 32768 else v
                        pos += 2
                    elif b0 == 255:
                        if pos + 4 > end:
                            err = 12
                            break
                        v = (
                            (np.int64(cff[pos]) << 24)
                            | (np.int64(cff[pos + 1]) << 16)
                            | (np.int64(cff[pos + 2]) << 8)
                            | cff[pos + 3]
                        )
                        st[sp] = (v - (1 << 32) if v >= (1 << 31) else v) / 65536.0
                        pos += 4
                    else:
                        if pos >= end:
                            err = 12
                            break
                        b1 = np.int64(cff[pos])
                        pos += 1
                        st[sp] = (b0 - 247) * 256 + b1 + 108 if b0 <= 250 else -(b0 - 251) * 256 - b1 - 108
                    sp += 1
                    continue
                ops += 1
                if ops > max_ops:
                    err = 10
                    break
                op = b0
                if b0 == 12:
                    if pos >= end:
                        err = 12
                        break
                    op = 1200 + np.int64(cff[pos])
                    pos += 1
                # -- width: the first stack-clearing operator of a CFF glyph may carry one extra argument
                base = 0
                if not got_width and (
                    op == 1
                    or op == 3
                    or op == 18
                    or op == 23
                    or op == 19
                    or op == 20
                    or op == 21
                    or op == 22
                    or op == 4
                    or op == 14
                ):
                    if op == 19 or op == 20:
                        take = mask_bytes == 0  # hintmask counts hints (and the width) only the first time
                    else:
                        take = True
                    if take:
                        odd_means_width = not (op == 22 or op == 4)
                        if (sp % 2 == 1) == odd_means_width:
                            base = 1
                        got_width = True
                args = sp - base
                a0 = base
                if op == 1 or op == 3 or op == 18 or op == 23:  # stems
                    hints += args // 2
                    sp = 0
                elif op == 19 or op == 20:  # hintmask, cntrmask: count (and clear) only until the mask size is known
                    if mask_bytes == 0:
                        hints += args // 2
                        mask_bytes = (hints + 7) // 8
                        sp = 0
                    pos += mask_bytes
                elif op == 10 or op == 29:  # callsubr, callgsubr
                    if sp < 1:
                        err = 12
                        break
                    sp -= 1
                    k = np.int64(st[sp]) + (lbias if op == 10 else gbias)
                    cnt = lcount if op == 10 else n_g
                    if st[sp] != np.floor(st[sp]) or k < 0 or k >= cnt:
                        err = 12
                        break
                    if depth >= max_depth:
                        err = 11
                        break
                    ret_pos[depth], ret_end[depth] = pos, end
                    depth += 1
                    if op == 10:
                        pos, end = ls_off[lbase + k], ls_off[lbase + k + 1]
                    else:
                        pos, end = gs_off[k], gs_off[k + 1]
                    if pos < 0 or end < pos or end > cff.size:
                        err = 12
                        break
                elif op == 11:  # return: fontTools reads the subroutine to its end
                    pass
                elif op == 15 and cff2:  # vsindex
                    if sp < 1:
                        err = 12
                        break
                    sp -= 1
                    vsi = np.int64(st[sp])
                    if vsi < 0 or vsi >= nregions.size:
                        err = 12
                        break
                elif op == 16 and cff2:  # blend
                    if sp < 1 or vsi < 0 or vsi >= nregions.size:
                        err = 12
                        break
                    sp -= 1
                    nb = np.int64(st[sp])
                    nr = nregions[vsi]
                    need = nb * (nr + 1)
                    if nb < 0 or need > sp:
                        err = 12
                        break
                    ai = sp - need
                    ti = ai + nb
                    for j in range(nb):
                        d = 0.0
                        for r in range(nr):
                            d += st[ti + j * nr + r] * scalars[vsi, r]
                        st[ai + j] += d
                    sp = ai + nb
                elif op == 14:  # endchar
                    if saw_move:
                        verbs = _grow1(verbs, nv + 1)
                        verbs[nv] = 4
                        nv += 1
                        saw_move = False
                    if args == 4:
                        err = 13
                        break
                    if args != 0:
                        err = 12
                        break
                    sp = 0
                elif op == 21 or op == 22 or op == 4:  # moves
                    if saw_move:
                        verbs = _grow1(verbs, nv + 1)
                        verbs[nv] = 4
                        nv += 1
                    if (op == 21 and args < 2) or args < 1:  # fontTools takes the first one or two
                        err = 12
                        break
                    if op == 21:
                        x += st[a0]
                        y += st[a0 + 1]
                    elif op == 22:
                        x += st[a0]
                        y += 0
                    else:
                        x += 0
                        y += st[a0]
                    verbs, pts, nv, npt = _move(verbs, pts, nv, npt, x, y)
                    saw_move = True
                    ncont += 1
                    sp = 0
                elif (
                    op == 5
                    or op == 6
                    or op == 7
                    or op == 8
                    or op == 24
                    or op == 25
                    or op == 26
                    or op == 27
                    or op == 30
                    or op == 31
                    or op == 1234
                    or op == 1235
                    or op == 1236
                    or op == 1237
                ):
                    # -- lines and curves: relative steps (dx, dy) into a small program first
                    nargs = sp
                    # Check argument counts as fontTools' unpacking does.
                    ok = True
                    if op == 5:
                        ok = nargs % 2 == 0
                    elif op == 8:
                        ok = nargs % 6 == 0
                    elif op == 24:
                        ok = nargs >= 2 and (nargs - 2) % 6 == 0
                    elif op == 25:
                        ok = nargs >= 6 and (nargs - 6) % 2 == 0
                    elif op == 26 or op == 27:
                        ok = (nargs - (nargs % 2)) % 4 == 0
                    elif op == 30 or op == 31:
                        r = nargs
                        while r > 0:
                            if r < 4:
                                ok = False
                                break
                            r -= 4
                            if r == 1:
                                r = 0
                    elif op == 1234:
                        ok = nargs == 7
                    elif op == 1235:
                        ok = nargs == 13
                    elif op == 1236:
                        ok = nargs == 9
                    elif op == 1237:
                        ok = nargs == 11
                    if not ok:
                        err = 12
                        break
                    if nargs == 0:  # draws nothing (and starts no contour)
                        continue
                    if not saw_move:  # a segment before any move starts a contour at the current point
                        verbs, pts, nv, npt = _move(verbs, pts, nv, npt, x, y)
                        saw_move = True
                        ncont += 1
                    verbs = _grow1(verbs, nv + nargs + 2)
                    pts = _grow2(pts, npt + 2 * nargs + 6)
                    if op == 5:
                        for i in range(0, nargs, 2):
                            x, y, nv, npt = _line(st[i], st[i + 1], x, y, verbs, nv, pts, npt)
                    elif op == 6 or op == 7:
                        horiz = op == 6
                        for i in range(nargs):
                            if horiz:
                                x, y, nv, npt = _line(st[i], 0.0, x, y, verbs, nv, pts, npt)
                            else:
                                x, y, nv, npt = _line(0.0, st[i], x, y, verbs, nv, pts, npt)
                            horiz = not horiz
                    else:
                        # every curve op as a list of 6-tuples in a scratch area at the stack's top
                        i = 0
                        if op == 8 or op == 24:
                            last = nargs if op == 8 else nargs - 2
                            while i < last:
                                x, y, nv, npt = _curve(
                                    st[i],
                                    st[i + 1],
                                    st[i + 2],
                                    st[i + 3],
                                    st[i + 4],
                                    st[i + 5],
                                    x,
                                    y,
                                    verbs,
                                    nv,
                                    pts,
                                    npt,
                                )
                                i += 6
                            if op == 24:
                                x, y, nv, npt = _line(st[i], st[i + 1], x, y, verbs, nv, pts, npt)
                        elif op == 25:
                            while i < nargs - 6:
                                x, y, nv, npt = _line(st[i], st[i + 1], x, y, verbs, nv, pts, npt)
                                i += 2
                            x, y, nv, npt = _curve(
                                st[i], st[i + 1], st[i + 2], st[i + 3], st[i + 4], st[i + 5], x, y, verbs, nv, pts, npt
                            )
                        elif op == 26 or op == 27:
                            d1 = 0.0
                            if nargs % 2:
                                d1 = st[0]
                                i = 1
                            first = True
                            while i < nargs:
                                if op == 26:  # dx1? {dya dxb dyb dyc}+
                                    x, y, nv, npt = _curve(
                                        d1 if first and nargs % 2 else 0.0,
                                        st[i],
                                        st[i + 1],
                                        st[i + 2],
                                        0.0,
                                        st[i + 3],
                                        x,
                                        y,
                                        verbs,
                                        nv,
                                        pts,
                                        npt,
                                    )
                                else:  # dy1? {dxa dxb dyb dxc}+
                                    x, y, nv, npt = _curve(
                                        st[i],
                                        d1 if first and nargs % 2 else 0.0,
                                        st[i + 1],
                                        st[i + 2],
                                        st[i + 3],
                                        0.0,
                                        x,
                                        y,
                                        verbs,
                                        nv,
                                        pts,
                                        npt,
                                    )
                                first = False
                                i += 4
                        elif op == 30 or op == 31:
                            vert = op == 30
                            while i < nargs:
                                last_one = nargs - (i + 4) == 1
                                e = st[i + 4] if last_one else 0.0
                                if vert:  # dya dxb dyb dxc (dyc)
                                    x, y, nv, npt = _curve(
                                        0.0, st[i], st[i + 1], st[i + 2], st[i + 3], e, x, y, verbs, nv, pts, npt
                                    )
                                else:  # dxa dxb dyb dyc (dxc)
                                    x, y, nv, npt = _curve(
                                        st[i], 0.0, st[i + 1], st[i + 2], e, st[i + 3], x, y, verbs, nv, pts, npt
                                    )
                                i += 5 if last_one else 4
                                vert = not vert
                        elif op == 1234:  # hflex: dx1 dx2 dy2 dx3 dx4 dx5 dx6
                            x, y, nv, npt = _curve(st[0], 0.0, st[1], st[2], st[3], 0.0, x, y, verbs, nv, pts, npt)
                            x, y, nv, npt = _curve(st[4], 0.0, st[5], -st[2], st[6], 0.0, x, y, verbs, nv, pts, npt)
                        elif op == 1235:  # flex
                            x, y, nv, npt = _curve(st[0], st[1], st[2], st[3], st[4], st[5], x, y, verbs, nv, pts, npt)
                            x, y, nv, npt = _curve(
                                st[6], st[7], st[8], st[9], st[10], st[11], x, y, verbs, nv, pts, npt
                            )
                        elif op == 1236:  # hflex1: dx1 dy1 dx2 dy2 dx3 dx4 dx5 dy5 dx6
                            dy6 = -(st[1] + st[3] + 0 + 0 + st[7])
                            x, y, nv, npt = _curve(st[0], st[1], st[2], st[3], st[4], 0.0, x, y, verbs, nv, pts, npt)
                            x, y, nv, npt = _curve(st[5], 0.0, st[6], st[7], st[8], dy6, x, y, verbs, nv, pts, npt)
                        else:  # flex1
                            dx = st[0] + st[2] + st[4] + st[6] + st[8]
                            dy = st[1] + st[3] + st[5] + st[7] + st[9]
                            if abs(dx) > abs(dy):
                                dx6, dy6 = st[10], -dy
                            else:
                                dx6, dy6 = -dx, st[10]
                            x, y, nv, npt = _curve(st[0], st[1], st[2], st[3], st[4], st[5], x, y, verbs, nv, pts, npt)
                            x, y, nv, npt = _curve(st[6], st[7], st[8], st[9], dx6, dy6, x, y, verbs, nv, pts, npt)
                    sp = 0
                elif (op >= 1200 and _ARITH[op - 1200]) or op == 15 or op == 16:
                    # arithmetic and storage operators (refused, as fontTools refuses them), or CFF2's vsindex or
                    # blend in a CFF1 charstring: the status names the operator (kernels/glyf.py OPERATOR)
                    err = OPERATOR + op
                    break
                else:  # reserved operators clear the stack (fontTools: no handler -> popall)
                    sp = 0
                if npt - p0 > max_pts:
                    err = 2
                elif ncont > max_cont:
                    err = 3
            if err == 0 and saw_move:
                verbs = _grow1(verbs, nv + 1)
                verbs[nv] = 4
                nv += 1
        nv, npt = _end_glyph(err, gi, nv, npt, v0, p0, status, verb_off, point_off)
    return verbs[:nv].copy(), verb_off, pts[:npt].copy(), point_off, status


@jit
def _move(verbs, pts, nv, npt, x, y):
    """A MOVE to (x, y), growing the buffers: returns (verbs, pts, nv, npt)."""
    verbs = _grow1(verbs, nv + 1)
    pts = _grow2(pts, npt + 1)
    verbs[nv] = 0
    pts[npt, 0], pts[npt, 1] = x, y
    return verbs, pts, nv + 1, npt + 1


@jit
def _line(dx, dy, x, y, verbs, nv, pts, npt):
    """One relative line (capacity reserved by the caller): returns the new (x, y, nv, npt)."""
    x += dx
    y += dy
    verbs[nv] = 1
    pts[npt, 0], pts[npt, 1] = x, y
    return x, y, nv + 1, npt + 1


@jit
def _curve(dxa, dya, dxb, dyb, dxc, dyc, x, y, verbs, nv, pts, npt):
    """One relative curve (capacity reserved by the caller): returns the new (x, y, nv, npt)."""
    x += dxa
    y += dya
    pts[npt, 0], pts[npt, 1] = x, y
    x += dxb
    y += dyb
    pts[npt + 1, 0], pts[npt + 1, 1] = x, y
    x += dxc
    y += dyc
    pts[npt + 2, 0], pts[npt + 2, 1] = x, y
    verbs[nv] = 3
    return x, y, nv + 1, npt + 3
