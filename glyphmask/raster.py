"""Rasterization front end: validate paths and arguments, allocate, call the fill and area kernels."""

from __future__ import annotations

import struct
import threading
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, DTypeLike

from . import check, config, parallel
from .flatten import flatten_batch
from .kernels.area import area_coverage
from .kernels.fill import IWORK_HEAD, fill_nonzero, fill_paths, lane_offsets
from .path import CLOSE, IDENTITY, MOVE, VERB_POINTS, Path, _check_matrix, as_path
from .samples import check_samples, pattern

__all__ = ["FILL_RULES", "QUALITIES", "coverage", "fill", "fill_batch", "fill_masks", "fill_packed", "fill_packed_into"]

FILL_RULES = ("nonzero", "evenodd")
_MAX_SIDE = config.MAX_CANVAS_SIDE
QUALITIES = ("mask16", "mask64", "area")


def _check_size(width: object, height: object) -> tuple[int, int]:
    if type(width) is int and type(height) is int and 1 <= width <= _MAX_SIDE and 1 <= height <= _MAX_SIDE:
        return width, height
    return check.integer(width, "width", 1, _MAX_SIDE), check.integer(height, "height", 1, _MAX_SIDE)


def _check_sizes(sizes: Any) -> tuple[np.ndarray, np.ndarray]:
    """(widths, heights) int64 arrays; a bad entry gets _check_size's message."""
    if isinstance(sizes, np.ndarray) and sizes.dtype.kind in "iu" and sizes.ndim == 2 and sizes.shape[1] == 2:
        a = sizes.astype(np.int64)
        if ((a >= 1) & (a <= _MAX_SIDE)).all():
            return np.ascontiguousarray(a[:, 0]), np.ascontiguousarray(a[:, 1])
    try:
        a = np.asarray(sizes, dtype=np.int64).reshape(-1, 2)
        ok = len(a) == len(sizes) and all(type(v) is int or isinstance(v, np.integer) for wh in sizes for v in wh)
    except (TypeError, ValueError):
        ok = False
    if ok and ((a >= 1) & (a <= config.MAX_CANVAS_SIDE)).all():
        return np.ascontiguousarray(a[:, 0]), np.ascontiguousarray(a[:, 1])
    for wh in sizes:
        _check_size(*wh)  # raises for the first bad one
    check.fail("sizes", sizes, "(width, height) pairs")


def _check_points(points: np.ndarray, point_off: np.ndarray, mats: np.ndarray) -> None:
    """Raise ValueError naming the first non-finite or out-of-range point (before or after its matrix).

    Vectorised over all paths of a batch: glyph batches validate in one pass.
    """
    if not len(points):
        return
    counts = np.diff(point_off)
    m = np.repeat(mats, counts, axis=0)
    x, y = points[:, 0], points[:, 1]
    with np.errstate(over="ignore", invalid="ignore"):
        tx = m[:, 0] * x + m[:, 2] * y + m[:, 4]
        ty = m[:, 1] * x + m[:, 3] * y + m[:, 5]
        ok = (np.abs(tx) <= config.MAX_COORDINATE) & (np.abs(ty) <= config.MAX_COORDINATE)
    if ok.all():
        return
    i = int(np.argmin(ok))
    g = int(np.searchsorted(point_off, i, side="right") - 1)
    where, k = ("path" if len(point_off) == 2 else f"paths[{g}]"), i - point_off[g]
    if not np.isfinite(points[i]).all():
        check.fail(
            where, None, "finite coordinates", got=f"point {k} at ({float(points[i, 0])!r}, {float(points[i, 1])!r})"
        )
    check.fail(
        where,
        None,
        f"coordinates within +-{config.MAX_COORDINATE:g} after the transform",
        got=f"point {k} mapped to ({float(tx[i])!r}, {float(ty[i])!r})",
    )


def _check_transforms(transforms: Sequence | np.ndarray | None, n: int) -> np.ndarray:
    """Float64 (n, 6) affine matrices; None means identity for all (or, as an entry, for that path)."""
    if transforms is None:
        return np.tile(np.array(IDENTITY), (n, 1))
    try:
        mats = np.array(transforms, dtype=np.float64).reshape(n, 6)
        ok = bool(np.isfinite(mats).all())
    except (TypeError, ValueError):
        ok = False
    if not ok:
        mats = np.array([_check_matrix(IDENTITY if t is None else t) for t in transforms], np.float64).reshape(n, 6)
    return mats


