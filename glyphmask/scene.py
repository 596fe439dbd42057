"""Scenes: the JSON scene model, validation, SVG export, and render_scene over half-plane masks and tiles.

A scene is a canvas and a list of items drawn in order::

    {"width": W, "height": H,              # 1..16384 px
     "background": "#fff",                 # optional, default transparent
     "samples": 16 | 64,                   # optional, default 16
     "compositing": "source-over" | "samples",   # optional, default "source-over"
     "edge_masks": "table" | "exact",      # optional, default config.SCENE_EDGE_MASKS
     "items": [...]}

Items (``color`` is optional everywhere, default "#000"; colours are CSS hex
#rgb, #rgba, #rrggbb, #rrggbbaa or [r, g, b(, a)]):

- ``{"type": "triangle", "points": [[x, y], [x, y], [x, y]], "color": ...}``
- ``{"type": "mesh", "vertices": [[x, y], ...], "triangles": [[i, j, k], ...],
  "colors": [one per triangle] or "color": ...}``; a single-colour mesh is
  one shape (the union of its triangles), so it shows no seams even in
  source-over.
- ``{"type": "line", "from": [x, y], "to": [x, y], "width": w, "cap": "butt"|"square"|"round", "color": ...}``
- ``{"type": "polyline", "points": [...], "width": w, "join": "miter"|"bevel"|"round",
  "miter_limit": 4, "cap": ..., "closed": false, "color": ...}``
- ``{"type": "path", "d": "<SVG path data>", "fill_rule": "nonzero"|"evenodd", "color": ...}``
- ``{"type": "text", "text": "...", "font": "DejaVuSans", "size": 16, "at": [x, y], "color": ...,
  "max_width": w, "align": "left"|"center"|"right", "line_height": 1.0, "letter_spacing": 0}``:
  ``at`` is the pen position of the first baseline; ``font`` a bundled font name (file stem or
  family, see ``glyphmask fonts``); all but ``text`` are optional (DejaVuSans, 16 px, at [0, size]).

Strokes narrower than 1 px are drawn 1 px wide with the colour's alpha
scaled by the width, as Skia and tiny-skia draw hairlines. Keys starting
with "_" are ignored (comments, metadata); any other unknown key is an error.
Every error is a SceneError (a ValueError) naming the item and field, e.g.
``items[3].points[1]: expected two finite numbers, got [1.0, NaN]``.

Compositing "source-over" composites each item's coverage (popcount / N
times alpha) in order in sRGB values, like tiny-skia and SVG; "samples" keeps
a colour per sample and resolves each pixel at the end, so shapes sharing an
edge leave no background seam.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import sys
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any, Callable, ClassVar

import numpy as np

from . import config
from .color import parse_color
from .image import Canvas, Image
from .kernels.halfplane import EDGE_FIELDS, build_table, setup_polygons
from .kernels.tiles import KIND_MASK, KIND_POLYGON, STAT_NAMES, bin_prims, render_over, render_samples, render_union
from .path import Path
from .samples import pattern
from .stroke import CAPS, JOINS, stroke_polygons

__all__ = [
    "Scene", "SceneError", "Stats", "Item", "Triangle", "Mesh", "Line", "Polyline", "PathItem", "TextItem",
    "SceneBuilder", "render_scene", "load_scene", "register_item_type", "ITEM_TYPES",
    "polygon_masks", "triangle_masks", "snap", "EDGE_MASKS", "COMPOSITING", "scene_command",
    "add_scene_subcommand",
]

EDGE_MASKS = ("table", "exact")
COMPOSITING = ("source-over", "samples")
_LIMIT = config.SCENE_MAX_COORDINATE


class SceneError(ValueError):
    """Invalid scene input; the message names the field, the value and what is allowed."""


# -- validation helpers ---------------------------------------------------------

def _show(value, limit: int = 80) -> str:
    """A value as JSON would spell it (NaN, Infinity), cut to ``limit`` characters."""
    try:
        text = json.dumps(value, allow_nan=True, default=repr)
    except (TypeError, ValueError):
        text = repr(value)
    return text if len(text) <= limit else text[:limit - 3] + "..."


def _fail(where: str, message: str):
    raise SceneError(f"{where}: {message}")


def _is_number(v) -> bool:
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, (bool, np.bool_))


def _point(v, where: str) -> tuple[float, float]:
    if (isinstance(v, (list, tuple, np.ndarray)) and len(v) == 2 and all(_is_number(c) for c in v)
            and all(math.isfinite(float(c)) for c in v)):
        x, y = float(v[0]), float(v[1])
        if abs(x) <= _LIMIT and abs(y) <= _LIMIT:
            return x, y
        _fail(where, f"expected two finite numbers within +-{_LIMIT:g}, got {_show(v)}")
    _fail(where, f"expected two finite numbers, got {_show(v)}")


def _points(v, where: str, min_len: int = 0, exact_len: int | None = None) -> np.ndarray:
    """An (N, 2) float64 array; errors name the first bad point. Large inputs take a numpy fast path."""
    if not isinstance(v, (list, tuple, np.ndarray)):
        _fail(where, f"expected a list of [x, y] points, got {_show(v)}")
    n = len(v)
    if exact_len is not None and n != exact_len:
        _fail(where, f"expected {exact_len} points, got {n}")
    if n < min_len:
        _fail(where, f"expected at least {min_len} points, got {n}")
    if n > 64:
        try:
            a = np.asarray(v, dtype=np.float64)
        except (TypeError, ValueError):
            a = None
        if a is not None and a.shape == (n, 2) and np.all(np.abs(a) <= _LIMIT):  # NaN fails <=
            return a
    out = np.empty((n, 2), np.float64)
    for k, p in enumerate(v):
        out[k] = _point(p, f"{where}[{k}]")
    return out


def _number(v, where: str, lo: float, hi: float) -> float:
    if not _is_number(v) or not math.isfinite(float(v)) or not lo <= float(v) <= hi:
        _fail(where, f"expected a finite number in {lo:g}..{hi:g}, got {_show(v)}")
    return float(v)


def _integer(v, where: str, lo: int, hi: int) -> int:
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer)) or not lo <= v <= hi:
        _fail(where, f"expected an integer in {lo}..{hi}, got {_show(v)}")
    return int(v)


def _choice(v, where: str, allowed) -> str:
    if v not in allowed:
        _fail(where, f"expected one of {', '.join(map(repr, allowed))}, got {_show(v)}")
    return v


def _bool(v, where: str) -> bool:
    if not isinstance(v, bool):
        _fail(where, f"expected true or false, got {_show(v)}")
    return v


def _color(v, where: str) -> tuple[float, float, float, float]:
    try:
        return parse_color(v, where)
    except ValueError as e:
        raise SceneError(str(e)) from None


def _colors(v, where: str, count: int) -> np.ndarray:
    """(count, 4) straight RGBA in 0..1; '#rrggbb' / '#rrggbbaa' lists of one length take a fast path."""
    if not isinstance(v, (list, tuple)):
        _fail(where, f"expected a list of {count} colours (one per triangle), got {_show(v)}")
    if len(v) != count:
        _fail(where, f"expected {count} colours (one per triangle), got {len(v)}")
    if count > 64 and all(isinstance(c, str) for c in v):
        lens = {len(c) for c in v}
        if len(lens) == 1 and lens <= {7, 9}:
            width = lens.pop()
            try:
                raw = "".join(v).encode("ascii")
                chars = np.frombuffer(raw, np.uint8).reshape(count, width)
                if np.all(chars[:, 0] == ord("#")):
                    hexes = bytes(chars[:, 1:]).decode("ascii")
                    vals = np.frombuffer(bytes.fromhex(hexes), np.uint8).reshape(count, -1)
                    out = np.ones((count, 4), np.float64)
                    out[:, :vals.shape[1]] = vals / 255.0
                    return out
            except ValueError:
                pass  # a bad digit somewhere: the slow path names it
    return np.array([_color(c, f"{where}[{k}]") for k, c in enumerate(v)], np.float64).reshape(count, 4)


def _check_keys(d: dict, where: str, allowed) -> None:
    for key in d:
        if key not in allowed and not (isinstance(key, str) and key.startswith("_")):
            _fail(where, f"unknown field {key!r}, expected one of {', '.join(map(repr, allowed))}")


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


@lru_cache(maxsize=None)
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


def _run(builder: SceneBuilder, *, edge_masks: str, tiling: bool, tile: int, stats: Stats | None,
         canvas: np.ndarray | None = None, compositing: str = "source-over",
         union_out: np.ndarray | None = None) -> None:
    """Bin and shade the builder's shapes into ``canvas`` (H, W, 4) float32 or ``union_out`` (H, W) uint64."""
    W, H, n = builder.width, builder.height, builder.samples
    T = int(tile)
    a = builder.build(config.HALFPLANE_TABLE_ANGLES)
    counts = np.zeros(len(STAT_NAMES), np.int64)
    ntiles = ((W + T - 1) // T) * ((H + T - 1) // T)
    counts[0] = ntiles
    tile_start = np.zeros(ntiles + 1, np.int64)
    dummy_p, dummy_f = np.zeros(1, np.int64), np.zeros(1, np.bool_)
    bin_prims(W, H, T, a["prim_kind"], a["prim_e0"], a["prim_e1"], a["bbox"], a["edges"], tiling, tile_start,
              dummy_p, dummy_f, False, counts)
    np.cumsum(tile_start, out=tile_start)
    entry_prim = np.zeros(max(int(tile_start[-1]), 1), np.int64)
    entry_full = np.zeros(len(entry_prim), np.bool_)
    bin_prims(W, H, T, a["prim_kind"], a["prim_e0"], a["prim_e1"], a["bbox"], a["edges"], tiling, tile_start,
              entry_prim, entry_full, True, counts)
    p = builder.pattern
    ox = np.ascontiguousarray(p.positions[:, 0] - 0.5)
    oy = np.ascontiguousarray(p.positions[:, 1] - 0.5)
    table, R, inv_dd = _table(n, config.HALFPLANE_TABLE_ANGLES, config.HALFPLANE_TABLE_DISTANCES)
    use_table = edge_masks == "table"
    kb = np.zeros((a["max_edges"], n), np.float64)
    part = np.zeros(a["max_edges"], np.int64)
    if tile_start[-1] > 0:
        if union_out is not None:
            render_union(W, H, T, tile_start, entry_prim, entry_full, a["prim_kind"], a["prim_e0"], a["prim_e1"],
                         a["bbox"], a["prim_moff"], a["prim_win"], a["edges"], a["masks"], ox, oy, use_table, table,
                         R, inv_dd, tiling, union_out, counts, kb, part)
        else:
            kernel = render_samples if compositing == "samples" else render_over
            kernel(W, H, T, tile_start, entry_prim, entry_full, a["prim_shape"], a["prim_kind"], a["prim_e0"],
                   a["prim_e1"], a["bbox"], a["prim_moff"], a["prim_win"], a["edges"], a["masks"], a["shape_rgba"],
                   ox, oy, use_table, table, R, inv_dd, tiling, canvas, counts, kb, part)
    if stats is not None:
        stats.add(counts)


def _check_render_options(edge_masks, samples=None, compositing=None):
    if edge_masks is not None:
        _choice(edge_masks, "edge_masks", EDGE_MASKS)
    if samples is not None and samples not in config.SAMPLE_COUNTS:
        _fail("samples", f"expected one of {', '.join(map(str, config.SAMPLE_COUNTS))}, got {_show(samples)}")
    if compositing is not None:
        _choice(compositing, "compositing", COMPOSITING)


def polygon_masks(polygons, width: int, height: int, *, samples: int = 16, edge_masks: str | None = None,
                  tiling: bool = True, tile: int | None = None, stats: Stats | None = None) -> np.ndarray:
    """Sample masks (height, width) of the union of convex polygons, by half-plane masks.

    Bit b of pixel (i, j) is set when sample b lies inside a polygon (after
    vertex snapping); a sample on an edge belongs to the side on its right
    (+x), below a horizontal edge, as in ``fill_masks``.

    >>> polygon_masks([[(0, 0), (2, 0), (2, 1), (0, 1)]], 3, 1).tolist()
    [[65535, 65535, 0]]
    """
    _check_render_options(edge_masks, samples)
    b = SceneBuilder(_integer(width, "width", 1, config.SCENE_MAX_SIDE),
                     _integer(height, "height", 1, config.SCENE_MAX_SIDE), samples)
    b.polygons((0.0, 0.0, 0.0, 1.0), [_points(p, f"polygons[{k}]") for k, p in enumerate(polygons)])
    out = np.zeros((b.height, b.width), np.uint64)
    _run(b, edge_masks=edge_masks or config.SCENE_EDGE_MASKS, tiling=tiling, tile=tile or config.SCENE_TILE,
         stats=stats, union_out=out)
    return out.astype(b.pattern.dtype)


def triangle_masks(points, width: int, height: int, **options) -> np.ndarray:
    """Sample masks (height, width) of one triangle; options as for polygon_masks.

    >>> int(triangle_masks([(0, 0), (1, 0), (0, 1)], 1, 1)[0, 0]).bit_count()  # half the pixel
    8
    """
    return polygon_masks([_points(points, "points", exact_len=3)], width, height, **options)


# -- items ------------------------------------------------------------------------

#: Item type name -> class. glyphmask.text adds "text" through register_item_type.
ITEM_TYPES: dict[str, type] = {}


def register_item_type(name: str, cls: type) -> type:
    """Make ``{"type": name, ...}`` items load as ``cls``.

    ``cls`` provides ``from_json(data: dict, where: str) -> item`` (raise
    SceneError naming ``where + ".field"``), and items provide ``to_json()
    -> dict``, ``svg(fmt) -> str`` (SVG elements; ``fmt(v)`` formats a
    coordinate), ``triangle_count() -> int`` and ``emit(builder:
    SceneBuilder) -> None`` (draw into the builder).

    >>> register_item_type("triangle", Triangle) is Triangle
    True
    """
    ITEM_TYPES[name] = cls
    return cls


class Item:
    """Base of scene items: one drawing operation of the scene."""

    type: ClassVar[str] = ""

    def triangle_count(self) -> int:
        return 0

    def emit(self, builder: SceneBuilder) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    def to_json(self) -> dict:  # pragma: no cover - abstract
        raise NotImplementedError

    def svg(self, fmt: Callable[[float], str]) -> str:  # pragma: no cover - abstract
        raise NotImplementedError


def _color_json(rgba) -> Any:
    vals = [round(c * 255) for c in rgba]
    if all(abs(c * 255 - v) < 1e-9 for c, v in zip(rgba, vals)):
        return "#" + "".join(f"{v:02x}" for v in (vals if vals[3] != 255 else vals[:3]))
    return [vals[0], vals[1], vals[2], float(rgba[3])]


def _paint(rgba, kind: str = "fill") -> str:
    r, g, b, a = (min(max(c, 0.0), 1.0) for c in rgba)
    text = f'{kind}="#{round(r * 255):02x}{round(g * 255):02x}{round(b * 255):02x}"'
    if a < 1.0:
        text += f' {kind}-opacity="{float(format(a, ".6g"))!r}"'
    return text


def _tri_path(tri: np.ndarray, fmt) -> str:
    (x0, y0), (x1, y1), (x2, y2) = tri
    if (x1 - x0) * (y2 - y0) - (y1 - y0) * (x2 - x0) < 0:  # one orientation, so nonzero = union
        (x1, y1), (x2, y2) = (x2, y2), (x1, y1)
    return f"M{fmt(x0)} {fmt(y0)}L{fmt(x1)} {fmt(y1)}L{fmt(x2)} {fmt(y2)}Z"


@dataclass
class Triangle(Item):
    """A filled triangle.

    >>> Triangle.from_json({"points": [[0, 0], [4, 0], [0, 4]], "color": "#f00"}, "items[0]").color
    (1.0, 0.0, 0.0, 1.0)
    """

    points: np.ndarray
    color: tuple = (0.0, 0.0, 0.0, 1.0)
    type: ClassVar[str] = "triangle"

    @classmethod
    def from_json(cls, d: dict, where: str) -> "Triangle":
        _check_keys(d, where, ("type", "points", "color"))
        if "points" not in d:
            _fail(f"{where}.points", "missing (three [x, y] points)")
        return cls(_points(d["points"], f"{where}.points", exact_len=3), _color(d.get("color", "#000"), f"{where}.color"))

    def triangle_count(self) -> int:
        return 1

    def emit(self, builder: SceneBuilder) -> None:
        builder.triangles(self.points[None], color=self.color)

    def to_json(self) -> dict:
        return {"type": "triangle", "points": self.points.tolist(), "color": _color_json(self.color)}

    def svg(self, fmt) -> str:
        return f'<path d="{_tri_path(snap(self.points), fmt)}" {_paint(self.color)}/>'


@dataclass
class Mesh(Item):
    """Indexed triangles with one colour per triangle (``colors``) or one for all (``color``)."""

    vertices: np.ndarray
    triangles: np.ndarray
    colors: np.ndarray | None = None
    color: tuple | None = (0.0, 0.0, 0.0, 1.0)
    type: ClassVar[str] = "mesh"

    @classmethod
    def from_json(cls, d: dict, where: str) -> "Mesh":
        _check_keys(d, where, ("type", "vertices", "triangles", "colors", "color"))
        for key in ("vertices", "triangles"):
            if key not in d:
                _fail(f"{where}.{key}", "missing")
        verts = _points(d["vertices"], f"{where}.vertices")
        tris = _indices(d["triangles"], f"{where}.triangles", len(verts))
        if "colors" in d and "color" in d:
            _fail(where, "give either 'colors' (one per triangle) or 'color', not both")
        if "colors" in d:
            return cls(verts, tris, _colors(d["colors"], f"{where}.colors", len(tris)), None)
        return cls(verts, tris, None, _color(d.get("color", "#000"), f"{where}.color"))

    def triangle_count(self) -> int:
        return len(self.triangles)

    def emit(self, builder: SceneBuilder) -> None:
        builder.triangles(self.vertices[self.triangles], colors=self.colors, color=self.color)

    def to_json(self) -> dict:
        out = {"type": "mesh", "vertices": self.vertices.tolist(), "triangles": self.triangles.tolist()}
        if self.colors is not None:
            out["colors"] = [_color_json(c) for c in self.colors.tolist()]
        else:
            out["color"] = _color_json(self.color)
        return out

    def svg(self, fmt) -> str:
        tris = snap(self.vertices)[self.triangles]
        if self.colors is None:
            return f'<path d="{"".join(_tri_path(t, fmt) for t in tris)}" {_paint(self.color)}/>'
        return "\n".join(f'<path d="{_tri_path(t, fmt)}" {_paint(c)}/>' for t, c in zip(tris, self.colors.tolist()))


def _indices(v, where: str, nverts: int) -> np.ndarray:
    if not isinstance(v, (list, tuple, np.ndarray)):
        _fail(where, f"expected a list of [i, j, k] vertex indices, got {_show(v)}")
    a = None
    if len(v) > 64:
        try:
            a = np.asarray(v)
        except (TypeError, ValueError):
            a = None
    if a is None or a.shape != (len(v), 3) or a.dtype.kind not in "iu" or (a.size and (a.min() < 0 or a.max() >= nverts)):
        for k, t in enumerate(v):
            if (not isinstance(t, (list, tuple, np.ndarray)) or len(t) != 3
                    or not all(isinstance(i, (int, np.integer)) and not isinstance(i, (bool, np.bool_))
                               and 0 <= i < nverts for i in t)):
                _fail(f"{where}[{k}]", f"expected three vertex indices in 0..{nverts - 1}, got {_show(t)}")
        a = np.asarray(v, np.int64).reshape(-1, 3)
    return a.astype(np.int64)


def _hairline(width: float, color: tuple) -> tuple[float, tuple]:
    """Widths below 1 px: 1 px wide, alpha scaled by the width (Skia and tiny-skia hairlines)."""
    if width < 1.0:
        return 1.0, (color[0], color[1], color[2], color[3] * width)
    return width, color


def _stroke_paint(rgba, width, cap, join=None, miter_limit=None) -> str:
    text = f'fill="none" {_paint(rgba, "stroke")} stroke-width="{float(format(width, ".9g"))!r}"'
    text += f' stroke-linecap="{cap}"'
    if join is not None:
        text += f' stroke-linejoin="{join}"'
        if join == "miter":
            text += f' stroke-miterlimit="{float(format(miter_limit, ".9g"))!r}"'
    return text


@dataclass
class Line(Item):
    """A straight stroke from ``start`` to ``end`` (JSON "from", "to")."""

    start: tuple
    end: tuple
    width: float = 1.0
    cap: str = "butt"
    color: tuple = (0.0, 0.0, 0.0, 1.0)
    type: ClassVar[str] = "line"

    @classmethod
    def from_json(cls, d: dict, where: str) -> "Line":
        _check_keys(d, where, ("type", "from", "to", "width", "cap", "color"))
        for key in ("from", "to"):
            if key not in d:
                _fail(f"{where}.{key}", "missing ([x, y])")
        return cls(_point(d["from"], f"{where}.from"), _point(d["to"], f"{where}.to"),
                   _number(d.get("width", 1.0), f"{where}.width", 0.0, _LIMIT),
                   _choice(d.get("cap", "butt"), f"{where}.cap", CAPS), _color(d.get("color", "#000"), f"{where}.color"))

    def emit(self, builder: SceneBuilder) -> None:
        width, color = _hairline(self.width, self.color)
        if color[3] > 0:
            builder.polygons(color, stroke_polygons([self.start, self.end], width, cap=self.cap))

    def to_json(self) -> dict:
        return {"type": "line", "from": list(self.start), "to": list(self.end), "width": self.width, "cap": self.cap,
                "color": _color_json(self.color)}

    def svg(self, fmt) -> str:
        (x1, y1), (x2, y2) = self.start, self.end
        return (f'<line x1="{fmt(x1)}" y1="{fmt(y1)}" x2="{fmt(x2)}" y2="{fmt(y2)}" '
                f'{_stroke_paint(self.color, self.width, self.cap)}/>')


@dataclass
class Polyline(Item):
    """A stroked polyline (open, or closed with ``closed``)."""

    points: np.ndarray
    width: float = 1.0
    join: str = "miter"
    cap: str = "butt"
    closed: bool = False
    miter_limit: float = config.STROKE_MITER_LIMIT
    color: tuple = (0.0, 0.0, 0.0, 1.0)
    type: ClassVar[str] = "polyline"

    @classmethod
    def from_json(cls, d: dict, where: str) -> "Polyline":
        _check_keys(d, where, ("type", "points", "width", "join", "cap", "closed", "miter_limit", "color"))
        if "points" not in d:
            _fail(f"{where}.points", "missing (a list of [x, y] points)")
        return cls(_points(d["points"], f"{where}.points", min_len=1),
                   _number(d.get("width", 1.0), f"{where}.width", 0.0, _LIMIT),
                   _choice(d.get("join", "miter"), f"{where}.join", JOINS),
                   _choice(d.get("cap", "butt"), f"{where}.cap", CAPS),
                   _bool(d.get("closed", False), f"{where}.closed"),
                   _number(d.get("miter_limit", config.STROKE_MITER_LIMIT), f"{where}.miter_limit", 1.0, 1e6),
                   _color(d.get("color", "#000"), f"{where}.color"))

    def emit(self, builder: SceneBuilder) -> None:
        width, color = _hairline(self.width, self.color)
        if color[3] > 0:
            builder.polygons(color, stroke_polygons(self.points, width, cap=self.cap, join=self.join,
                                                    closed=self.closed, miter_limit=self.miter_limit))

    def to_json(self) -> dict:
        return {"type": "polyline", "points": self.points.tolist(), "width": self.width, "join": self.join,
                "cap": self.cap, "closed": self.closed, "miter_limit": self.miter_limit,
                "color": _color_json(self.color)}

    def svg(self, fmt) -> str:
        pts = " ".join(f"{fmt(x)},{fmt(y)}" for x, y in self.points.tolist())
        tag = "polygon" if self.closed else "polyline"
        return f'<{tag} points="{pts}" {_stroke_paint(self.color, self.width, self.cap, self.join, self.miter_limit)}/>'


@dataclass
class PathItem(Item):
    """A filled SVG path (rasterized by glyphmask.raster.fill_masks, the edge-flag fill)."""

    d: str
    fill_rule: str = "nonzero"
    color: tuple = (0.0, 0.0, 0.0, 1.0)
    path: Path | None = field(default=None, repr=False, compare=False)
    type: ClassVar[str] = "path"

    def __post_init__(self):
        if self.path is None:
            self.path = Path.from_svg(self.d)

    @classmethod
    def from_json(cls, d: dict, where: str) -> "PathItem":
        _check_keys(d, where, ("type", "d", "fill_rule", "color"))
        if not isinstance(d.get("d"), str):
            _fail(f"{where}.d", f"expected SVG path data (a string), got {_show(d.get('d'))}")
        try:
            path = Path.from_svg(d["d"])
        except ValueError as e:
            raise SceneError(f"{where}.d: {e}") from None
        if len(path.points):
            big = ~(np.abs(path.points) <= _LIMIT).all(axis=1)
            if big.any():
                k = int(np.argmax(big))
                _fail(f"{where}.d", f"point {k} is {_show(path.points[k].tolist())}, expected coordinates "
                                    f"within +-{_LIMIT:g}")
        return cls(d["d"], _choice(d.get("fill_rule", "nonzero"), f"{where}.fill_rule", ("nonzero", "evenodd")),
                   _color(d.get("color", "#000"), f"{where}.color"), path)

    def emit(self, builder: SceneBuilder) -> None:
        from .raster import fill_masks

        bounds = self.path.bounds()
        if bounds is None or self.color[3] <= 0:
            return
        x0, y0, x1, y1 = bounds
        left, top = max(int(math.floor(max(x0, -1.0))), 0), max(int(math.floor(max(y0, -1.0))), 0)
        right = min(int(math.ceil(min(x1, builder.width + 1.0))), builder.width)
        bottom = min(int(math.ceil(min(y1, builder.height + 1.0))), builder.height)
        if right <= left or bottom <= top:
            return
        masks = fill_masks(self.path, right - left, bottom - top, fill_rule=self.fill_rule, samples=builder.samples,
                           transform=(1, 0, 0, 1, -left, -top))
        builder.masks(self.color, masks, top, left)

    def to_json(self) -> dict:
        return {"type": "path", "d": self.d, "fill_rule": self.fill_rule, "color": _color_json(self.color)}

    def svg(self, fmt) -> str:
        d = self.d.replace("&", "&amp;").replace('"', "&quot;").replace("<", "&lt;")
        return f'<path d="{d}" fill-rule="{self.fill_rule}" {_paint(self.color)}/>'


@dataclass
class TextItem(Item):
    """Text laid out with glyphmask.layout_text and drawn through the subpixel glyph cache.

    The item is one shape (the glyphs' coverage as sample masks), so it
    composites like any other item. ``to_svg`` writes ``<text>`` with one
    ``<tspan>`` per laid-out line, at glyphmask's line positions, so an SVG
    renderer shapes and rasterizes the same lines itself.
    """

    text: str
    font: str = "DejaVuSans"
    size: float = 16.0
    at: tuple | None = None
    color: tuple = (0.0, 0.0, 0.0, 1.0)
    max_width: float | None = None
    align: str = "left"
    line_height: float = 1.0
    letter_spacing: float = 0.0
    type: ClassVar[str] = "text"

    @classmethod
    def from_json(cls, d: dict, where: str) -> "TextItem":
        from .font import resolve_font
        from .layout import MAX_SIZE

        _check_keys(d, where, ("type", "text", "font", "size", "at", "color", "max_width", "align", "line_height",
                               "letter_spacing"))
        text = d.get("text")
        if not isinstance(text, str) or len(text) > config.SCENE_MAX_TEXT:
            _fail(f"{where}.text", f"expected a string of at most {config.SCENE_MAX_TEXT} characters, "
                                   f"got {_show(text)}")
        font = d.get("font", "DejaVuSans")
        if not isinstance(font, str) or os.sep in font or "/" in font:
            _fail(f"{where}.font", f"expected a bundled font name (see 'glyphmask fonts'), got {_show(font)}")
        try:
            resolve_font(font)
        except (ValueError, FileNotFoundError) as e:
            raise SceneError(f"{where}.font: {e}") from None
        size = _number(d.get("size", 16.0), f"{where}.size", 0.0, MAX_SIZE)
        if size <= 0:
            _fail(f"{where}.size", f"expected a number of px per em in (0, {MAX_SIZE:g}], got {_show(size)}")
        at = None if d.get("at") is None else _point(d["at"], f"{where}.at")
        mw = d.get("max_width")
        mw = None if mw is None else _number(mw, f"{where}.max_width", 1e-9, _LIMIT)
        return cls(text, font, size, at, _color(d.get("color", "#000"), f"{where}.color"), mw,
                   _choice(d.get("align", "left"), f"{where}.align", ("left", "center", "right")),
                   _number(d.get("line_height", 1.0), f"{where}.line_height", 1e-9, 100.0),
                   _number(d.get("letter_spacing", 0.0), f"{where}.letter_spacing", -10000.0, 10000.0))

    def _origin(self) -> tuple:
        return self.at if self.at is not None else (0.0, self.size)

    def layout(self):
        from .font import resolve_font
        from .layout import layout_text

        return layout_text(self.text, resolve_font(self.font), self.size, origin=self._origin(),
                           max_width=self.max_width, align=self.align, line_height=self.line_height,
                           letter_spacing=self.letter_spacing)

    def font_file(self) -> str:
        from .font import resolve_font

        return resolve_font(self.font).path

    def emit(self, builder: SceneBuilder) -> None:
        from .text import glyphs_coverage

        lay = self.layout()
        if self.color[3] <= 0 or lay.ink_bounds is None:
            return
        x0, y0, x1, y1 = lay.ink_bounds
        left, top = max(math.floor(x0) - 1, 0), max(math.floor(y0) - 1, 0)
        right, bottom = min(math.ceil(x1) + 1, builder.width), min(math.ceil(y1) + 1, builder.height)
        if right <= left or bottom <= top:
            return
        cov = glyphs_coverage(lay.glyph_list(), lay.size, right - left, bottom - top, samples=builder.samples,
                              dx=-left, dy=-top)
        builder.coverage(self.color, cov, top, left)

    def to_json(self) -> dict:
        out = {"type": "text", "text": self.text, "font": self.font, "size": self.size}
        if self.at is not None:
            out["at"] = list(self.at)
        out["color"] = _color_json(self.color)
        if self.max_width is not None:
            out["max_width"] = self.max_width
        if self.align != "left":
            out["align"] = self.align
        if self.line_height != 1.0:
            out["line_height"] = self.line_height
        if self.letter_spacing:
            out["letter_spacing"] = self.letter_spacing
        return out

    def svg(self, fmt) -> str:
        from xml.sax.saxutils import escape

        from .font import resolve_font

        lay = self.layout()
        font = resolve_font(self.font)
        spans = []
        for line in lay.lines:
            chunk = lay.text[line.start:line.end]
            if chunk:
                spans.append(f'<tspan x="{fmt(line.x)}" y="{fmt(line.baseline)}">{escape(chunk)}</tspan>')
        extra = f' letter-spacing="{fmt(self.letter_spacing)}"' if self.letter_spacing else ""
        return (f'<text font-family="{escape(font.family)}" font-size="{fmt(self.size)}"{extra} '
                f'xml:space="preserve" {_paint(self.color)}>{"".join(spans)}</text>')


for _cls in (Triangle, Mesh, Line, Polyline, PathItem, TextItem):
    register_item_type(_cls.type, _cls)


# -- the scene ----------------------------------------------------------------------

def _f32(v: float) -> str:
    """The shortest decimal that reads back as float32(v): what tiny-skia will use."""
    return np.format_float_positional(np.float32(v), unique=True, trim="-")


@dataclass
class Scene:
    """A canvas and items drawn in order. Load with Scene.from_json (dict, JSON text or file path).

    >>> s = Scene.from_json({"width": 4, "height": 4, "items": [
    ...     {"type": "triangle", "points": [[0, 0], [4, 0], [0, 4]], "color": "#000"}]})
    >>> s.render().array[0, 0].tolist(), s.render().array[3, 3].tolist()
    ([0, 0, 0, 255], [0, 0, 0, 0])
    """

    width: int
    height: int
    items: list = field(default_factory=list)
    background: tuple | None = None
    samples: int = 16
    compositing: str = "source-over"
    edge_masks: str | None = None

    @classmethod
    def from_json(cls, data) -> "Scene":
        """A Scene from a dict, JSON text, bytes, or a path to a JSON file."""
        if isinstance(data, Scene):
            return data
        if isinstance(data, (bytes, bytearray)):
            data = data.decode("utf-8")
        if isinstance(data, os.PathLike) or (isinstance(data, str) and not data.lstrip().startswith("{")):
            with open(data, "r", encoding="utf-8") as f:
                data = f.read()
        if isinstance(data, str):
            try:
                data = json.loads(data)
            except json.JSONDecodeError as e:
                raise SceneError(f"scene: invalid JSON at line {e.lineno} column {e.colno}: {e.msg}") from None
        if not isinstance(data, dict):
            _fail("scene", f"expected a JSON object, got {_show(data)}")
        _check_keys(data, "scene", ("width", "height", "background", "samples", "compositing", "edge_masks", "items"))
        for key in ("width", "height"):
            if key not in data:
                _fail(key, f"missing (an integer in 1..{config.SCENE_MAX_SIDE})")
        w = _integer(data["width"], "width", 1, config.SCENE_MAX_SIDE)
        h = _integer(data["height"], "height", 1, config.SCENE_MAX_SIDE)
        bg = None if data.get("background") is None else _color(data["background"], "background")
        samples = data.get("samples", 16)
        if samples not in config.SAMPLE_COUNTS or isinstance(samples, bool):
            _fail("samples", f"expected one of {', '.join(map(str, config.SAMPLE_COUNTS))}, got {_show(samples)}")
        comp = _choice(data.get("compositing", "source-over"), "compositing", COMPOSITING)
        em = data.get("edge_masks")
        if em is not None:
            _choice(em, "edge_masks", EDGE_MASKS)
        raw = data.get("items", [])
        if not isinstance(raw, list):
            _fail("items", f"expected a list of items, got {_show(raw)}")
        items = [_load_item(d, f"items[{k}]") for k, d in enumerate(raw)]
        scene = cls(w, h, items, bg, int(samples), comp, em)
        scene.check_limits()
        return scene

    def check_limits(self) -> None:
        count = sum(it.triangle_count() for it in self.items)
        if count > config.SCENE_MAX_TRIANGLES:
            _fail("items", f"{count} triangles, at most {config.SCENE_MAX_TRIANGLES:,} are allowed")

    def to_json(self) -> dict:
        out: dict = {"width": self.width, "height": self.height}
        if self.background is not None:
            out["background"] = _color_json(self.background)
        out.update(samples=self.samples, compositing=self.compositing)
        if self.edge_masks is not None:
            out["edge_masks"] = self.edge_masks
        out["items"] = [it.to_json() for it in self.items]
        return out

    def font_files(self) -> list[str]:
        """Font files the text items use (for an SVG renderer: resvg's font_files)."""
        return sorted({it.font_file() for it in self.items if isinstance(it, TextItem)})

    def to_svg(self) -> str:
        """The equivalent SVG: width, height and viewBox equal the pixel size (identity transform),
        coordinates written as the float32 values a float32 renderer reads back.

        >>> print(Scene(2, 2, [Triangle(np.array([[0., 0], [2, 0], [0, 2]]), (1., 0, 0, .5))]).to_svg())
        <svg xmlns="http://www.w3.org/2000/svg" width="2" height="2" viewBox="0 0 2 2">
        <path d="M0 0L2 0L0 2Z" fill="#ff0000" fill-opacity="0.5"/>
        </svg>
        """
        lines = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{self.width}" height="{self.height}" '
                 f'viewBox="0 0 {self.width} {self.height}">']
        if self.compositing == "samples":
            lines.append("<!-- compositing: samples (per-sample resolve); SVG composites shapes source-over -->")
        if self.background is not None:
            lines.append(f'<rect width="{self.width}" height="{self.height}" {_paint(self.background)}/>')
        lines += [it.svg(_f32) for it in self.items]
        lines.append("</svg>")
        return "\n".join(lines)

    def render(self, **options) -> Image:
        return render_scene(self, **options)


