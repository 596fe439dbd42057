"""Glyph stroking: packed outlines -> masks of the outline swept by a disc (Pillow's stroke_width), OR the fill.

A stroked glyph of width w is its fill grown by w px in every direction with
round joins: the union of the glyph's fill and of its flattened outline's
segments swept by a disc of radius w. Each segment's sweep is a quad of half
width w (glyphmask.tiler.stroke.segment_quads) plus exact discs at its ends;
contours are closed, so one disc at each segment's start covers every vertex
(for a closed polyline this is what stroke_pieces(..., cap="round",
join="round", closed=True) gives). The union is an OR of sample masks: overlaps cost nothing
and there are no windings to get wrong. The pieces go through the half-plane
and disc kernels of the scene tiler (glyphmask.tiler.tiles.run, union
output), all the glyphs of a miss batch stacked on one canvas, one glyph per
band of rows, so a batch is one kernel pass however many glyphs it holds.
"""

from __future__ import annotations

import numpy as np

from . import config
from .flatten import flatten_batch
from .samples import pattern

__all__ = ["STROKE_STEPS", "stroke_grow", "stroke_units", "stroke_work", "sweep_packed", "sweep_segments"]

#: Stroke widths are quantised to 1/STROKE_STEPS px (FreeType's stroker takes 26.6 fixed point, as Pillow passes
#: it): one glyph-cache entry per quantised width.
STROKE_STEPS = 64


def stroke_units(width, field: str = "stroke_width") -> int:
    """A stroke width in px -> its quantised cache form (1/64 px units); ValueError names ``field``.

    >>> stroke_units(1.5), stroke_units(0)
    (96, 0)
    """
    top = config.MAX_STROKE_WIDTH
    if (
        isinstance(width, bool)
        or not isinstance(width, (int, float, np.integer, np.floating))
        or not 0.0 <= float(width) <= top
    ):
        raise ValueError(f"{field}: got {width!r}, expected a number of px in 0..{top:g}")
    return int(round(float(width) * STROKE_STEPS))