def _check_packed(
    verbs: ArrayLike, verb_off: ArrayLike, points: ArrayLike, point_off: ArrayLike, n: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Contiguous typed copies (or views) of packed outlines, checked for consistency with each other.

    Each path g is verbs[verb_off[g]:verb_off[g + 1]] with its points
    points[point_off[g]:point_off[g + 1]]; the checks are Path's (verb codes,
    point counts, a leading MOVE), so the kernels never index out of range.
    """
    verbs = np.ascontiguousarray(verbs).reshape(-1)
    if verbs.dtype != np.uint8:
        if verbs.size and not (np.issubdtype(verbs.dtype, np.integer) and 0 <= verbs.min() and verbs.max() <= CLOSE):
            raise ValueError(f"verbs: got {verbs.dtype} values {verbs[:8].tolist()!r:.60}, expected codes 0..4")
        verbs = verbs.astype(np.uint8)
    points = np.ascontiguousarray(points, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 2:
        raise ValueError(f"points: got shape {points.shape}, expected (P, 2)")
    offs = []
    for name, off, total in (("verb_off", verb_off, verbs.size), ("point_off", point_off, len(points))):
        a = np.asarray(off)
        if a.shape != (n + 1,) or not np.issubdtype(a.dtype, np.integer):
            raise ValueError(
                f"{name}: got {a.dtype} shape {a.shape}, expected {n + 1} integer offsets (one per path + 1)"
            )
        a = np.ascontiguousarray(a, dtype=np.int64)
        if a[0] != 0 or a[-1] != total or (n and (np.diff(a) < 0).any()):
            check.fail(name, a.tolist(), f"non-decreasing offsets from 0 to {total}")
        offs.append(a)
    verb_off, point_off = offs
    if verbs.size and int(verbs.max()) > CLOSE:
        raise ValueError(f"verbs: got code {int(verbs.max())}, expected 0..4 (MOVE LINE QUAD CUBIC CLOSE)")
    need = np.zeros(verbs.size + 1, np.int64)
    np.cumsum(VERB_POINTS[verbs], out=need[1:])
    need = np.diff(need[verb_off])
    have = np.diff(point_off)
    starts = verb_off[:-1] < verb_off[1:]
    first = verbs[np.minimum(verb_off[:-1], max(verbs.size - 1, 0))] if verbs.size else np.zeros(n, np.uint8)
    bad = (need != have) | (starts & (first != MOVE))
    if bad.any():
        g = int(np.argmax(bad))
        if starts[g] and first[g] != MOVE:
            check.fail(
                "verbs", None, "MOVE (0) first in every path", got=f"path {g} starting with code {int(first[g])}"
            )
        check.fail("points", None, f"the {int(need[g])} points its verbs need", got=f"{int(have[g])} for path {g}")
    return verbs, verb_off, points, point_off


def _flatten_checked(
    verbs: np.ndarray, verb_off: np.ndarray, points: np.ndarray, point_off: np.ndarray, mats: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    _check_points(points, point_off, mats)
    return flatten_batch(verbs, verb_off, points, point_off, mats)


def _pack(paths: Sequence) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Concatenated verbs, points and their offsets of many paths (any form as_path takes)."""
    ps = [p if type(p) is Path else as_path(p) for p in paths]
    n = len(ps)
    if not n:
        return np.zeros(0, np.uint8), np.zeros(1, np.int64), np.zeros((0, 2)), np.zeros(1, np.int64)
    vs = [p.verbs for p in ps]
    pts = [p.points for p in ps]
    verb_off = np.zeros(n + 1, np.int64)
    point_off = np.zeros(n + 1, np.int64)
    np.cumsum(np.fromiter(map(len, vs), np.int64, n), out=verb_off[1:])
    np.cumsum(np.fromiter(map(len, pts), np.int64, n), out=point_off[1:])
    return np.concatenate(vs), verb_off, np.concatenate(pts), point_off