def _load_item(d, where: str):
    if not isinstance(d, dict):
        _fail(where, f"expected an object with a 'type', got {_show(d)}")
    kind = d.get("type")
    if kind not in ITEM_TYPES:
        _fail(f"{where}.type", f"expected one of {', '.join(map(repr, sorted(ITEM_TYPES)))}, got {_show(kind)}")
    return ITEM_TYPES[kind].from_json(d, where)


def load_scene(scene) -> Scene:
    """A Scene from a Scene, dict, JSON text or file path (validated)."""
    return Scene.from_json(scene)


def _emit_triangles(builder: SceneBuilder, items: list) -> None:
    builder.triangles(np.array([it.points for it in items]), colors=np.array([it.color for it in items]))


def render_scene(scene, *, edge_masks: str | None = None, compositing: str | None = None, samples: int | None = None,
                 tiling: bool = True, tile: int | None = None, stats: Stats | None = None) -> Image:
    """Render a scene (Scene, dict, JSON text or file path) to an RGBA Image.

    Keywords override the scene's fields; ``tiling=False`` turns off tile and
    pixel skipping (for measurement); ``stats`` (a Stats) receives the work
    counters.

    >>> img = render_scene({"width": 3, "height": 1, "background": "#fff", "items": [
    ...     {"type": "line", "from": [0, 0.5], "to": [3, 0.5], "width": 0.5, "color": "#000"}]})
    >>> img.array[0, 1].tolist()   # a hairline: 1 px wide at half alpha
    [128, 128, 128, 255]
    """
    sc = load_scene(scene)
    _check_render_options(edge_masks, samples, compositing)
    n = samples or sc.samples
    comp = compositing or sc.compositing
    mode = edge_masks or sc.edge_masks or config.SCENE_EDGE_MASKS
    tile = _integer(tile, "tile", 1, 4096) if tile is not None else config.SCENE_TILE
    bg = sc.background
    if bg is not None:  # back to parse_color's input form: 0..255 channels, alpha as a float
        bg = (round(bg[0] * 255), round(bg[1] * 255), round(bg[2] * 255), float(bg[3]))
    canvas = Canvas(sc.width, sc.height, background=bg)
    builder = SceneBuilder(sc.width, sc.height, n)
    run: list = []  # consecutive triangle items go to the builder as one batch (one shape each)
    for it in sc.items:
        if type(it) is Triangle:
            run.append(it)
            continue
        if run:
            _emit_triangles(builder, run)
            run = []
        it.emit(builder)
    if run:
        _emit_triangles(builder, run)
    _run(builder, edge_masks=mode, tiling=tiling, tile=tile, stats=stats, canvas=canvas.data, compositing=comp)
    return canvas.to_image()


