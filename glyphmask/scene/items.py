"""Scene items: the item types, their JSON form and validation, and how each draws into the builder.

Each item is one shape of the scene (drawn in order; the batch items
"triangles" and "lines" are one shape per primitive). ``from_json`` checks
every field (SceneError naming it), ``emit`` draws into a
glyphmask.tiler.primitives.SceneBuilder, ``to_json`` writes the JSON form
back, ``svg`` the equivalent SVG (glyphmask.scene.svg), ``cost`` counts the
primitives it emits (the scene's limit) and ``bounds`` its pixel box (the
work estimate).

Runs of many small items (consecutive "triangle" or "line" items) are loaded,
bounded and drawn in bulk: ``from_json_many`` checks a run with whole-array
operations (falling back to the per-item checks, and their messages, when
anything is wrong), ``emit_many`` draws it as one block of primitives,
``bounds_many`` and ``cost_many`` bound it from the same arrays.
"""

from __future__ import annotations

import contextlib
import functools
import gc
import math
import operator
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from itertools import repeat
from typing import Any, ClassVar

import numpy as np

from .. import config
from ..kernels.tiles import KIND_DISC, KIND_POLYGON
from ..path import Path
from ..tiler.primitives import SceneBuilder
from ..tiler.stroke import CAPS, JOINS, hairline, segment_quads, stroke_pieces
from . import validate as check
from .svg import item_svg
from .validate import LIMIT, SceneError

__all__ = [
    "ITEM_TYPES",
    "Item",
    "Line",
    "Lines",
    "Mesh",
    "PathItem",
    "Polyline",
    "Triangle",
    "Triangles",
    "fill_path",
    "register_item_type",
]

#: Item type name -> class.
ITEM_TYPES: dict[str, type] = {}


