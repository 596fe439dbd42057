"""Shape items: rect (optional rounded corners), circle, ellipse, a stroked SVG path, and the transform any item
may carry.

A rect without corner radii is one polygon primitive (exact); rounded rects, circles and ellipses are paths
of quarter-ellipse cubics (the arcs SVG path data gives, glyphmask.path) filled by the edge-flag fill, as
"path" items are. A "stroke" item flattens each subpath of its SVG path data (config.STROKE_FLATTEN_TOLERANCE
in px), cuts dashes by arc length (tiler.stroke.dash_polyline) and strokes the pieces as polylines: closed
subpaths joined all round, open ones and dashes capped; one shape.

``"transform": [a, b, c, d, e, f]`` (SVG's matrix: x' = a x + c y + e, y' = b x + d y + f) on any item but
text loads it as a ``Transformed`` item around the plain one. Fills transform their geometry exactly (path
points, polygon vertices). Strokes follow SVG: stroked in the item's own units, then transformed; the
stroke's pieces (quads, wedges, discs) are transformed piece by piece, which is exact for polygons, and a
disc stays a disc under a similarity (rotation, uniform scale, reflection, translation) and becomes a polygon
within FLATTEN_TOLERANCE of its ellipse (at most config.SCENE_ELLIPSE_MAX_VERTICES vertices) otherwise.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import ClassVar

import numpy as np

from .. import config
from ..kernels.tiles import KIND_DISC, KIND_POLYGON
from ..path import CLOSE, CUBIC, LINE, MOVE, VERB_POINTS, Path
from ..tiler.primitives import SceneBuilder
from ..tiler.stroke import CAPS, JOINS, dash_polyline, hairline, stroke_pieces
from . import validate as check
from .items import Item, PathItem, _color_json, fill_path, register_item_type
from .text import TextItem
from .validate import LIMIT, SceneError

__all__ = ["Circle", "Ellipse", "Rect", "StrokePath", "Transformed", "load_transform"]

#: Control point distance of a quarter-circle cubic, as a fraction of the radius (4/3 tan(pi/8)).
_KAPPA = 4.0 / 3.0 * math.tan(math.pi / 8)


def _ellipse_path(cx: float, cy: float, rx: float, ry: float) -> Path:
    """The ellipse as four quarter cubics, clockwise on screen from (cx + rx, cy) (as SVG's <ellipse>)."""
    return _rounded_path(cx - rx, cy - ry, cx + rx, cy + ry, rx, ry)


def _rounded_path(x0: float, y0: float, x1: float, y1: float, rx: float, ry: float) -> Path:
    """A rectangle with quarter-ellipse corners of radii rx, ry (at most half the sides), clockwise on screen
    from the end of the top right corner's arc; straight sides of zero length are left out."""
    kx, ky = rx * _KAPPA, ry * _KAPPA
    verbs, pts = [MOVE], [(x1, y0 + ry)]

    def line(p):
        if p != pts[-1]:
            verbs.append(LINE)
            pts.append(p)

    def arc(c1, c2, p):
        verbs.append(CUBIC)
        pts.extend((c1, c2, p))

    arc((x1, y0 + ry - ky), (x1 - rx + kx, y0), (x1 - rx, y0))  # top right, up and round to the top side
    line((x0 + rx, y0))
    arc((x0 + rx - kx, y0), (x0, y0 + ry - ky), (x0, y0 + ry))
    line((x0, y1 - ry))
    arc((x0, y1 - ry + ky), (x0 + rx - kx, y1), (x0 + rx, y1))
    line((x1 - rx, y1))
    arc((x1 - rx + kx, y1), (x1, y1 - ry + ky), (x1, y1 - ry))
    line((x1, y0 + ry))
    verbs.append(CLOSE)
    return Path(np.array(verbs, np.uint8), np.array(pts, np.float64))


def _length(v, where: str) -> float:
    return check.number(v, where, 0.0, LIMIT)


def _required(d: dict, where: str, keys: tuple, what: str) -> None:
    for key in keys:
        if key not in d:
            check.fail(f"{where}.{key}", f"missing ({what})")


class _Filled(Item):
    """An item that is one filled path (``path``, nonzero); drawn, bounded and costed as a "path" item."""

    path: Path
    color: tuple

    def cost(self) -> int:
        return max(len(self.path.points), 1)

    def bounds(self):
        return self.path.bounds()

    def emit(self, builder: SceneBuilder) -> None:
        fill_path(builder, self.path, "nonzero", self.color)


@dataclass
class Rect(_Filled):
    """An axis-aligned rectangle from (x, y), ``width`` x ``height``, corners rounded by rx, ry as SVG's <rect>
    (one given: both; each at most half its side). Without radii it is one polygon (exact).

    >>> Rect.from_json({"type": "rect", "x": 1, "y": 2, "width": 4, "height": 3, "rx": 9}, "items[0]").ry
    1.5
    """

    x: float
    y: float
    width: float
    height: float
    rx: float = 0.0
    ry: float = 0.0
    color: tuple = (0.0, 0.0, 0.0, 1.0)
    path: Path = field(default=None, repr=False, compare=False)  # type: ignore[assignment]  # set in __post_init__
    type: ClassVar[str] = "rect"

    def __post_init__(self):
        self.rx, self.ry = min(self.rx, self.width / 2), min(self.ry, self.height / 2)
        x0, y0, x1, y1 = self.x, self.y, self.x + self.width, self.y + self.height
        if self.rx > 0 and self.ry > 0:
            self.path = _rounded_path(x0, y0, x1, y1, self.rx, self.ry)
        else:
            self.rx = self.ry = 0.0
            self.path = Path.from_polygons([[(x0, y0), (x1, y0), (x1, y1), (x0, y1)]])

    @classmethod
    def from_json(cls, d: dict, where: str) -> Rect:
        check.check_keys(d, where, ("type", "x", "y", "width", "height", "rx", "ry", "color"))
        _required(d, where, ("width", "height"), f"a length in 0..{LIMIT:g} px")
        x, y = (check.number(d.get(k, 0.0), f"{where}.{k}", -LIMIT, LIMIT) for k in ("x", "y"))
        w, h = (_length(d[k], f"{where}.{k}") for k in ("width", "height"))
        rx = _length(d["rx"], f"{where}.rx") if "rx" in d else None
        ry = _length(d["ry"], f"{where}.ry") if "ry" in d else rx
        rx = ry if rx is None else rx
        return cls(x, y, w, h, rx or 0.0, ry or 0.0, check.color(d.get("color", "#000"), f"{where}.color"))

    def cost(self) -> int:
        return 1 if self.rx == 0 else super().cost()

    def corners(self) -> np.ndarray:
        """The four corners (4, 2), clockwise on screen from (x, y)."""
        x0, y0, x1, y1 = self.x, self.y, self.x + self.width, self.y + self.height
        return np.array([(x0, y0), (x1, y0), (x1, y1), (x0, y1)], np.float64)

    def emit(self, builder: SceneBuilder) -> None:
        if self.rx == 0:
            if self.width > 0 and self.height > 0 and self.color[3] > 0:
                builder.polygons(self.color, [self.corners()])
        elif self.color[3] > 0:
            super().emit(builder)

    def to_json(self) -> dict:
        out = {"type": "rect", "x": self.x, "y": self.y, "width": self.width, "height": self.height}
        if self.rx:
            out.update(rx=self.rx, ry=self.ry)
        out["color"] = _color_json(self.color)
        return out


@dataclass
class Ellipse(_Filled):
    """An axis-aligned ellipse at (cx, cy) with radii rx, ry (four quarter cubics, filled as a path)."""

    cx: float
    cy: float
    rx: float
    ry: float
    color: tuple = (0.0, 0.0, 0.0, 1.0)
    path: Path = field(default=None, repr=False, compare=False)  # type: ignore[assignment]  # set in __post_init__
    type: ClassVar[str] = "ellipse"

    def __post_init__(self):
        empty = not (self.rx > 0 and self.ry > 0)
        self.path = Path() if empty else _ellipse_path(self.cx, self.cy, self.rx, self.ry)

    @classmethod
    def from_json(cls, d: dict, where: str) -> Ellipse:
        check.check_keys(d, where, ("type", "cx", "cy", "rx", "ry", "color"))
        _required(d, where, ("rx", "ry"), f"a radius in 0..{LIMIT:g} px")
        cx, cy = (check.number(d.get(k, 0.0), f"{where}.{k}", -LIMIT, LIMIT) for k in ("cx", "cy"))
        rx, ry = (_length(d[k], f"{where}.{k}") for k in ("rx", "ry"))
        return cls(cx, cy, rx, ry, check.color(d.get("color", "#000"), f"{where}.color"))

    def to_json(self) -> dict:
        out = {"type": "ellipse", "cx": self.cx, "cy": self.cy, "rx": self.rx, "ry": self.ry}
        return {**out, "color": _color_json(self.color)}


@dataclass
class Circle(_Filled):
    """A circle at (cx, cy) of radius r (four quarter cubics, filled as a path)."""

    cx: float
    cy: float
    r: float
    color: tuple = (0.0, 0.0, 0.0, 1.0)
    path: Path = field(default=None, repr=False, compare=False)  # type: ignore[assignment]  # set in __post_init__
    type: ClassVar[str] = "circle"

    def __post_init__(self):
        self.path = _ellipse_path(self.cx, self.cy, self.r, self.r) if self.r > 0 else Path()

    @classmethod
    def from_json(cls, d: dict, where: str) -> Circle:
        check.check_keys(d, where, ("type", "cx", "cy", "r", "color"))
        _required(d, where, ("r",), f"a radius in 0..{LIMIT:g} px")
        cx, cy = (check.number(d.get(k, 0.0), f"{where}.{k}", -LIMIT, LIMIT) for k in ("cx", "cy"))
        return cls(cx, cy, _length(d["r"], f"{where}.r"), check.color(d.get("color", "#000"), f"{where}.color"))

    def to_json(self) -> dict:
        return {"type": "circle", "cx": self.cx, "cy": self.cy, "r": self.r, "color": _color_json(self.color)}


def _subpaths(path: Path, tolerance: float) -> list[tuple[np.ndarray, bool]]:
    """(points (N, 2), closed) of each subpath flattened within ``tolerance``; a subpath of zero length is one
    point (a dot under round and square caps), a bare move is nothing."""
    from ..flatten import flatten

    out: list[tuple[np.ndarray, bool]] = []
    verbs, pts = path.verbs.tolist(), path.points
    off = np.concatenate([[0], np.cumsum(VERB_POINTS[path.verbs])]).tolist()
    start = None  # the verb index of the current subpath's first drawing verb
    origin = (0.0, 0.0)

    def finish(end: int) -> None:
        if start is None or start == end:
            return
        closed = verbs[end - 1] == CLOSE
        sub = Path(
            np.array([MOVE, *verbs[start:end]], np.uint8),
            np.concatenate([np.array([origin], np.float64), pts[off[start] : off[end]]]),
        )
        segs = flatten(sub, tolerance=tolerance)
        last = pts[off[end] - 1] if off[end] > off[start] else np.array(origin)
        if not closed and len(segs) and (last[0], last[1]) != origin:
            segs = segs[:-1]  # flatten closes every contour; an open subpath ends where it ends
        line = np.concatenate([segs[:1, :2], segs[:, 2:]]) if len(segs) else np.array([origin], np.float64)
        out.append((line, closed and len(segs) > 0))

    for k, v in enumerate(verbs):
        if v == MOVE:
            finish(k)
            origin, start = tuple(pts[off[k]].tolist()), k + 1
        elif start is None:  # a drawing verb after a close: a new subpath from the same start point
            start = k
        if v == CLOSE:
            finish(k + 1)
            start = None
    finish(len(verbs))
    return out


@dataclass
class StrokePath(Item):
    """SVG path data stroked: ``width``, ``cap``, ``join``, ``miter_limit``, ``dash`` (lengths, on first; an odd
    count is repeated, as SVG's stroke-dasharray) and ``dash_offset``; one shape. See the module docstring.

    >>> it = StrokePath.from_json({"type": "stroke", "d": "M0 0 H10", "width": 2, "dash": [3, 2]}, "items[0]")
    >>> [(p.tolist(), closed) for p, closed in it.pieces()]
    [([[0.0, 0.0], [3.0, 0.0]], False), ([[5.0, 0.0], [8.0, 0.0]], False)]
    """

    d: str
    width: float = 1.0
    cap: str = "butt"
    join: str = "miter"
    miter_limit: float = config.STROKE_MITER_LIMIT
    dash: tuple | None = None
    dash_offset: float = 0.0
    color: tuple = (0.0, 0.0, 0.0, 1.0)
    path: Path = field(default=None, repr=False, compare=False)  # type: ignore[assignment]  # None until __post_init__
    #: px per unit of a transform the item is drawn under (Transformed sets it): flattening stays within
    #: STROKE_FLATTEN_TOLERANCE px, the 1 px hairline rule is applied in px.
    scale: float = field(default=1.0, repr=False, compare=False)
    type: ClassVar[str] = "stroke"
    _KEYS: ClassVar[tuple] = ("type", "d", "width", "cap", "join", "miter_limit", "dash", "dash_offset", "color")

    def __post_init__(self):
        if self.path is None:
            self.path = Path.from_svg(self.d)
        if self.dash is not None:
            self.dash = tuple(self.dash) * (1 + len(self.dash) % 2)
        self._lines = None

    @classmethod
    def from_json(cls, d: dict, where: str) -> StrokePath:
        check.check_keys(d, where, cls._KEYS)
        path = PathItem.from_json({"d": d.get("d")}, where).path  # the same checks of "d" as a filled path's
        dash = d.get("dash")
        if dash is not None:
            shown = f"a list of up to {config.SCENE_MAX_DASH_ARRAY} dash and gap lengths >= 0, not all 0"
            if not isinstance(dash, (list, tuple)) or not 0 < len(dash) <= config.SCENE_MAX_DASH_ARRAY:
                check.bad(f"{where}.dash", dash, shown)
            dash = tuple(_length(v, f"{where}.dash[{k}]") for k, v in enumerate(dash))
            if not sum(dash) > 0:
                check.bad(f"{where}.dash", list(dash), shown)
        item = cls(
            d["d"],
            check.number(d.get("width", 1.0), f"{where}.width", 0.0, LIMIT),
            check.choice(d.get("cap", "butt"), f"{where}.cap", CAPS),
            check.choice(d.get("join", "miter"), f"{where}.join", JOINS),
            check.number(d.get("miter_limit", config.STROKE_MITER_LIMIT), f"{where}.miter_limit", 1.0, 1e6),
            dash,
            check.number(d.get("dash_offset", 0.0), f"{where}.dash_offset", -LIMIT, LIMIT),
            check.color(d.get("color", "#000"), f"{where}.color"),
            path,
        )
        item.check_work(where)
        return item

    def _tolerance(self) -> float:
        return config.STROKE_FLATTEN_TOLERANCE / self.scale

    def check_work(self, where: str) -> None:
        """Bound the flattened segments and the dashes before producing them (SceneError naming the field)."""
        from ..flatten import segment_count

        n = segment_count(self.path, self._tolerance())
        if n > config.SCENE_MAX_TRIANGLES:
            check.fail(f"{where}.d", f"flattens to {n:,} segments, at most {config.SCENE_MAX_TRIANGLES:,} allowed")
        if self.dash is not None:
            period, count = sum(self.dash), self.dash_count()
            if count > config.SCENE_MAX_DASHES:
                check.bad(
                    f"{where}.dash",
                    list(self.dash),
                    f"at most {config.SCENE_MAX_DASHES:,} dashes along the path",
                    got=f"dashes of period {period:g} along a path {sum(_line_length(*s) for s in self.lines()):g}"
                    f" long ({count:,} dashes)",
                )

    def dash_count(self) -> int:
        """At most how many dashes the pattern cuts (dashes per period x periods per subpath, rounded up)."""
        if self.dash is None:
            return 0
        per = len(self.dash) // 2
        return sum(per * (math.ceil(_line_length(*s) / sum(self.dash)) + 1) for s in self.lines())

    def lines(self) -> list[tuple[np.ndarray, bool]]:
        """The flattened subpaths (points, closed), computed once."""
        if self._lines is None:
            self._lines = _subpaths(self.path, self._tolerance())
        return self._lines

    def pieces(self) -> list[tuple[np.ndarray, bool]]:
        """The polylines the stroke draws, (points, closed): dashes (open) or, undashed, the flattened subpaths."""
        if self.dash is None:
            return self.lines()
        return [(d, False) for p, c in self.lines() for d in dash_polyline(p, c, self.dash, self.dash_offset)]

    def cost(self) -> int:
        # a quad and a join per flattened point, two caps per piece; dashes add at most two points and two caps
        points = sum(len(p) for p, _ in self.lines())
        return max(2 * points + 2 * len(self.lines()) + 6 * self.dash_count(), 1)

    def bounds(self):
        b = self.path.bounds()
        if b is None:
            return None
        # miter tips reach at most miter_limit half widths from their vertex, square corners sqrt(2)
        r = 0.5 * max(self.width, 1.0 / self.scale) * max(self.miter_limit if self.join == "miter" else 1.0, 1.5)
        return (b[0] - r, b[1] - r, b[2] + r, b[3] + r)

    def emit(self, builder: SceneBuilder) -> None:
        widths, alpha = hairline([self.width], [self.color[3]], self.scale)
        if not alpha[0] > 0:
            return
        polys, discs = [], [np.zeros((0, 3))]
        for p, closed in self.pieces():
            pp, dd = stroke_pieces(
                p, float(widths[0]), cap=self.cap, join=self.join, closed=closed, miter_limit=self.miter_limit
            )
            polys += pp
            discs.append(dd)
        builder.polygons((*self.color[:3], float(alpha[0])), polys, np.concatenate(discs))

    def to_json(self) -> dict:
        out = {"type": "stroke", "d": self.d, "width": self.width, "cap": self.cap, "join": self.join}
        out["miter_limit"] = self.miter_limit
        if self.dash is not None:
            out.update(dash=list(self.dash), dash_offset=self.dash_offset)
        out["color"] = _color_json(self.color)
        return out


def _line_length(points: np.ndarray, closed: bool) -> float:
    d = np.diff(np.concatenate([points, points[:1]]) if closed else points, axis=0)
    return float(np.hypot(d[:, 0], d[:, 1]).sum())


def load_transform(v, where: str) -> tuple[float, ...]:
    """Six finite numbers [a, b, c, d, e, f] within +-LIMIT whose 2x2 part is invertible."""
    expected = f"[a, b, c, d, e, f]: six finite numbers within +-{LIMIT:g} (x' = a x + c y + e, y' = b x + d y + f)"
    if not isinstance(v, (list, tuple, np.ndarray)) or len(v) != 6:
        check.bad(where, v, expected)
    m = tuple(check.finite(x) for x in v)
    if any(x is None or abs(x) > LIMIT for x in m):
        check.bad(where, v, expected)
    a, b, c, d = m[:4]
    det = a * d - b * c  # type: ignore[operator]  # all finite numbers (checked above)
    if not (math.isfinite(det) and det != 0):
        check.bad(where, v, f"an invertible transform (a d - b c not 0, here {det:g})")
    return m  # type: ignore[return-value]


def _scale(m) -> float:
    """px per unit of the transform: sqrt |det| (a similarity's scale; the mean one otherwise)."""
    return math.sqrt(abs(m[0] * m[3] - m[1] * m[2]))


def _apply(m, pts: np.ndarray) -> np.ndarray:
    a, b, c, d, e, f = m
    x, y = pts[..., 0], pts[..., 1]
    return np.stack([a * x + c * y + e, b * x + d * y + f], axis=-1)


class _AffineBuilder:
    """A SceneBuilder seen through an affine transform: polygon vertices are transformed (exact); discs stay
    discs under a similarity and become polygons of their ellipse otherwise."""

    def __init__(self, builder, m):
        self.base, self.m = builder, m
        a, b, c, d = m[:4]
        self.similar = math.isclose(a * a + b * b, c * c + d * d, rel_tol=1e-12) and abs(a * c + b * d) <= 1e-12 * (
            a * a + b * b
        )
        self.scale = _scale(m)
        self.stretch = math.sqrt(max(a * a + b * b, c * c + d * d) + abs(a * c + b * d))  # >= largest singular value

    def _ellipse(self, disc) -> np.ndarray:
        cx, cy, r = disc
        big = r * self.stretch
        step = 2.0 * math.acos(max(1.0 - config.FLATTEN_TOLERANCE / big, -1.0)) if big > 0 else math.pi
        n = int(min(max(math.ceil(2 * math.pi / max(step, 1e-9)), 8), config.SCENE_ELLIPSE_MAX_VERTICES))
        t = np.arange(n) * (2 * math.pi / n)
        return _apply(self.m, np.stack([cx + r * np.cos(t), cy + r * np.sin(t)], axis=1))

    def _discs(self, discs: np.ndarray):
        """(discs (K, 3) still discs, polygons (list) made of the others)."""
        discs = np.asarray(discs, np.float64).reshape(-1, 3)
        if self.similar:
            return np.concatenate([_apply(self.m, discs[:, :2]), discs[:, 2:] * self.scale], axis=1), []
        return np.zeros((0, 3)), [self._ellipse(dd) for dd in discs.tolist()]

    def polygons(self, color, polygons, discs=None) -> None:
        polys = [_apply(self.m, np.asarray(p, np.float64).reshape(-1, 2)) for p in polygons]
        kept, more = self._discs(np.zeros((0, 3)) if discs is None else discs)
        self.base.polygons(color, polys + more, kept)

    def triangles(self, tris, colors=None, color=None) -> None:
        self.base.triangles(_apply(self.m, np.asarray(tris, np.float64).reshape(-1, 3, 2)), colors, color)

    def prims(self, kinds, shape_of, verts, sizes, discs, rgba) -> None:
        kinds, shape_of = np.asarray(kinds, np.int64), np.asarray(shape_of, np.int64)
        verts = _apply(self.m, np.asarray(verts, np.float64).reshape(-1, 2))
        kept, polys = self._discs(discs)
        if not polys:
            self.base.prims(kinds, shape_of, verts, sizes, kept, rgba)
            return
        # every disc became a polygon: the polygons of each shape, in order, then its ellipses
        sizes = np.asarray(sizes, np.int64)
        vsplit = np.split(verts, np.cumsum(sizes)[:-1]) if len(sizes) else []
        pieces = [vsplit[k] for k in range(len(vsplit))] + polys
        owner = np.concatenate([shape_of[kinds == KIND_POLYGON], shape_of[kinds == KIND_DISC]])
        order = np.argsort(owner, kind="stable")
        out = [pieces[k] for k in order.tolist()]
        self.base.prims(
            np.full(len(out), KIND_POLYGON),
            owner[order],
            np.concatenate(out),
            [len(p) for p in out],
            np.zeros((0, 3)),
            rgba,
        )

    def mask_source(self, *args, **kwargs):
        raise SceneError("transform: this item draws sample masks, which cannot be transformed")

    masks = coverage = mask_source

    def __getattr__(self, name):  # width, height, samples, pattern: the canvas's
        return getattr(self.base, name)


@dataclass
class Transformed(Item):
    """An item drawn under an affine ``transform`` (a, b, c, d, e, f); its JSON is the item's with
    "transform". Built by the loader for items with a "transform" field (see the module docstring)."""

    item: Item
    transform: tuple

    def __post_init__(self):
        it = self.item
        self.type = it.type  # the item's own type name (JSON, SVG)
        if isinstance(it, StrokePath):
            self.item = replace(it, path=it.path, scale=it.scale * _scale(self.transform))

    @classmethod
    def from_json(cls, d: dict, where: str, load: Callable[[dict], Item]) -> Transformed:
        """The item ``d`` under its "transform" (checked first); ``load`` loads the item without it."""
        m = load_transform(d["transform"], f"{where}.transform")
        out = cls(load({k: v for k, v in d.items() if k != "transform"}), m)
        if isinstance(out.item, TextItem) and (out.item.stroke_width > 0 or out.item.has_colour):
            check.bad(
                f"{where}.transform",
                d["transform"],
                "no transform on outline text (stroke_width) or text with colour glyphs (emoji): place it with 'at'",
            )
        b = out.bounds()
        if b is not None and not all(abs(v) <= LIMIT for v in b):
            check.bad(f"{where}.transform", d["transform"], f"a transform that keeps the item within +-{LIMIT:g}")
        if isinstance(out.item, StrokePath):
            out.item.check_work(where)
        return out

    def cost(self) -> int:
        return self.item.cost()

    def bounds(self):
        b = self.item.bounds()
        if b is None:
            return None
        x0, y0, x1, y1 = b
        pts = _apply(self.transform, np.array([(x0, y0), (x1, y0), (x1, y1), (x0, y1)], np.float64))
        return (*pts.min(axis=0).tolist(), *pts.max(axis=0).tolist())

    def fill_path(self) -> Path | None:
        """The transformed path of a filled item (path, rounded rect, circle, ellipse; text: its glyphs'
        outlines where the layout puts them), else None."""
        it = self.item
        if isinstance(it, PathItem) or (isinstance(it, _Filled) and not (isinstance(it, Rect) and it.rx == 0)):
            return it.path.transformed(self.transform)
        if isinstance(it, TextItem):
            return it.outline_path().transformed(self.transform)
        return None

    def emit(self, builder: SceneBuilder) -> None:
        path = self.fill_path()
        if path is not None:
            fill_path(builder, path, getattr(self.item, "fill_rule", "nonzero"), self.item.color)  # type: ignore[attr-defined]
        else:
            self.item.emit(_AffineBuilder(builder, self.transform))  # type: ignore[arg-type]

    def to_json(self) -> dict:
        return {**self.item.to_json(), "transform": list(self.transform)}

    def svg(self, fmt: Callable[[float], str]) -> str:
        m = " ".join(fmt(v) for v in self.transform)
        return f'<g transform="matrix({m})">\n{self.item.svg(fmt)}\n</g>'


for _cls in (Rect, Circle, Ellipse, StrokePath):
    register_item_type(_cls.type, _cls)