def _flatten_many(paths: Sequence, transforms: Sequence | None) -> tuple[np.ndarray, np.ndarray]:
    """Validate and flatten many paths: (segments (M, 4), offsets (G + 1,))."""
    verbs, verb_off, points, point_off = _pack(paths)
    return _flatten_checked(verbs, verb_off, points, point_off, _check_transforms(transforms, len(paths)))


def _area(segs: np.ndarray, seg_off: np.ndarray, widths: np.ndarray, heights: np.ndarray, evenodd: bool) -> list:
    out_off = np.zeros(len(widths) + 1, np.int64)
    out_off[1:] = np.cumsum(widths * heights)
    flat = np.zeros(out_off[-1], np.float32)
    area_coverage(segs, seg_off, heights, widths, out_off, flat, evenodd)
    return [
        flat[out_off[g] : out_off[g + 1]].reshape(h, w)
        for g, (w, h) in enumerate(zip(widths.tolist(), heights.tolist()))
    ]


class _Scratch:
    """One thread's work arrays of the fused kernel, grown on demand and kept while small (see _thread_scratch).

    Allocated zeroed; the kernel leaves the winding deltas zero again after every shape.
    """

    __slots__ = ("arrays", "fits", "geo1", "mat1", "one", "work")

    #: Bytes of scratch a thread keeps between calls; larger work arrays are dropped after the call.
    KEEP_BYTES = 1 << 20

    def __init__(self) -> None:
        self.arrays: dict[str, np.ndarray] = {"segs": np.zeros((4096, 4))}
        self.work: tuple = ()  # for_shapes' arrays while self.fits says they serve
        self.fits = (-1, -1, -1, -1)
        # One path (fill_masks): the kernel's geo and matrix, views of one buffer that one _ONE.pack_into
        # writes: ((0, verbs), (0, points), (0, pixels), (width, 0), (height, 0)) int64, the matrix float64.
        one = np.zeros(_ONE.size, np.uint8)
        self.one = one.data  # a memoryview: a Buffer to the type checker (numpy arrays are one on 3.12+)
        self.geo1 = one[:80].view(np.int64).reshape(5, 2)
        self.mat1 = one[80:].view(np.float64).reshape(1, 6)

    def get(self, name: str, size: int, dtype: DTypeLike, shape_tail: tuple = ()) -> np.ndarray:
        a = self.arrays.get(name)
        if a is None or a.shape[0] < size or a.dtype != dtype:
            a = np.zeros((max(size, 2 * (0 if a is None else a.shape[0])), *shape_tail), dtype)
            if a.nbytes <= self.KEEP_BYTES:
                self.arrays[name] = a
        return a

    def for_shapes(self, hmax: int, wmax: int, pxmax: int, samples: int, evenodd: bool) -> tuple:
        """The kernel's (delta, iwork) for shapes up to hmax rows, wmax columns and pxmax pixels."""
        fh, fw, fs, fe = self.fits
        if hmax <= fh and 4 * pxmax <= fw and samples == fs and evenodd >= fe:  # words <= 4 * pxmax
            return self.work
        words = 4 if evenodd else min(4 * pxmax, max(4 * wmax, _DELTA_WORDS[samples]))
        if hmax <= fh and words <= fw and samples == fs and evenodd >= fe:
            return self.work
        self.fits = (-1, -1, -1, -1)  # the kept iwork's row count is rewritten below
        iwork = self.get("iwork", IWORK_HEAD + hmax * (2 + samples) + 1, np.int64)
        # Rows it serves at this sample count (a kept iwork may be longer than asked): rmin, rmax and the counts.
        rows = (len(iwork) - IWORK_HEAD - 1) // (2 + samples)
        iwork[3] = rows
        work = (self.get(f"delta{samples}", words, pattern(samples).dtype), iwork)
        if work[0] is self.arrays.get(f"delta{samples}") and iwork is self.arrays.get("iwork"):
            self.work, self.fits = work, (rows, len(work[0]), samples, evenodd)
        return work


#: fill_masks' per-call integers and matrix, packed in one call (pad bytes write the offsets' zeros).
_ONE = struct.Struct("=8xq8xq8xqq8xq8x6d")
_tls = threading.local()