def register_item_type(name: str, cls: type) -> type:
    """Make ``{"type": name, ...}`` items load as ``cls``.

    ``cls`` provides ``from_json(data: dict, where: str) -> item`` (raise
    SceneError naming ``where + ".field"``), and items provide ``to_json()
    -> dict``, ``svg(fmt) -> str`` (SVG elements; ``fmt(v)`` formats a
    coordinate), ``emit(builder: SceneBuilder) -> None`` (draw into the
    builder) and optionally ``cost() -> int`` (primitives, default
    ``triangle_count()``) and ``bounds()`` (x0, y0, x1, y1 or None).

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

    def cost(self) -> int:
        """Primitives this item draws (what the scene's SCENE_MAX_TRIANGLES limit counts)."""
        return max(self.triangle_count(), 1)

    def bounds(self):
        """(x0, y0, x1, y1) in px that the item may touch, or None when unknown (the whole canvas)."""
        return None

    def emit(self, builder: SceneBuilder) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    def to_json(self) -> dict:  # pragma: no cover - abstract
        raise NotImplementedError

    def svg(self, fmt: Callable[[float], str]) -> str:
        """SVG elements for this item; ``fmt(v)`` formats a coordinate. Built-in types: glyphmask.scene.svg."""
        return item_svg(self, fmt)


def _color_json(rgba) -> Any:
    vals = [round(c * 255) for c in rgba]
    if all(abs(c * 255 - v) < 1e-9 for c, v in zip(rgba, vals)):
        return "#" + "".join(f"{v:02x}" for v in (vals if vals[3] != 255 else vals[:3]))
    return [vals[0], vals[1], vals[2], float(rgba[3])]


def _colors_json(rgba: np.ndarray) -> list:
    return [_color_json(c) for c in rgba.tolist()]


def _box(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """(N, 4) boxes x0, y0, x1, y1 from per-primitive minima and maxima (N, 2)."""
    return np.concatenate([lo, hi], axis=1)


def _batch_colors(d: dict, where: str, count: int) -> np.ndarray:
    if "colors" in d and "color" in d:
        check.fail(where, "give either 'colors' (one per primitive) or 'color', not both")
    if "colors" in d:
        return check.colors(d["colors"], f"{where}.colors", count)
    return np.tile(np.array(check.color(d.get("color", "#000"), f"{where}.color")), (count, 1))


def _bulk(from_json_many):
    """Runs a bulk loader with the cyclic garbage collector paused: the 10k small objects a run makes (tuples,
    field dicts, items; none in a cycle) otherwise trigger collections that walk every live object, the
    caller's item dicts included; that was 60 % of loading 10k "line" dicts and half of 10k "triangle" ones."""

    @functools.wraps(from_json_many)
    def load(cls, ds: list, first: int):
        with _gc_paused():
            return from_json_many(cls, ds, first)

    return load


@contextlib.contextmanager
def _gc_paused():
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()


class _Run:
    """The items of ``cls`` one bulk load checked (consecutive, in order), held as the arrays they are drawn,
    bounded and counted from; the item objects are made only when someone reads them (``items``: a loaded
    Scene's items), once, their fields from these arrays (``cls._fields(run)``: field dicts).

    The items are frozen dataclasses and their arrays views of these, so the arrays stay what the items
    say; ``arrays(items)`` returns them for the run itself or exactly its items in order (else None).
    """

    def __init__(self, cls, arrays: tuple):
        self.cls, self._arrays = cls, arrays
        self._items: tuple | None = None

    def __len__(self) -> int:
        return len(self._arrays[0])

    @property
    def items(self) -> tuple:
        """The item objects, made on the first read without __init__ (the values are checked already): each
        item's __dict__ is set whole, in a C loop."""
        if self._items is None:
            with _gc_paused():  # as the bulk loaders (_bulk)
                fields = self.cls._fields(self)
                items = list(map(object.__new__, repeat(self.cls, len(fields))))
                deque(map(object.__setattr__, items, repeat("__dict__"), fields), 0)
                self._items = tuple(items)
        return self._items

    @staticmethod
    def arrays(items):
        if isinstance(items, _Run):
            return items._arrays
        run = items[0].__dict__.get("_run")
        if run is None or len(run) != len(items) or not all(map(operator.is_, items, run.items)):
            return None
        return run._arrays


def _required(ds: list, *names: str) -> list | None:
    """Each dict's value of ``names`` (a tuple of values for several), or None when a dict lacks one."""
    if not all(all(map(operator.contains, ds, repeat(name))) for name in names):
        return None
    return list(map(operator.itemgetter(*names), ds))


def _triangle_points(v, where: str) -> np.ndarray:
    """(T, 3, 2) triangles from nested lists or an array; errors name the triangle and point."""
    if not isinstance(v, (list, tuple, np.ndarray)):
        check.bad(where, v, "a list of triangles ([[x, y], [x, y], [x, y]])")
    a = check.numbers_fast(v, (len(v), 3, 2))
    if a is not None:
        return a
    return np.array([check.points(t, f"{where}[{k}]", exact_len=3) for k, t in enumerate(v)], np.float64).reshape(
        -1, 3, 2
    )


@dataclass(frozen=True)
class Triangle(Item):
    """A filled triangle.

    >>> Triangle.from_json({"points": [[0, 0], [4, 0], [0, 4]], "color": "#f00"}, "items[0]").color
    (1.0, 0.0, 0.0, 1.0)
    """

    points: np.ndarray
    color: tuple = (0.0, 0.0, 0.0, 1.0)
    type: ClassVar[str] = "triangle"
    _KEYS: ClassVar[frozenset] = frozenset(("type", "points", "color"))

    @classmethod
    def from_json(cls, d: dict, where: str) -> Triangle:
        check.check_keys(d, where, ("type", "points", "color"))
        if "points" not in d:
            check.fail(f"{where}.points", "missing (three [x, y] points)")
        return cls(
            check.points(d["points"], f"{where}.points", exact_len=3),
            check.color(d.get("color", "#000"), f"{where}.color"),
        )

    @classmethod
    @_bulk
    def from_json_many(cls, ds: list, first: int) -> list | _Run:
        """Items ``first``, ``first + 1``, ... of the scene, all "triangle" dicts, checked in bulk: a _Run, or
        the items (a list) when the per-item checks had to name a problem."""
        n = len(ds)
        pts = cols = None
        raw = _required(ds, "points") if check.keys_fast(ds, cls._KEYS) else None
        if raw is not None:
            pts = check.numbers_fast(raw, (n, 3, 2))
            cols = check.colors_fast([d.get("color", "#000000") for d in ds], n)  # "#000" in the form colors_fast reads
        if pts is None or cols is None:  # something is wrong: the per-item checks name it
            return [cls.from_json(d, f"items[{first + k}]") for k, d in enumerate(ds)]
        return _Run(cls, (pts, cols))

    @staticmethod
    def _fields(run: _Run) -> list:
        pts, cols = run._arrays
        return [{"points": p, "color": c, "_run": run} for p, c in zip(pts, map(tuple, cols.tolist()))]

    def triangle_count(self) -> int:
        return 1

    @staticmethod
    def cost_many(items: list) -> int:
        return len(items)

    def bounds(self):
        return (*self.points.min(axis=0).tolist(), *self.points.max(axis=0).tolist())

    @staticmethod
    def _arrays(items: list):
        arrays = _Run.arrays(items)
        if arrays is None:
            arrays = (
                np.array([it.points for it in items], np.float64),
                np.array([it.color for it in items], np.float64),
            )
        return arrays

    @staticmethod
    def bounds_many(items: list) -> np.ndarray:
        pts = Triangle._arrays(items)[0]
        return _box(pts.min(axis=1), pts.max(axis=1))

    def emit(self, builder: SceneBuilder) -> None:
        builder.triangles(self.points[None], color=self.color)

    @staticmethod
    def emit_many(items: list, builder: SceneBuilder) -> None:
        pts, cols = Triangle._arrays(items)
        builder.triangles(pts, colors=cols)

    def to_json(self) -> dict:
        return {"type": "triangle", "points": self.points.tolist(), "color": _color_json(self.color)}


@dataclass
class Triangles(Item):
    """Many filled triangles in one item: ``points`` (T, 3, 2), ``colors`` (T, 4) straight RGBA in 0..1.

    Each triangle is its own shape, as the same triangles given as "triangle"
    items: ``{"type": "triangles", "points": [[[x, y], [x, y], [x, y]], ...],
    "colors": [...] (one per triangle) or "color": c}``; a Python caller may pass
    numpy arrays for points and colours.
    """

    points: np.ndarray
    colors: np.ndarray
    type: ClassVar[str] = "triangles"

    @classmethod
    def from_json(cls, d: dict, where: str) -> Triangles:
        check.check_keys(d, where, ("type", "points", "colors", "color"))
        if "points" not in d:
            check.fail(f"{where}.points", "missing (a list of triangles)")
        pts = _triangle_points(d["points"], f"{where}.points")
        return cls(pts, _batch_colors(d, where, len(pts)))

    def triangle_count(self) -> int:
        return len(self.points)

    def bounds(self):
        if not len(self.points):
            return None
        return (*self.points.min(axis=(0, 1)).tolist(), *self.points.max(axis=(0, 1)).tolist())

    def emit(self, builder: SceneBuilder) -> None:
        builder.triangles(self.points, colors=self.colors)

    def to_json(self) -> dict:
        return {"type": "triangles", "points": self.points.tolist(), "colors": _colors_json(self.colors)}


@dataclass
class Mesh(Item):
    """Indexed triangles with one colour per triangle (``colors``) or one for all (``color``)."""

    vertices: np.ndarray
    triangles: np.ndarray
    colors: np.ndarray | None = None
    color: tuple | None = (0.0, 0.0, 0.0, 1.0)
    type: ClassVar[str] = "mesh"

    @classmethod
    def from_json(cls, d: dict, where: str) -> Mesh:
        check.check_keys(d, where, ("type", "vertices", "triangles", "colors", "color"))
        for key in ("vertices", "triangles"):
            if key not in d:
                check.fail(f"{where}.{key}", "missing")
        verts = check.points(d["vertices"], f"{where}.vertices")
        tris = check.indices(d["triangles"], f"{where}.triangles", len(verts))
        if "colors" in d and "color" in d:
            check.fail(where, "give either 'colors' (one per triangle) or 'color', not both")
        if "colors" in d:
            return cls(verts, tris, check.colors(d["colors"], f"{where}.colors", len(tris)), None)
        return cls(verts, tris, None, check.color(d.get("color", "#000"), f"{where}.color"))

    def triangle_count(self) -> int:
        return len(self.triangles)

    def bounds(self):
        if not len(self.triangles):
            return None
        used = self.vertices[np.unique(self.triangles)]
        return (*used.min(axis=0).tolist(), *used.max(axis=0).tolist())

    def emit(self, builder: SceneBuilder) -> None:
        builder.triangles(self.vertices[self.triangles], colors=self.colors, color=self.color)

    def to_json(self) -> dict:
        out = {"type": "mesh", "vertices": self.vertices.tolist(), "triangles": self.triangles.tolist()}
        if self.colors is not None:
            out["colors"] = _colors_json(self.colors)
        else:
            out["color"] = _color_json(self.color)
        return out


def _emit_segments(
    builder: SceneBuilder, p0: np.ndarray, p1: np.ndarray, widths: np.ndarray, caps: np.ndarray, rgba: np.ndarray
) -> None:
    """Segments (one shape each) as mask-core primitives: a quad (four half-planes; square caps extend it),
    plus two discs for round caps. Hairlines are 1 px wide at alpha times width."""
    widths, alpha = hairline(widths, rgba[:, 3], getattr(builder, "scale", 1.0))  # scale: under a transform
    keep = (alpha > 0) & (widths > 0)
    if not keep.all():
        p0, p1, widths, caps, rgba = p0[keep], p1[keep], widths[keep], caps[keep], rgba[keep]
        alpha = alpha[keep]
    n = len(p0)
    if not n:
        return
    rgba = np.concatenate([rgba[:, :3], alpha[:, None]], axis=1)
    half = 0.5 * widths
    quads = segment_quads(p0, p1, half, caps == 1)
    rnd = caps == 2
    count = 1 + 2 * rnd.astype(np.int64)  # primitives per segment
    start = np.zeros(n, np.int64)
    np.cumsum(count[:-1], out=start[1:])
    kinds = np.full(int(count.sum()), KIND_DISC, np.int64)
    kinds[start] = KIND_POLYGON
    discs = np.zeros((0, 3))
    if rnd.any():
        ends = np.stack([p0[rnd], p1[rnd]], axis=1).reshape(-1, 2)
        discs = np.concatenate([ends, np.repeat(half[rnd], 2)[:, None]], axis=1)
    builder.prims(kinds, np.repeat(np.arange(n), count), quads.reshape(-1, 2), np.full(n, 4), discs, rgba)


def _segment_boxes(p0, p1, widths, caps) -> np.ndarray:
    # the stroke lies within half the (hairline-widened) width of the segment; square corners reach sqrt(2) times it
    r = (0.5 * np.maximum(widths, 1.0) * np.where(caps == 1, math.sqrt(2.0), 1.0))[:, None]
    return _box(np.minimum(p0, p1) - r, np.maximum(p0, p1) + r)


_CAP_CODE = {c: k for k, c in enumerate(CAPS)}


@dataclass(frozen=True)
class Line(Item):
    """A straight stroke from ``start`` to ``end`` (JSON "from", "to")."""

    start: tuple
    end: tuple
    width: float = 1.0
    cap: str = "butt"
    color: tuple = (0.0, 0.0, 0.0, 1.0)
    type: ClassVar[str] = "line"
    _KEYS: ClassVar[frozenset] = frozenset(("type", "from", "to", "width", "cap", "color"))

    @classmethod
    def from_json(cls, d: dict, where: str) -> Line:
        check.check_keys(d, where, ("type", "from", "to", "width", "cap", "color"))
        for key in ("from", "to"):
            if key not in d:
                check.fail(f"{where}.{key}", "missing ([x, y])")
        return cls(
            check.point(d["from"], f"{where}.from"),
            check.point(d["to"], f"{where}.to"),
            check.number(d.get("width", 1.0), f"{where}.width", 0.0, LIMIT),
            check.choice(d.get("cap", "butt"), f"{where}.cap", CAPS),
            check.color(d.get("color", "#000"), f"{where}.color"),
        )

    @classmethod
    @_bulk
    def from_json_many(cls, ds: list, first: int) -> list | _Run:
        """Items ``first``, ``first + 1``, ... of the scene, all "line" dicts, checked in bulk (as Triangle's)."""
        n = len(ds)
        ends = widths = cols = None
        raw = _required(ds, "from", "to") if check.keys_fast(ds, cls._KEYS) else None
        if raw is not None:
            ends = check.numbers_fast(raw, (n, 2, 2))
            widths = check.numbers_fast([d.get("width", 1.0) for d in ds], (n,))
            caps = [d.get("cap", "butt") for d in ds]
            cols = check.colors_fast([d.get("color", "#000000") for d in ds], n)  # "#000" in the form colors_fast reads
            if widths is not None and not (
                np.all(widths >= 0) and all(type(c) is str for c in caps) and set(caps) <= set(CAPS)
            ):  # unhashable caps: the per-item checks
                widths = None
        if ends is None or widths is None or cols is None:  # something is wrong: the per-item checks name it
            return [cls.from_json(d, f"items[{first + k}]") for k, d in enumerate(ds)]
        codes = np.fromiter(map(_CAP_CODE.__getitem__, caps), np.int64, n)
        return _Run(cls, (ends[:, 0], ends[:, 1], widths, codes, cols))

    @staticmethod
    def _fields(run: _Run) -> list:
        p0, p1, widths, codes, cols = run._arrays
        caps = map(CAPS.__getitem__, codes.tolist())
        rows = zip(map(tuple, p0.tolist()), map(tuple, p1.tolist()), widths.tolist(), caps, map(tuple, cols.tolist()))
        return [{"start": a, "end": b, "width": w, "cap": c, "color": col, "_run": run} for a, b, w, c, col in rows]

    def cost(self) -> int:
        return 3 if self.cap == "round" else 1

    @staticmethod
    def cost_many(items: list) -> int:
        arrays = _Run.arrays(items)
        if arrays is None:
            return sum(it.cost() for it in items)
        return len(items) + 2 * int(np.count_nonzero(arrays[3] == _CAP_CODE["round"]))

    def bounds(self):
        return tuple(Line.bounds_many([self])[0].tolist())

    @staticmethod
    def _arrays(items: list):
        """(p0, p1, widths, cap codes, colours) of the items."""
        arrays = _Run.arrays(items)
        if arrays is None:
            ends = np.array([(it.start, it.end) for it in items], np.float64).reshape(-1, 2, 2)
            arrays = (
                ends[:, 0],
                ends[:, 1],
                np.array([it.width for it in items], np.float64),
                np.array([_CAP_CODE[it.cap] for it in items], np.int64),
                np.array([it.color for it in items], np.float64),
            )
        return arrays

    @staticmethod
    def bounds_many(items: list) -> np.ndarray:
        return _segment_boxes(*Line._arrays(items)[:4])

    def emit(self, builder: SceneBuilder) -> None:
        Line.emit_many([self], builder)

    @staticmethod
    def emit_many(items: list, builder: SceneBuilder) -> None:
        _emit_segments(builder, *Line._arrays(items))

    def to_json(self) -> dict:
        return {
            "type": "line",
            "from": list(self.start),
            "to": list(self.end),
            "width": self.width,
            "cap": self.cap,
            "color": _color_json(self.color),
        }


@dataclass
class Lines(Item):
    """Many straight strokes in one item: ``segments`` (N, 2, 2) end points, ``widths`` (N,), ``colors`` (N, 4)
    straight RGBA in 0..1, one ``cap`` for all.

    Each segment is its own shape, as the same segments given as "line" items:
    ``{"type": "lines", "segments": [[[x0, y0], [x1, y1]], ...], "width": w or
    "widths": [...], "colors": [...] or "color": c, "cap": "butt"}``; a Python
    caller may pass numpy arrays.
    """

    segments: np.ndarray
    widths: np.ndarray
    colors: np.ndarray
    cap: str = "butt"
    type: ClassVar[str] = "lines"

    @classmethod
    def from_json(cls, d: dict, where: str) -> Lines:
        check.check_keys(d, where, ("type", "segments", "width", "widths", "cap", "colors", "color"))
        segs = d.get("segments")
        if not isinstance(segs, (list, tuple, np.ndarray)):
            check.bad(f"{where}.segments", segs, "a list of segments ([[x0, y0], [x1, y1]])")
        n = len(segs)
        a = check.numbers_fast(segs, (n, 2, 2))
        if a is None:
            a = np.array(
                [check.points(s, f"{where}.segments[{k}]", exact_len=2) for k, s in enumerate(segs)], np.float64
            ).reshape(-1, 2, 2)
        if "width" in d and "widths" in d:
            check.fail(where, "give either 'widths' (one per segment) or 'width', not both")
        if "widths" in d:
            v = d["widths"]
            w = check.numbers_fast(v, (n,)) if isinstance(v, (list, tuple, np.ndarray)) and len(v) == n else None
            if w is None or not np.all(w >= 0):
                if not isinstance(v, (list, tuple, np.ndarray)) or len(v) != n:
                    check.bad(f"{where}.widths", v, f"{n} widths (one per segment)")
                w = np.array([check.number(x, f"{where}.widths[{k}]", 0.0, LIMIT) for k, x in enumerate(v)])
        else:
            w = np.full(n, check.number(d.get("width", 1.0), f"{where}.width", 0.0, LIMIT))
        cap = check.choice(d.get("cap", "butt"), f"{where}.cap", CAPS)
        return cls(a, w, _batch_colors(d, where, n), cap)

    def cost(self) -> int:
        return len(self.segments) * (3 if self.cap == "round" else 1)

    def _caps(self) -> np.ndarray:
        return np.full(len(self.segments), _CAP_CODE[self.cap], np.int64)

    def bounds(self):
        if not len(self.segments):
            return None
        b = _segment_boxes(self.segments[:, 0], self.segments[:, 1], self.widths, self._caps())
        return (*b[:, :2].min(axis=0).tolist(), *b[:, 2:].max(axis=0).tolist())

    def emit(self, builder: SceneBuilder) -> None:
        _emit_segments(builder, self.segments[:, 0], self.segments[:, 1], self.widths, self._caps(), self.colors)

    def to_json(self) -> dict:
        return {
            "type": "lines",
            "segments": self.segments.tolist(),
            "widths": self.widths.tolist(),
            "cap": self.cap,
            "colors": _colors_json(self.colors),
        }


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
    def from_json(cls, d: dict, where: str) -> Polyline:
        check.check_keys(d, where, ("type", "points", "width", "join", "cap", "closed", "miter_limit", "color"))
        if "points" not in d:
            check.fail(f"{where}.points", "missing (a list of [x, y] points)")
        return cls(
            check.points(d["points"], f"{where}.points", min_len=1),
            check.number(d.get("width", 1.0), f"{where}.width", 0.0, LIMIT),
            check.choice(d.get("join", "miter"), f"{where}.join", JOINS),
            check.choice(d.get("cap", "butt"), f"{where}.cap", CAPS),
            check.boolean(d.get("closed", False), f"{where}.closed"),
            check.number(d.get("miter_limit", config.STROKE_MITER_LIMIT), f"{where}.miter_limit", 1.0, 1e6),
            check.color(d.get("color", "#000"), f"{where}.color"),
        )

    def cost(self) -> int:
        return 2 * len(self.points) + 2  # a quad per segment, a join per vertex, two caps

    def bounds(self):
        # miter tips reach at most miter_limit half widths from their vertex, square corners sqrt(2)
        r = 0.5 * max(self.width, 1.0) * max(self.miter_limit if self.join == "miter" else 1.0, math.sqrt(2.0))
        return (*(self.points.min(axis=0) - r).tolist(), *(self.points.max(axis=0) + r).tolist())

    def emit(self, builder: SceneBuilder) -> None:
        widths, alpha = hairline([self.width], [self.color[3]], getattr(builder, "scale", 1.0))
        if alpha[0] > 0:
            polys, discs = stroke_pieces(
                self.points,
                float(widths[0]),
                cap=self.cap,
                join=self.join,
                closed=self.closed,
                miter_limit=self.miter_limit,
            )
            builder.polygons((*self.color[:3], float(alpha[0])), polys, discs)

    def to_json(self) -> dict:
        return {
            "type": "polyline",
            "points": self.points.tolist(),
            "width": self.width,
            "join": self.join,
            "cap": self.cap,
            "closed": self.closed,
            "miter_limit": self.miter_limit,
            "color": _color_json(self.color),
        }


def fill_path(builder: SceneBuilder, path: Path, rule: str, color) -> None:
    """One shape: the filled path's masks over its visible part, produced a band of rows at a time (fill_masks
    over the band). Path items and the filled shapes (glyphmask.scene.shapes) draw with it."""
    from ..raster import fill_masks

    bounds = path.bounds()
    if bounds is None or color[3] <= 0:
        return
    x0, y0, x1, y1 = bounds
    left, top = max(int(math.floor(max(x0, -1.0))), 0), max(int(math.floor(max(y0, -1.0))), 0)
    right = min(int(math.ceil(min(x1, builder.width + 1.0))), builder.width)
    bottom = min(int(math.ceil(min(y1, builder.height + 1.0))), builder.height)
    if right <= left or bottom <= top:
        return
    n = builder.samples

    def band(r0, r1):
        return fill_masks(path, right - left, r1 - r0, fill_rule=rule, samples=n, transform=(1, 0, 0, 1, -left, -r0))

    builder.mask_source(color, top, left, bottom - top, right - left, band)


@dataclass
class PathItem(Item):
    """A filled SVG path (rasterized by glyphmask.raster.fill_masks, the edge-flag fill)."""

    d: str
    fill_rule: str = "nonzero"
    color: tuple = (0.0, 0.0, 0.0, 1.0)
    path: Path = field(default=None, repr=False, compare=False)  # type: ignore[assignment]  # None until __post_init__
    type: ClassVar[str] = "path"

    def __post_init__(self):
        if self.path is None:
            self.path = Path.from_svg(self.d)

    @classmethod
    def from_json(cls, d: dict, where: str) -> PathItem:
        check.check_keys(d, where, ("type", "d", "fill_rule", "color"))
        if not isinstance(d.get("d"), str):
            check.bad(f"{where}.d", d.get("d"), "SVG path data (a string)")
        try:
            path = Path.from_svg(d["d"])
        except ValueError as e:
            raise SceneError(f"{where}.d: {e}") from None
        if len(path.points):
            big = ~(np.abs(path.points) <= LIMIT).all(axis=1)
            if big.any():
                k = int(np.argmax(big))
                check.bad(
                    f"{where}.d",
                    path.points[k].tolist(),
                    f"coordinates within +-{LIMIT:g}",
                    got=f"point {k} at {check.show(path.points[k].tolist())}",
                )
        return cls(
            d["d"],
            check.choice(d.get("fill_rule", "nonzero"), f"{where}.fill_rule", ("nonzero", "evenodd")),
            check.color(d.get("color", "#000"), f"{where}.color"),
            path,
        )

    def cost(self) -> int:
        return max(len(self.path.points), 1)

    def bounds(self):
        return self.path.bounds()

    def emit(self, builder: SceneBuilder) -> None:
        fill_path(builder, self.path, self.fill_rule, self.color)

    def to_json(self) -> dict:
        return {"type": "path", "d": self.d, "fill_rule": self.fill_rule, "color": _color_json(self.color)}


for _cls in (Triangle, Triangles, Mesh, Line, Lines, Polyline, PathItem):
    register_item_type(_cls.type, _cls)