def stroke_grow(units: int) -> int:
    """Whole pixels a stroke of ``units`` (1/64 px) adds to each side of a glyph's mask image.

    >>> stroke_grow(96), stroke_grow(64), stroke_grow(0)
    (2, 1, 0)
    """
    return -(-int(units) // STROKE_STEPS)


def stroke_work(size: float, width: float, samples: int) -> float:
    """Sample-pixels one glyph stroked by ``width`` px at ``size`` px per em is counted as (work budgets):
    config.STROKE_WORK plain rasters of the grown glyph plus the sweep's pieces (see config.STROKE_SEGMENTS).

    >>> stroke_work(16, 1, 16)    # 18^2 x 16 x 10 + 30 x 4 x 3^2 x 16
    69120.0
    """
    grown = (size + 2.0 * width) ** 2
    pieces = config.STROKE_SEGMENTS * size**0.5 * (2.0 * width + 1.0) ** 2
    return float(samples * (config.STROKE_WORK * grown + pieces))


def sweep_segments(
    segs: np.ndarray, seg_off: np.ndarray, sizes: np.ndarray, radius: float, samples: int = 16
) -> list[np.ndarray]:
    """Masks (h, w) of segments swept by a disc of ``radius`` px, one array per shape.

    Shape g is segs[seg_off[g]:seg_off[g + 1]] (x0, y0, x1, y1 rows, in its own
    mask image's pixel coordinates), of size sizes[g] = (w, h). A sample is set
    when it lies in a segment's quad (the half-plane kernels' tie rules, after
    vertex snapping) or strictly within ``radius`` of a segment's start (the
    disc test). Shapes are stacked in bands of one canvas
    (config.STROKE_BATCH_PIXELS at a time).

    >>> m = sweep_segments(np.array([[2.0, 2.0, 6.0, 2.0]]), np.array([0, 1]), np.array([[9, 5]]), 1.0)[0]
    >>> (m == 0xFFFF).sum(axis=1).tolist()   # the quad [2, 6] x [1, 3] and the disc around (2, 2)
    [0, 4, 4, 0, 0]
    """
    # The tiler is the floor below (no cycle); imported here only because its kernel modules cost 25-45 ms
    # to import, which every text render without a stroke would pay.
    from .kernels.tiles import KIND_DISC, KIND_POLYGON
    from .tiler.primitives import SceneBuilder, snap
    from .tiler.stroke import segment_quads
    from .tiler.tiles import run

    sizes = np.asarray(sizes, np.int64).reshape(-1, 2)
    seg_off = np.asarray(seg_off, np.int64)
    dtype = pattern(samples).dtype
    out: list = [None] * len(sizes)  # each set below
    r = float(radius)
    start = 0
    while start < len(sizes):
        # one band per shape: rows [y0[k], y0[k] + h[k]) of the stacked canvas
        stop, rows, width = start, 0, 0
        while stop < len(sizes) and (
            stop == start
            or (
                max(width, sizes[stop, 0]) * (rows + sizes[stop, 1]) <= config.STROKE_BATCH_PIXELS
                and rows + sizes[stop, 1] <= config.STROKE_BATCH_ROWS
            )
        ):
            width = max(width, int(sizes[stop, 0]))
            rows += int(sizes[stop, 1])
            stop += 1
        y0 = np.concatenate(([0], np.cumsum(sizes[start:stop, 1])))
        s0, s1 = seg_off[start], seg_off[stop]
        part = np.array(segs[s0:s1], np.float64).reshape(-1, 4)
        canvas = np.zeros((rows, width), np.uint64)
        if len(part) and r > 0.0:
            n = len(part)
            # Pieces made and snapped in each glyph's own frame, then moved to its band: a snapped coordinate
            # plus a whole row count is exact, so a glyph's sweep does not depend on its band (a float y moved
            # first, then snapped, rounds differently near a snap tie: one sample off now and then).
            shift = np.repeat(y0[:-1], np.diff(seg_off[start : stop + 1])).astype(np.float64)
            quads = snap(segment_quads(part[:, :2], part[:, 2:], np.full(n, r)))
            quads[:, :, 1] += shift[:, None]
            discs = snap(np.column_stack([part[:, :2], np.full(n, r)]))
            discs[:, 1] += shift
            b = SceneBuilder(width, rows, samples)
            b.prims(
                np.concatenate([np.full(n, KIND_POLYGON), np.full(n, KIND_DISC)]),
                np.zeros(2 * n, np.int64),
                quads.reshape(-1, 2),
                np.full(n, 4),
                discs,
                (0.0, 0.0, 0.0, 1.0),
            )
            run(
                b, edge_masks=config.SCENE_EDGE_MASKS, tiling=True, tile=config.SCENE_TILE, stats=None, union_out=canvas
            )
        for k in range(start, stop):
            w, h = sizes[k]
            top = y0[k - start]
            out[k] = canvas[top : top + h, :w].astype(dtype)
        start = stop
    return out


def sweep_packed(verbs, verb_off, points, point_off, sizes, mats, radius: float, samples: int = 16) -> list[np.ndarray]:
    """sweep_segments of packed outlines (raster.fill_packed's form, already checked) under ``mats`` (n, 6).

    >>> from glyphmask.path import Path
    >>> p = Path.from_svg("M2 2 H6 V6 H2 Z")
    >>> m = sweep_packed(p.verbs, [0, p.verbs.size], p.points, [0, len(p.points)], [(8, 8)],
    ...                  np.array([[1.0, 0, 0, 1, 0, 0]]), 1.0)[0]
    >>> [int(v).bit_count() for v in m[4]]   # the band within 1 px of the edges x = 2 and x = 6 (no fill)
    [0, 16, 16, 0, 0, 16, 16, 0]
    """
    segs, seg_off = flatten_batch(
        np.asarray(verbs, np.uint8),
        np.asarray(verb_off, np.int64),
        np.asarray(points, np.float64).reshape(-1, 2),
        np.asarray(point_off, np.int64),
        np.asarray(mats, np.float64),
    )
    return sweep_segments(segs, seg_off, sizes, radius, samples)