# -- command line ------------------------------------------------------------------

def add_scene_subcommand(subparsers) -> None:
    """Add ``glyphmask scene SCENE.json -o OUT.png`` to an argparse subparsers object."""
    s = subparsers.add_parser("scene", help="render a JSON scene (triangles, meshes, lines, paths) to PNG")
    s.add_argument("scene", help="scene JSON file, or - to read stdin")
    s.add_argument("-o", "--output", required=True, help="output image (.png or .webp)")
    s.add_argument("--edge-masks", choices=EDGE_MASKS, default=None, help="override the scene's edge_masks")
    s.add_argument("--compositing", choices=COMPOSITING, default=None, help="override the scene's compositing")
    s.add_argument("--samples", type=int, choices=config.SAMPLE_COUNTS, default=None, help="override the scene's samples")
    s.add_argument("--svg", default=None, help="also write the equivalent SVG here")
    s.add_argument("--stats", action="store_true", help="print the work counters as JSON on stdout")
    s.set_defaults(run=scene_command)


def scene_command(args) -> int:
    """Run ``glyphmask scene``: args.scene (path or -), args.output; optional edge_masks, compositing, samples,
    svg, stats. Bad input raises ValueError (the CLI prints it and exits 2)."""
    src = sys.stdin.read() if args.scene == "-" else args.scene
    sc = load_scene(os.fspath(src) if not isinstance(src, str) else src)
    stats = Stats()
    img = render_scene(sc, edge_masks=getattr(args, "edge_masks", None), compositing=getattr(args, "compositing", None),
                       samples=getattr(args, "samples", None), stats=stats)
    img.save(args.output)
    if getattr(args, "svg", None):
        with open(args.svg, "w", encoding="utf-8") as f:
            f.write(sc.to_svg() + "\n")
    if getattr(args, "stats", False):
        print(json.dumps(stats.as_dict()))
    return 0
