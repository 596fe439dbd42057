"""Primitives: what items draw into. Shapes, each the union of primitives (convex polygons, discs, or a
window of sample masks), snapped and set up as edge rows and clipped boxes for the tile kernels.

Mask windows (path and text items) are produced per band of rows while the
tiles render (a ``producer(r0, r1)`` called per band), so a scene of many
canvas-sized paths holds one band of each at a time, not every mask at once.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .. import config
from ..kernels.halfplane import EDGE_FIELDS, setup_discs, setup_polygons
from ..kernels.tiles import KIND_DISC, KIND_MASK, KIND_POLYGON
from ..samples import pattern

__all__ = ["SceneBuilder", "snap"]


def snap(values: np.ndarray) -> np.ndarray:
    """Coordinates snapped to multiples of 2^-config.VERTEX_SNAP_BITS px (see glyphmask.kernels.halfplane).

    >>> snap(np.array([0.1, 1e15])).tolist()
    [0.1015625, 1000000000000000.0]
    """
    s = float(2**config.VERTEX_SNAP_BITS)
    return np.round(np.asarray(values, np.float64) * s) / s


class SceneBuilder:
    """Collects shapes (drawn in order; each the union of its primitives) for the tile kernels.

    Items call ``polygons``, ``triangles``, ``prims`` (mixed polygons and discs,
    one shape each or several), ``masks``, ``mask_source`` or ``coverage``.
    Colours are straight RGBA tuples in 0..1 (as parse_color returns).

    >>> b = SceneBuilder(8, 8, 16)
    >>> b.polygons((0, 0, 0, 1), [[(0, 0), (8, 0), (0, 8)]])
    >>> b.shape_count
    1
    """

    def __init__(self, width: int, height: int, samples: int = 16):
        self.width, self.height, self.samples = int(width), int(height), int(samples)
        self.pattern = pattern(samples)
        self._rgba: list[np.ndarray] = []
        self._blocks: list[tuple] = []
        self.shape_count = 0
        self.prim_count = 0

    def _shapes(self, rgba: ArrayLike) -> int:
        rgba = np.asarray(rgba, np.float64).reshape(-1, 4)
        first = self.shape_count
        self._rgba.append(rgba)
        self.shape_count += len(rgba)
        return first

    def prims(
        self,
        kinds: np.ndarray,
        shape_of: np.ndarray,
        verts: np.ndarray,
        sizes: ArrayLike,
        discs: np.ndarray,
        rgba: ArrayLike,
    ) -> None:
        """Primitives in drawing order: ``kinds`` (P,) KIND_POLYGON / KIND_DISC, ``shape_of`` (P,) the index of
        each one's shape in ``rgba`` (S, 4) (non-decreasing: a shape's primitives are consecutive), the polygon
        primitives' vertices ``verts`` (V, 2) in order with ``sizes`` (their vertex counts), and the disc
        primitives' (cx, cy, r) rows ``discs`` in order."""
        if not len(kinds):
            return
        first = self._shapes(rgba)
        self._blocks.append(
            (
                "geom",
                np.asarray(kinds, np.int64),
                first + np.asarray(shape_of, np.int64),
                np.asarray(verts, np.float64).reshape(-1, 2),
                np.asarray(sizes, np.int64),
                np.asarray(discs, np.float64).reshape(-1, 3),
            )
        )
        self.prim_count += len(kinds)

    def polygons(self, color, polygons, discs=None) -> None:
        """One shape: the union of convex polygons (each a (K, 2) array-like, either orientation) and discs
        (rows cx, cy, r)."""
        polys = [np.asarray(p, np.float64).reshape(-1, 2) for p in polygons]
        polys = [p for p in polys if len(p) >= 3]
        discs = np.zeros((0, 3)) if discs is None else np.asarray(discs, np.float64).reshape(-1, 3)
        if not polys and not len(discs):
            return
        kinds = np.concatenate([np.full(len(polys), KIND_POLYGON), np.full(len(discs), KIND_DISC)])
        verts = np.concatenate(polys) if polys else np.zeros((0, 2))
        self.prims(kinds, np.zeros(len(kinds), np.int64), verts, [len(p) for p in polys], discs, color)

    def triangles(self, tris, colors=None, color=None) -> None:
        """Triangles (T, 3, 2): one shape each with ``colors`` (T, 4), or one union shape with ``color``."""
        tris = np.asarray(tris, np.float64).reshape(-1, 3, 2)
        if not len(tris):
            return
        shape_of = np.arange(len(tris)) if colors is not None else np.zeros(len(tris), np.int64)
        self.prims(
            np.full(len(tris), KIND_POLYGON),
            shape_of,
            tris.reshape(-1, 2),
            np.full(len(tris), 3),
            np.zeros((0, 3)),
            colors if colors is not None else color,
        )

    def masks(self, color, masks: np.ndarray, top: int, left: int) -> None:
        """One shape from sample masks (pattern dtype, (h, w)) placed at pixel (top, left)."""
        masks = np.asarray(masks)
        if masks.dtype != self.pattern.dtype or masks.ndim != 2:
            raise ValueError(
                f"masks: expected a 2-D {np.dtype(self.pattern.dtype).name} array for "
                f"{self.samples} samples, got {masks.dtype} {masks.shape}"
            )
        if masks.size:
            h, w = masks.shape
            self.mask_source(color, int(top), int(left), h, w, lambda r0, r1: masks[r0 - top : r1 - top])

    def mask_source(self, color, top: int, left: int, h: int, w: int, producer) -> None:
        """One shape of sample masks over the window (top, left, h, w), produced a band at a time:
        ``producer(r0, r1)`` returns the (r1 - r0, w) masks (pattern dtype) of window rows r0..r1 (canvas rows)."""
        if h > 0 and w > 0:
            self._blocks.append(("mask", self._shapes(color), int(top), int(left), int(h), int(w), producer))
            self.prim_count += 1

    def coverage(self, color, cov: np.ndarray, top: int, left: int) -> None:
        """One shape from float coverage, as masks of round(cov * N) samples (the first by x rank)."""
        self.masks(color, self.coverage_masks(cov), top, left)

    def coverage_masks(self, cov: np.ndarray) -> np.ndarray:
        """Float coverage -> masks of round(cov * N) samples, the leftmost by x rank."""
        n = self.samples
        k = np.clip(np.rint(np.asarray(cov, np.float64) * n), 0, n).astype(np.int64)
        order = np.argsort(self.pattern.x_rank)  # bits by x rank: k samples = leftmost k
        prefix = np.zeros(n + 1, np.uint64)
        for i in range(n):
            prefix[i + 1] = prefix[i] | (np.uint64(1) << np.uint64(order[i]))
        return prefix[k].astype(self.pattern.dtype)

    # -- assembly for the kernels

    def build(self, angles: int) -> dict:
        """Primitive arrays in drawing order; mask primitives' data come per band from ``mask_band``."""
        W, H = self.width, self.height
        geom = [b for b in self._blocks if b[0] == "geom"]
        verts = snap(np.concatenate([b[3] for b in geom])) if geom else np.zeros((0, 2))
        sizes = np.concatenate([b[4] for b in geom]) if geom else np.zeros(0, np.int64)
        discs = np.concatenate([b[5] for b in geom]) if geom else np.zeros((0, 3))
        vert_off = np.zeros(len(sizes) + 1, np.int64)
        np.cumsum(sizes, out=vert_off[1:])
        edges = np.zeros((max(len(verts) + len(discs), 1), EDGE_FIELDS), np.float64)
        edge_off = np.zeros(len(sizes) + 1, np.int64)
        pbox = np.zeros((len(sizes), 4), np.int64)
        ne = setup_polygons(
            verts, vert_off, W, H, config.HALFPLANE_NEAR, config.HALFPLANE_TABLE_ANGLES, edges, edge_off, pbox
        )
        dbox = np.zeros((len(discs), 4), np.int64)
        sd = snap(discs)
        setup_discs(sd[:, 0].copy(), sd[:, 1].copy(), sd[:, 2].copy(), W, H, edges, ne, dbox)
        P = self.prim_count
        kind = np.zeros(P, np.int64)
        shape = np.zeros(P, np.int64)
        e0 = np.zeros(P, np.int64)
        e1 = np.zeros(P, np.int64)
        bbox = np.zeros((P, 4), np.int64)
        win = np.zeros((P, 4), np.int64)
        mask_prims = []
        o = g = d = 0
        for b in self._blocks:
            if b[0] == "geom":
                k = b[1]
                n = len(k)
                sl = slice(o, o + n)
                kind[sl], shape[sl] = k, b[2]
                poly = np.flatnonzero(k == KIND_POLYGON) + o
                disc = np.flatnonzero(k == KIND_DISC) + o
                npoly, ndisc = len(poly), len(disc)
                e0[poly], e1[poly], bbox[poly] = (
                    edge_off[g : g + npoly],
                    edge_off[g + 1 : g + npoly + 1],
                    pbox[g : g + npoly],
                )
                e0[disc] = ne + d + np.arange(ndisc)
                e1[disc] = e0[disc] + 1
                bbox[disc] = dbox[d : d + ndisc]
                g, d, o = g + npoly, d + ndisc, o + n
            else:
                _, s, top, left, h, w, producer = b
                kind[o], shape[o] = KIND_MASK, s
                bbox[o] = (max(top, 0), min(top + h, H), max(left, 0), min(left + w, W))
                win[o] = (top, left, h, w)
                mask_prims.append((o, producer))
                o += 1
        max_edges = int((e1 - e0).max()) if P else 1
        return dict(
            prim_kind=kind,
            prim_shape=shape,
            prim_e0=e0,
            prim_e1=e1,
            bbox=bbox,
            prim_moff=np.zeros(P, np.int64),
            prim_win=win,
            edges=edges,
            masks=np.zeros(1, np.uint64),  # one kernel build for 16 and 64 samples
            shape_rgba=np.concatenate(self._rgba) if self._rgba else np.zeros((0, 4)),
            max_edges=max(max_edges, 1),
            mask_prims=mask_prims,
        )


def mask_band(a: dict, y0: int, y1: int) -> None:
    """Produce the mask primitives' rows [y0, y1) into a["masks"] and point a["prim_moff"] at them."""
    parts, off = [], 0
    for p, producer in a["mask_prims"]:
        top, left, h, w = a["prim_win"][p]
        r0, r1 = max(top, y0, a["bbox"][p, 0]), min(top + h, y1, a["bbox"][p, 1])
        if r1 <= r0:
            continue
        m = np.asarray(producer(int(r0), int(r1)))
        parts.append(m.reshape(-1))
        a["prim_moff"][p] = off - (r0 - top) * w
        off += m.size
    a["masks"] = np.concatenate(parts).astype(np.uint64) if parts else np.zeros(1, np.uint64)
