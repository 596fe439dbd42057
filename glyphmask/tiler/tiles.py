"""Binning and shading: a builder's primitives -> tile entries -> masks -> the canvas (or a union of masks).

The kernels are glyphmask.kernels.tiles and glyphmask.kernels.halfplane; this
module sets them up (edge table, tile lists, scratch). Its callers check their
options (glyphmask.scene.validate.check_render_options): the names below are
what it supports.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import cache

import numpy as np

from .. import cancel, config, parallel
from ..kernels.bits import STAT_NAMES, TILES_TOTAL
from ..kernels.halfplane import EdgeEval, build_table
from ..kernels.tiles import Bins, Prims, bin_prims, render_over, render_samples, render_union
from ..samples import pattern
from .primitives import SceneBuilder, mask_band

__all__ = ["COMPOSITING", "EDGE_MASKS", "Stats", "run"]

#: How sample masks are evaluated: a precomputed edge table, or exactly per sample.
EDGE_MASKS = ("table", "exact")
#: How shapes reach the canvas: source-over colour per pixel, or the union of sample bits.
COMPOSITING = ("source-over", "samples")


@cache
def _table(samples: int, angles: int, distances: int):
    p = pattern(samples)
    t, R, inv_dd = build_table(p.positions, np.uint64, angles, distances)  # uint64 for both: one kernel build
    t.setflags(write=False)
    return t, R, inv_dd


@dataclass
class Stats:
    """Work counters of one render (accumulated over renders that share the object).

    tiles_total: tiles on the canvas; tiles_visited: tiles with any entry;
    entries: (primitive, tile) pairs the conservative test kept; entries_full:
    those with the tile fully inside; pixels_evaluated / pixels_full:
    (primitive, pixel) pairs that needed per-sample work / took the full mask;
    items_culled: (shape, tile) pairs skipped behind opaque samples ("samples"
    compositing); prims_empty: primitives off the canvas or of zero area;
    samples_shaded: per-sample colour updates; table_exact: ambiguous table
    samples evaluated exactly.

    >>> s = Stats(); s.tiles_total
    0
    """

    tiles_total: int = 0
    tiles_visited: int = 0
    entries: int = 0
    entries_full: int = 0
    pixels_evaluated: int = 0
    pixels_full: int = 0
    items_culled: int = 0
    prims_empty: int = 0
    samples_shaded: int = 0
    table_exact: int = 0

    def add(self, counts: np.ndarray) -> None:
        for name, v in zip(STAT_NAMES, counts.tolist()):
            setattr(self, name, getattr(self, name) + int(v))

    def as_dict(self) -> dict:
        return dataclasses.asdict(self)


def run(
    builder: SceneBuilder,
    *,
    edge_masks: str,
    tiling: bool,
    tile: int,
    stats: Stats | None,
    canvas: np.ndarray | None = None,
    compositing: str = "source-over",
    union_out: np.ndarray | None = None,
    threads: int | None = None,
) -> None:
    """Bin and shade the builder's shapes into ``canvas`` (H, W, 4) float32 or ``union_out`` (H, W) uint64.

    ``threads``: None shades a scene with enough (primitive, tile) entries (config.PARALLEL_SCENE_WORK a
    thread) on every core, in parts of whole tile rows with about equal entries (glyphmask.parallel); n uses
    at most n threads. The pixels are the same on any number of threads."""
    W, H, n = builder.width, builder.height, builder.samples
    T = int(tile)
    skip = bool(tiling)  # one compiled signature whatever truthy value the caller passed
    a = builder.build(config.HALFPLANE_TABLE_ANGLES)
    counts = np.zeros(len(STAT_NAMES), np.int64)
    ntiles = ((W + T - 1) // T) * ((H + T - 1) // T)
    counts[TILES_TOTAL] = ntiles
    tile_start = np.zeros(ntiles + 1, np.int64)
    geometry = (a["prim_kind"], a["prim_e0"], a["prim_e1"], a["bbox"], a["edges"], skip)
    bin_prims(W, H, T, *geometry, tile_start, np.zeros(1, np.int64), np.zeros(1, np.bool_), False, counts)
    np.cumsum(tile_start, out=tile_start)
    entry_prim = np.zeros(max(int(tile_start[-1]), 1), np.int64)
    entry_full = np.zeros(len(entry_prim), np.bool_)
    bin_prims(W, H, T, *geometry, tile_start, entry_prim, entry_full, True, counts)
    p = builder.pattern
    table, R, inv_dd = _table(n, config.HALFPLANE_TABLE_ANGLES, config.HALFPLANE_TABLE_DISTANCES)
    ev = EdgeEval(
        ox=np.ascontiguousarray(p.positions[:, 0] - 0.5),
        oy=np.ascontiguousarray(p.positions[:, 1] - 0.5),
        use_table=edge_masks == "table",
        table=table,
        R=float(R),
        inv_dd=float(inv_dd),
        skip=skip,
        kb=np.zeros((a["max_edges"], n), np.float64),
        part=np.zeros(a["max_edges"], np.int64),
    )
    bins = Bins(tile_start, entry_prim, entry_full)
    if tile_start[-1] > 0:
        ntx = (W + T - 1) // T
        kernel = render_samples if compositing == "samples" else render_over
        row_entries = np.diff(tile_start[::ntx])
        want = parallel.plan(threads, float(tile_start[-1]), config.PARALLEL_SCENE_WORK)

        def rows(r0: int, r1: int, k: int) -> np.ndarray:
            """Tile rows [r0, r1) (one of k parts run at once): their own counters, edge scratch and mask bands."""
            c = np.zeros_like(counts)
            e = ev if r0 == 0 else ev._replace(kb=np.zeros_like(ev.kb), part=np.zeros_like(ev.part))
            b = a if k == 1 or not a["mask_prims"] else dict(a, prim_moff=a["prim_moff"].copy())
            for t0, t1 in _chunks(row_entries, r0, r1, ntx, T, b, k):
                cancel.check()  # between tile rows: a cancelled render stops here
                if b["mask_prims"]:
                    mask_band(b, (t0 // ntx) * T, (t1 // ntx) * T)
                prims = Prims(
                    b["prim_kind"],
                    b["prim_shape"],
                    b["prim_e0"],
                    b["prim_e1"],
                    b["bbox"],
                    b["prim_moff"],
                    b["prim_win"],
                    b["edges"],
                    b["masks"],
                    b["shape_rgba"],
                )
                if union_out is not None:
                    render_union(W, H, T, t0, t1, bins, prims, e, union_out, c)
                else:
                    kernel(W, H, T, t0, t1, bins, prims, e, canvas, c)
            return c

        # Tile rows cover disjoint canvas rows and each tile is shaded on its own, so the parts' pixels are
        # what one thread writes, bit for bit, in every compositing mode.
        parts = lambda k: [(r0, r1, k) for r0, r1 in parallel.split_even(row_entries, k)]  # noqa: E731
        for c in parallel.run_parts(want, parts, rows):
            counts += c
        a["masks"] = None
    if stats is not None:
        stats.add(counts)


def _chunks(row_entries: np.ndarray, r: int, nrows: int, ntx: int, T: int, a: dict, parts: int):
    """Tile ranges [t0, t1) of whole tile rows from row ``r`` to ``nrows``, each about
    config.SCENE_CHUNK_ENTRIES entries (the unit between cancellation checks) and, with mask primitives, at
    most config.SCENE_MASK_BAND_BYTES / ``parts`` of band masks (parts at once hold that bound together)."""
    max_rows = nrows
    if a["mask_prims"]:
        row_bytes = 8 * T * sum(int(a["prim_win"][p, 3]) for p, _ in a["mask_prims"])
        max_rows = max(1, config.SCENE_MASK_BAND_BYTES // parts // max(row_bytes, 1))
    while r < nrows:
        r1, acc = r, 0
        while r1 < nrows and r1 - r < max_rows and (acc < config.SCENE_CHUNK_ENTRIES or r1 == r):
            acc += int(row_entries[r1])
            r1 += 1
        yield r * ntx, r1 * ntx
        r = r1
