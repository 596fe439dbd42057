"""Primitives: what items draw into. Shapes (each the union of convex polygons or a window of sample masks),
snapped and set up as edge rows and clipped boxes for the tile kernels.
"""

from __future__ import annotations

import numpy as np

from .. import config
from ..kernels.halfplane import EDGE_FIELDS, setup_polygons
from ..kernels.tiles import KIND_MASK, KIND_POLYGON
from ..samples import pattern

__all__ = ["SceneBuilder", "snap"]


def snap(values: np.ndarray) -> np.ndarray:
    """Coordinates snapped to multiples of 2^-config.VERTEX_SNAP_BITS px (see glyphmask.kernels.halfplane).

    >>> snap(np.array([0.1, 1e15])).tolist()
    [0.1015625, 1000000000000000.0]
    """
    s = float(2 ** config.VERTEX_SNAP_BITS)
    return np.round(np.asarray(values, np.float64) * s) / s


# -- the builder that items draw into ---------------------------------------------

class SceneBuilder:
    """Collects shapes (drawn in order; each the union of its primitives) for the tile kernels.

    Items call ``polygons``, ``triangles``, ``masks`` or ``coverage``. Colours
    are straight RGBA tuples in 0..1 (as parse_color returns).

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

    def _shapes(self, rgba: np.ndarray) -> int:
        rgba = np.asarray(rgba, np.float64).reshape(-1, 4)
        first = self.shape_count
        self._rgba.append(rgba)
        self.shape_count += len(rgba)
        return first

    def polygons(self, color, polygons) -> None:
        """One shape: the union of convex polygons (each a (K, 2) array-like, either orientation)."""
        polys = [np.asarray(p, np.float64).reshape(-1, 2) for p in polygons]
        polys = [p for p in polys if len(p) >= 3]
        if not polys:
            return
        s = self._shapes(color)
        sizes = np.array([len(p) for p in polys], np.int64)
        self._blocks.append(("poly", np.concatenate(polys), sizes, np.full(len(polys), s, np.int64)))

    def triangles(self, tris, colors=None, color=None) -> None:
        """Triangles (T, 3, 2): one shape each with ``colors`` (T, 4), or one union shape with ``color``."""
        tris = np.asarray(tris, np.float64).reshape(-1, 3, 2)
        if not len(tris):
            return
        if colors is not None:
            shape_ids = self._shapes(colors) + np.arange(len(tris), dtype=np.int64)
        else:
            shape_ids = np.full(len(tris), self._shapes(color), np.int64)
        self._blocks.append(("poly", tris.reshape(-1, 2), np.full(len(tris), 3, np.int64), shape_ids))

    def masks(self, color, masks: np.ndarray, top: int, left: int) -> None:
        """One shape from sample masks (pattern dtype, (h, w)) placed at pixel (top, left)."""
        masks = np.asarray(masks)
        if masks.dtype != self.pattern.dtype or masks.ndim != 2:
            raise ValueError(f"masks: expected a 2-D {np.dtype(self.pattern.dtype).name} array for "
                             f"{self.samples} samples, got {masks.dtype} {masks.shape}")
        if masks.size:
            self._blocks.append(("mask", self._shapes(color), np.ascontiguousarray(masks), int(top), int(left)))

    def coverage(self, color, cov: np.ndarray, top: int, left: int) -> None:
        """One shape from float coverage, as masks of round(cov * N) samples (the first by x rank)."""
        n = self.samples
        k = np.clip(np.rint(np.asarray(cov, np.float64) * n), 0, n).astype(np.int64)
        order = np.argsort(self.pattern.x_rank)  # bits by x rank: k samples = leftmost k
        prefix = np.zeros(n + 1, np.uint64)
        for i in range(n):
            prefix[i + 1] = prefix[i] | (np.uint64(1) << np.uint64(order[i]))
        self.masks(color, prefix[k].astype(self.pattern.dtype), top, left)

    # -- assembly for the kernels

    def build(self, angles: int) -> dict:
        W, H = self.width, self.height
        polys = [b for b in self._blocks if b[0] == "poly"]
        if polys:
            verts = snap(np.concatenate([b[1] for b in polys]))
            sizes = np.concatenate([b[2] for b in polys])
        else:
            verts, sizes = np.zeros((0, 2)), np.zeros(0, np.int64)
        vert_off = np.zeros(len(sizes) + 1, np.int64)
        vert_off[1:] = np.cumsum(sizes)
        edges = np.zeros((max(len(verts), 1), EDGE_FIELDS), np.float64)
        edge_off = np.zeros(len(sizes) + 1, np.int64)
        pbox = np.zeros((len(sizes), 4), np.int64)
        setup_polygons(verts, vert_off, W, H, config.HALFPLANE_NEAR, config.HALFPLANE_TABLE_ANGLES,
                       edges, edge_off, pbox)
        # primitives in block (drawing) order
        kinds, shapes, e0, e1, boxes, moff, wins, flat = [], [], [], [], [], [], [], []
        g = 0
        m_total = 0
        for b in self._blocks:
            if b[0] == "poly":
                k = len(b[2])
                kinds.append(np.full(k, KIND_POLYGON, np.int64))
                shapes.append(b[3])
                e0.append(edge_off[g:g + k])
                e1.append(edge_off[g + 1:g + k + 1])
                boxes.append(pbox[g:g + k])
                moff.append(np.zeros(k, np.int64))
                wins.append(np.zeros((k, 4), np.int64))
                g += k
            else:
                _, s, m, top, left = b
                h, w = m.shape
                kinds.append(np.array([KIND_MASK]))
                shapes.append(np.array([s]))
                e0.append(np.zeros(1, np.int64))
                e1.append(np.zeros(1, np.int64))
                boxes.append(np.array([[max(top, 0), min(top + h, H), max(left, 0), min(left + w, W)]]))
                moff.append(np.array([m_total]))
                wins.append(np.array([[top, left, h, w]]))
                flat.append(m.reshape(-1))
                m_total += m.size
        cat = lambda xs, shape, dt: np.concatenate(xs).astype(dt) if xs else np.zeros(shape, dt)  # noqa: E731
        prim_e0 = cat(e0, 0, np.int64)
        prim_e1 = cat(e1, 0, np.int64)
        max_edges = int((prim_e1 - prim_e0).max()) if len(prim_e0) else 1
        return dict(
            prim_kind=cat(kinds, 0, np.int64), prim_shape=cat(shapes, 0, np.int64),
            prim_e0=prim_e0, prim_e1=prim_e1, bbox=np.ascontiguousarray(cat(boxes, (0, 4), np.int64)),
            prim_moff=cat(moff, 0, np.int64), prim_win=np.ascontiguousarray(cat(wins, (0, 4), np.int64)),
            edges=edges, masks=cat(flat, 1, np.uint64),  # one kernel specialisation for 16 and 64 samples
            shape_rgba=cat(self._rgba, (0, 4), np.float64), max_edges=max(max_edges, 1),
        )