def _thread_scratch() -> _Scratch:
    """This thread's _Scratch (a plain object kept in a thread-local: its attributes cost no per-thread lookup)."""
    try:
        return _tls.scratch
    except AttributeError:
        sc = _tls.scratch = _Scratch()
        return sc


#: Winding-delta words (4 per pixel) the non-zero fill keeps at once: as many bytes as the old counters.
_DELTA_BYTES = 4 * config.NONZERO_COUNTERS
_DELTA_WORDS = {n: _DELTA_BYTES // (n // 8) for n in config.SAMPLE_COUNTS}
_TOL, _MAX_SEG, _MAX_COORD = config.FLATTEN_TOLERANCE, config.MAX_CURVE_SEGMENTS, config.MAX_COORDINATE
#: The fused kernel's per-call constants, per (sample count, even-odd): the pattern's tables and limits.
_CONSTS = {
    (n, eo): (
        pattern(n).sub_bit,
        lane_offsets(pattern(n).sub_xoff),
        pattern(n).sub_prefix,
        eo,
        _TOL,
        _MAX_SEG,
        _MAX_COORD,
    )
    for n in config.SAMPLE_COUNTS
    for eo in (False, True)
}


def _run(
    verbs: np.ndarray,
    verb_off: np.ndarray,
    points: np.ndarray,
    point_off: np.ndarray,
    mats: np.ndarray,
    widths: np.ndarray,
    heights: np.ndarray,
    out_off: np.ndarray,
    flat: np.ndarray,
    evenodd: bool,
    samples: int,
    hmax: int,
    wmax: int,
    pxmax: int,
    transforms: Sequence | np.ndarray | None,
    lo: int = 0,
    hi: int = -1,
) -> None:
    """The fused kernel over paths [lo, hi) (hi -1: all), handling what it hands back (errors, more scratch,
    the bound). Every argument is the whole batch's: the kernel gets views of the range."""
    sc = _thread_scratch()
    work = sc.for_shapes(hmax, wmax, pxmax, samples, evenodd)
    if hi < 0:
        lo, hi = 0, widths.size
    n = hi - lo
    geo = np.empty((5, n + 1), np.int64)
    geo[0], geo[1], geo[2] = verb_off[lo : hi + 1], point_off[lo : hi + 1], out_off[lo : hi + 1]
    geo[3, :n], geo[4, :n] = widths[lo:hi], heights[lo:hi]
    geo[3:, n] = 0
    k = (verbs, points, geo, mats[lo:hi], flat, *_CONSTS[samples, evenodd])
    segs = sc.arrays["segs"]
    info, g = work[-1], 0
    while True:
        fill_paths(*k, g, segs, *work)
        status, g = int(info[0]), int(info[1])
        if status == 0:
            return
        if status == 1:
            _check_points(points, point_off, mats)  # raises, naming the point
            raise AssertionError("fill_paths reported a bad point that _check_points accepts")
        if status == 4:
            _check_matrix(transforms[lo + g] if transforms is not None else mats[lo + g])  # raises
            raise AssertionError("fill_paths reported a bad matrix that _check_matrix accepts")
        if status == 2:
            segs = sc.get("segs", int(info[2]), np.float64, (4,))
            continue
        # status 3: a non-zero shape with more than WIND_LIMIT edges on a sample row: today's counters.
        local, g = g, lo + g
        one = slice(g, g + 1)
        s, so = flatten_batch(
            verbs[verb_off[g] : verb_off[g + 1]],
            np.array([0, verb_off[g + 1] - verb_off[g]]),
            points[point_off[g] : point_off[g + 1]],
            np.array([0, point_off[g + 1] - point_off[g]]),
            mats[one],
        )
        pat = pattern(samples)
        fill_nonzero(
            s,
            so,
            heights[one],
            widths[one],
            np.zeros(1, np.int64),
            flat[out_off[g] : out_off[g + 1]],
            pat.sub_bit,
            pat.sub_xoff,
        )
        g = local + 1


def _run_batch(
    verbs: np.ndarray,
    verb_off: np.ndarray,
    points: np.ndarray,
    point_off: np.ndarray,
    mats: np.ndarray,
    widths: np.ndarray,
    heights: np.ndarray,
    out_off: np.ndarray,
    flat: np.ndarray,
    evenodd: bool,
    samples: int,
    transforms: Sequence | np.ndarray | None,
    threads: int | None,
) -> None:
    """_run over a batch of at least one path, split into ranges of about equal pixels run on several cores
    when the batch is big enough to gain (config.PARALLEL_FILL_WORK sample-pixels a thread): the paths'
    masks are disjoint ranges of ``flat`` and each range is filled exactly as alone, so the result is the
    same bit for bit on any number of threads."""
    px = widths * heights
    args = (verbs, verb_off, points, point_off, mats, widths, heights, out_off, flat, evenodd, samples)
    want = parallel.plan(threads, float(out_off[-1] - out_off[0]) * samples, config.PARALLEL_FILL_WORK)
    if want == 1 or widths.size == 1:
        _run(*args, int(heights.max()), int(widths.max()), int(px.max()), transforms)
        return

    def part(lo: int, hi: int) -> None:
        h, w, p = int(heights[lo:hi].max()), int(widths[lo:hi].max()), int(px[lo:hi].max())
        _run(*args, h, w, p, transforms, lo, hi)

    parallel.run_parts(want, lambda k: parallel.split_even(px, k), part)


def _masks(
    verbs: np.ndarray,
    verb_off: np.ndarray,
    points: np.ndarray,
    point_off: np.ndarray,
    mats: np.ndarray,
    widths: np.ndarray,
    heights: np.ndarray,
    evenodd: bool,
    samples: int,
    transforms: Sequence | np.ndarray | None = None,
    threads: int | None = None,
) -> list:
    """Masks of checked packed paths: one fused numba call (validate, flatten, fill) per batch (or per part)."""
    n = widths.size
    out_off = np.zeros(n + 1, np.int64)
    np.cumsum(widths * heights, out=out_off[1:])
    flat: np.ndarray = np.zeros(int(out_off[-1]), pattern(samples).dtype)
    if n:
        _run_batch(
            verbs, verb_off, points, point_off, mats, widths, heights, out_off, flat, evenodd, samples, transforms,
            threads,
        )  # fmt: skip
    return [
        flat[a:b].reshape(h, w)
        for a, b, w, h in zip(out_off[:-1].tolist(), out_off[1:].tolist(), widths.tolist(), heights.tolist())
    ]


def fill_packed_into(
    verbs: np.ndarray,
    verb_off: np.ndarray,
    points: np.ndarray,
    point_off: np.ndarray,
    widths: np.ndarray,
    heights: np.ndarray,
    mats: np.ndarray,
    out_off: np.ndarray,
    out: np.ndarray,
    samples: int,
    threads: int | None = None,
) -> None:
    """fill_packed (non-zero) writing path g's masks into ``out[out_off[g] : out_off[g + 1]]`` (widths[g] *
    heights[g] words, zeros beforehand): one fused kernel call into a caller's storage (the glyph cache's),
    no array per path; a big batch on every core (``threads`` as fill_packed's).

    The outlines are trusted (a Font's glyph_outlines: consistent by construction); ``widths``, ``heights``
    and ``out_off`` are int64 arrays, ``mats`` float64 (n, 6). Sizes are checked as fill_packed checks them,
    points and matrices by the kernel.
    """
    if not widths.size:
        return
    wmax, hmax = int(widths.max()), int(heights.max())
    if wmax > _MAX_SIDE or hmax > _MAX_SIDE or widths.min() < 1 or heights.min() < 1:
        _check_sizes(np.stack([widths, heights], axis=1))  # raises, naming the size
    _run_batch(verbs, verb_off, points, point_off, mats, widths, heights, out_off, out, False, samples, None, threads)


def _mask(
    path: Path, width: int, height: int, transform: Sequence[float] | np.ndarray | None, evenodd: bool, samples: int
) -> np.ndarray:
    """One path's masks: the fused kernel with offsets, size and matrix packed into per-thread arrays (the
    batch machinery, _run, only where the kernel hands something back)."""
    sc = _thread_scratch()
    px = width * height
    try:
        if transform is None:
            _ONE.pack_into(
                sc.one, 0, path.verbs.size, len(path.points), px, width, height, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0
            )
        elif isinstance(transform, str):
            raise TypeError
        else:
            _ONE.pack_into(sc.one, 0, path.verbs.size, len(path.points), px, width, height, *transform)
    except (TypeError, struct.error):  # not six numbers; finiteness is checked in the kernel
        m = _check_matrix(transform)  # raises for what it cannot take
        _ONE.pack_into(sc.one, 0, path.verbs.size, len(path.points), px, width, height, *m)
    flat = np.zeros(px, np.uint16 if samples == 16 else np.uint64)
    work = sc.for_shapes(height, width, px, samples, evenodd)
    geo = sc.geo1
    fill_paths(path.verbs, path.points, geo, sc.mat1, flat, *_CONSTS[samples, evenodd], 0, sc.arrays["segs"], *work)
    if work[-1][0]:  # a status: run it again through _run, which handles it (the kernel wrote nothing yet)
        args = (path.verbs, geo[0], path.points, geo[1], sc.mat1, geo[3, :1], geo[4, :1], geo[2], flat)
        _run(*args, evenodd, samples, height, width, px, (transform,))
    return flat.reshape(height, width)


def fill_packed(
    verbs: ArrayLike,
    verb_off: ArrayLike,
    points: ArrayLike,
    point_off: ArrayLike,
    sizes: Any,
    transforms: Sequence | np.ndarray | None,
    *,
    fill_rule: str = "nonzero",
    samples: int = 16,
    threads: int | None = None,
) -> list[np.ndarray]:
    """Sample masks of many packed outlines in one call (the glyph cache's entry; no Path objects).

    Path g is verbs[verb_off[g]:verb_off[g + 1]] (uint8, MOVE=0 LINE=1 QUAD=2
    CUBIC=3 CLOSE=4) with points[point_off[g]:point_off[g + 1]] (float64
    (P, 2)); ``sizes`` is (n, 2) ints (width, height) and ``transforms``
    float64 (n, 6) affine (a, b, c, d, e, f) or None. Returns one (height,
    width) mask array per path: uint16 (16 samples) or uint64 (64), as
    ``fill_masks`` would. ``threads``: as ``fill_batch``'s.

    >>> m = fill_packed([0, 1, 1, 4], [0, 4], [(0, 0), (2, 0), (0, 2)], [0, 3], [(2, 2)], None)
    >>> m[0].tolist()
    [[65535, 383], [383, 0]]
    """
    check.choice(fill_rule, "fill_rule", FILL_RULES)
    check_samples(samples)
    threads = parallel.check_threads(threads)
    n = len(sizes)
    widths, heights = _check_sizes(sizes)
    mats = _check_transforms(transforms, n) if transforms is None or len(transforms) == n else None
    if mats is None:
        # (transforms is not None here: None always gives mats)
        check.fail("transforms", transforms, f"one per path ({n})", got=str(len(transforms)))  # type: ignore[arg-type]
    packed = _check_packed(verbs, verb_off, points, point_off, n)
    return _masks(*packed, mats, widths, heights, fill_rule == "evenodd", samples, None, threads)


def fill_batch(
    paths: Sequence,
    sizes: Sequence[tuple[int, int]],
    *,
    transforms: Sequence | None = None,
    fill_rule: str = "nonzero",
    quality: str = "mask16",
    threads: int | None = None,
) -> list[np.ndarray]:
    """Rasterize many paths in one kernel call (the glyph cache and benchmarks use this).

    ``sizes`` holds one (width, height) per path. Returns, per path, masks
    (quality "mask16"/"mask64": uint16/uint64 (height, width)) or float32
    coverage (quality "area").

    ``threads``: None fills a batch with enough work (config.PARALLEL_FILL_WORK per thread) on every core
    and a small one on the caller's thread; n uses at most n threads (1: never another). The masks are the
    same bit for bit on any number of threads. The "area" quality runs on one thread.

    >>> [m.shape for m in fill_batch(["M0 0 H4 V4 Z", "M1 1 H2 V3 Z"], [(4, 4), (3, 3)])]
    [(4, 4), (3, 3)]
    """
    check.choice(fill_rule, "fill_rule", FILL_RULES)
    check.choice(quality, "quality", QUALITIES)
    if len(sizes) != len(paths) or (transforms is not None and len(transforms) != len(paths)):
        check.fail(
            "sizes/transforms",
            sizes,
            f"one per path ({len(paths)})",
            got=f"{len(sizes)}/{'none' if transforms is None else len(transforms)}",
        )
    threads = parallel.check_threads(threads)
    if len(paths) == 1 and quality != "area":  # one path: fill_masks' entry, when its checks say the same
        wh, t = sizes[0], None if transforms is None else transforms[0]
        if type(wh) is tuple and len(wh) == 2 and type(wh[0]) is int and type(wh[1]) is int:
            if t is None or (type(t) is tuple and len(t) == 6):
                p = paths[0]
                w, h = _check_size(*wh)
                samples = 16 if quality == "mask16" else 64
                return [_mask(p if type(p) is Path else as_path(p), w, h, t, fill_rule == "evenodd", samples)]
    widths, heights = _check_sizes(sizes)
    mats = _check_transforms(transforms, len(paths))
    if quality != "area":
        samples = 16 if quality == "mask16" else 64
        return _masks(*_pack(paths), mats, widths, heights, fill_rule == "evenodd", samples, transforms, threads)
    segs, seg_off = _flatten_checked(*_pack(paths), mats)
    return _area(segs, seg_off, widths, heights, fill_rule == "evenodd")


def fill_masks(
    path: Path | str | Sequence,
    width: int,
    height: int,
    *,
    fill_rule: str = "nonzero",
    samples: int = 16,
    transform: Sequence[float] | np.ndarray | None = None,
) -> np.ndarray:
    """Sample masks of ``path`` on a width x height canvas: (height, width) uint16 (16) or uint64 (64).

    Bit b of pixel (i, j) is set exactly when the sample point (j + x_b, i + y_b)
    (see ``sample_positions``) is inside the path under ``fill_rule``. A sample
    exactly on an edge belongs to the side on its right (+x), and to the side
    below a horizontal edge, so two paths sharing an edge never both claim it.

    >>> fill_masks("M0 0 H1 V1 H0 Z", 2, 1).tolist()
    [[65535, 0]]
    """
    samples = check_samples(samples)
    evenodd = fill_rule == "evenodd"
    if not evenodd and fill_rule != "nonzero":
        check.choice(fill_rule, "fill_rule", FILL_RULES)
    width, height = _check_size(width, height)
    return _mask(path if type(path) is Path else as_path(path), width, height, transform, evenodd, samples)


def coverage(masks: np.ndarray) -> np.ndarray:
    """Coverage in [0, 1] (float32): popcount / samples, where uint16 masks hold 16 samples, uint64 64.

    >>> coverage(np.array([[0xFFFF, 0x00F0]], np.uint16)).tolist()
    [[1.0, 0.25]]
    """
    masks = np.asarray(masks)
    scale = _PER_SAMPLE.get(masks.dtype)
    if scale is None:
        raise ValueError(f"masks: got dtype {masks.dtype}, expected uint16 (16 samples) or uint64 (64 samples)")
    return np.multiply(np.bitwise_count(masks), scale, dtype=np.float32)


#: coverage's scale per mask dtype: 1 / samples, float32.
_PER_SAMPLE = {np.dtype(np.uint16): np.float32(1.0 / 16), np.dtype(np.uint64): np.float32(1.0 / 64)}


def fill(
    path: Path | str | Sequence,
    width: int,
    height: int,
    *,
    fill_rule: str = "nonzero",
    quality: str = "mask16",
    transform: Sequence[float] | np.ndarray | None = None,
) -> np.ndarray:
    """Alpha coverage (height, width) float32 in [0, 1]; quality "mask16", "mask64" or "area" (exact area).

    >>> fill("M0 0 H2 V1 H0 Z", 4, 1, quality="area").tolist()
    [[1.0, 1.0, 0.0, 0.0]]
    """
    check.choice(quality, "quality", QUALITIES)
    if quality == "area":
        return fill_batch([path], [(width, height)], transforms=[transform], fill_rule=fill_rule, quality=quality)[0]
    return coverage(
        fill_masks(
            path, width, height, fill_rule=fill_rule, samples=16 if quality == "mask16" else 64, transform=transform
        )
    )
