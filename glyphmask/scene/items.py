"""Scene items: the item types, their JSON form and validation, and how each draws into the builder.

Each item is one shape of the scene (drawn in order). ``from_json`` checks
every field (SceneError naming it), ``emit`` draws into a
glyphmask.scene.primitives.SceneBuilder, ``to_json`` writes the JSON form
back, ``svg`` the equivalent SVG (glyphmask.scene.svg).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import Any, Callable, ClassVar

import numpy as np

from .. import config
from ..path import Path
from . import validate as check
from .primitives import SceneBuilder
from .stroke import CAPS, JOINS, stroke_polygons
from .validate import LIMIT, SceneError

__all__ = ["Item", "Triangle", "Mesh", "Line", "Polyline", "PathItem", "TextItem", "ITEM_TYPES",
           "register_item_type", "default_fonts"]

#: Item type name -> class.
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

    def svg(self, fmt: Callable[[float], str]) -> str:
        """SVG elements for this item; ``fmt(v)`` formats a coordinate. Built-in types: glyphmask.scene.svg."""
        from .svg import item_svg

        return item_svg(self, fmt)


def _color_json(rgba) -> Any:
    vals = [round(c * 255) for c in rgba]
    if all(abs(c * 255 - v) < 1e-9 for c, v in zip(rgba, vals)):
        return "#" + "".join(f"{v:02x}" for v in (vals if vals[3] != 255 else vals[:3]))
    return [vals[0], vals[1], vals[2], float(rgba[3])]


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
        check.check_keys(d, where, ("type", "points", "color"))
        if "points" not in d:
            check.fail(f"{where}.points", "missing (three [x, y] points)")
        return cls(check.points(d["points"], f"{where}.points", exact_len=3), check.color(d.get("color", "#000"), f"{where}.color"))

    def triangle_count(self) -> int:
        return 1

    def emit(self, builder: SceneBuilder) -> None:
        builder.triangles(self.points[None], color=self.color)

    def to_json(self) -> dict:
        return {"type": "triangle", "points": self.points.tolist(), "color": _color_json(self.color)}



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

    def emit(self, builder: SceneBuilder) -> None:
        builder.triangles(self.vertices[self.triangles], colors=self.colors, color=self.color)

    def to_json(self) -> dict:
        out = {"type": "mesh", "vertices": self.vertices.tolist(), "triangles": self.triangles.tolist()}
        if self.colors is not None:
            out["colors"] = [_color_json(c) for c in self.colors.tolist()]
        else:
            out["color"] = _color_json(self.color)
        return out



def _hairline(width: float, color: tuple) -> tuple[float, tuple]:
    """Widths below 1 px: 1 px wide, alpha scaled by the width (Skia and tiny-skia hairlines)."""
    if width < 1.0:
        return 1.0, (color[0], color[1], color[2], color[3] * width)
    return width, color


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
        check.check_keys(d, where, ("type", "from", "to", "width", "cap", "color"))
        for key in ("from", "to"):
            if key not in d:
                check.fail(f"{where}.{key}", "missing ([x, y])")
        return cls(check.point(d["from"], f"{where}.from"), check.point(d["to"], f"{where}.to"),
                   check.number(d.get("width", 1.0), f"{where}.width", 0.0, LIMIT),
                   check.choice(d.get("cap", "butt"), f"{where}.cap", CAPS), check.color(d.get("color", "#000"), f"{where}.color"))

    def emit(self, builder: SceneBuilder) -> None:
        width, color = _hairline(self.width, self.color)
        if color[3] > 0:
            builder.polygons(color, stroke_polygons([self.start, self.end], width, cap=self.cap))

    def to_json(self) -> dict:
        return {"type": "line", "from": list(self.start), "to": list(self.end), "width": self.width, "cap": self.cap,
                "color": _color_json(self.color)}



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
        check.check_keys(d, where, ("type", "points", "width", "join", "cap", "closed", "miter_limit", "color"))
        if "points" not in d:
            check.fail(f"{where}.points", "missing (a list of [x, y] points)")
        return cls(check.points(d["points"], f"{where}.points", min_len=1),
                   check.number(d.get("width", 1.0), f"{where}.width", 0.0, LIMIT),
                   check.choice(d.get("join", "miter"), f"{where}.join", JOINS),
                   check.choice(d.get("cap", "butt"), f"{where}.cap", CAPS),
                   check.boolean(d.get("closed", False), f"{where}.closed"),
                   check.number(d.get("miter_limit", config.STROKE_MITER_LIMIT), f"{where}.miter_limit", 1.0, 1e6),
                   check.color(d.get("color", "#000"), f"{where}.color"))

    def emit(self, builder: SceneBuilder) -> None:
        width, color = _hairline(self.width, self.color)
        if color[3] > 0:
            builder.polygons(color, stroke_polygons(self.points, width, cap=self.cap, join=self.join,
                                                    closed=self.closed, miter_limit=self.miter_limit))

    def to_json(self) -> dict:
        return {"type": "polyline", "points": self.points.tolist(), "width": self.width, "join": self.join,
                "cap": self.cap, "closed": self.closed, "miter_limit": self.miter_limit,
                "color": _color_json(self.color)}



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
        check.check_keys(d, where, ("type", "d", "fill_rule", "color"))
        if not isinstance(d.get("d"), str):
            check.fail(f"{where}.d", f"expected SVG path data (a string), got {check.show(d.get('d'))}")
        try:
            path = Path.from_svg(d["d"])
        except ValueError as e:
            raise SceneError(f"{where}.d: {e}") from None
        if len(path.points):
            big = ~(np.abs(path.points) <= LIMIT).all(axis=1)
            if big.any():
                k = int(np.argmax(big))
                check.fail(f"{where}.d", f"point {k} is {check.show(path.points[k].tolist())}, expected coordinates "
                                    f"within +-{LIMIT:g}")
        return cls(d["d"], check.choice(d.get("fill_rule", "nonzero"), f"{where}.fill_rule", ("nonzero", "evenodd")),
                   check.color(d.get("color", "#000"), f"{where}.color"), path)

    def emit(self, builder: SceneBuilder) -> None:
        from ..raster import fill_masks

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



def default_fonts(name: str | None):
    """The library's font resolver: a bundled font by stem or family name, or the default font for None.

    Scenes take any callable of this shape as ``fonts=`` (name or None -> Font,
    ValueError for names it does not know), so a service can serve its own set.
    """
    from ..font import default_font, resolve_font

    return default_font() if name is None else resolve_font(name)


@dataclass
class TextItem(Item):
    """Text laid out with glyphmask.layout_text and drawn through the subpixel glyph cache.

    The item is one shape (the glyphs' coverage as sample masks), so it
    composites like any other item. ``font`` is a name for the scene's font
    resolver (None: the resolver's default); ``font_obj`` is the Font it
    resolved to. ``to_svg`` writes ``<text>`` with one ``<tspan>`` per laid-out
    line, at glyphmask's line positions, so an SVG renderer shapes and
    rasterizes the same lines itself.
    """

    text: str
    font: str | None = None
    size: float = 16.0
    at: tuple | None = None
    color: tuple = (0.0, 0.0, 0.0, 1.0)
    max_width: float | None = None
    align: str = "left"
    line_height: float = 1.0
    letter_spacing: float = 0.0
    font_obj: Any = field(default=None, repr=False, compare=False)
    type: ClassVar[str] = "text"
    uses_fonts: ClassVar[bool] = True  # from_json takes the scene's ``fonts`` resolver

    def __post_init__(self):
        if self.font_obj is None:
            self.font_obj = default_fonts(self.font)

    @classmethod
    def from_json(cls, d: dict, where: str, fonts: Callable | None = None) -> "TextItem":
        from ..layout import MAX_SIZE

        check.check_keys(d, where, ("type", "text", "font", "size", "at", "color", "max_width", "align",
                                    "line_height", "letter_spacing"))
        text = d.get("text")
        if not isinstance(text, str) or len(text) > config.SCENE_MAX_TEXT:
            check.fail(f"{where}.text", f"expected a string of at most {config.SCENE_MAX_TEXT} characters, "
                                        f"got {check.show(text)}")
        font = d.get("font")
        if font is not None and (not isinstance(font, str) or os.sep in font or "/" in font):
            check.fail(f"{where}.font", f"expected a bundled font name (see 'glyphmask fonts'), "
                                        f"got {check.show(font)}")
        try:
            font_obj = (fonts or default_fonts)(font)
        except (ValueError, FileNotFoundError) as e:
            raise SceneError(f"{where}.font: {e}") from None
        size = check.number(d.get("size", 16.0), f"{where}.size", 0.0, MAX_SIZE)
        if size <= 0:
            check.fail(f"{where}.size", f"expected a number of px per em in (0, {MAX_SIZE:g}], got {check.show(size)}")
        at = None if d.get("at") is None else check.point(d["at"], f"{where}.at")
        mw = d.get("max_width")
        mw = None if mw is None else check.number(mw, f"{where}.max_width", 1e-9, LIMIT)
        return cls(text, font, size, at, check.color(d.get("color", "#000"), f"{where}.color"), mw,
                   check.choice(d.get("align", "left"), f"{where}.align", ("left", "center", "right")),
                   check.number(d.get("line_height", 1.0), f"{where}.line_height", 1e-9, 100.0),
                   check.number(d.get("letter_spacing", 0.0), f"{where}.letter_spacing", -10000.0, 10000.0),
                   font_obj)

    def _origin(self) -> tuple:
        return self.at if self.at is not None else (0.0, self.size)

    def layout(self):
        from ..layout import layout_text

        return layout_text(self.text, self.font_obj, self.size, origin=self._origin(), max_width=self.max_width,
                           align=self.align, line_height=self.line_height, letter_spacing=self.letter_spacing)

    def font_file(self) -> str:
        return self.font_obj.path

    def emit(self, builder: SceneBuilder) -> None:
        from ..text import glyphs_coverage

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
        out = {"type": "text", "text": self.text}
        if self.font is not None:
            out["font"] = self.font
        out["size"] = self.size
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


for _cls in (Triangle, Mesh, Line, Polyline, PathItem, TextItem):
    register_item_type(_cls.type, _cls)