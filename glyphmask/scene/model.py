"""The scene: a canvas and items drawn in order; loading (validation) and writing back (JSON, SVG)."""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from itertools import chain
from typing import Any

import numpy as np

from .. import config
from . import validate as check
from .items import ITEM_TYPES, Item, Triangle, _color_json, _Run  # noqa: F401 (Triangle: doctest)
from .shapes import Transformed
from .svg import scene_svg
from .text import TextItem
from .validate import COMPOSITING, EDGE_MASKS, SceneError

__all__ = ["Scene", "item_runs", "load_scene"]


@dataclass
class Scene:
    """A canvas and items drawn in order. Load with Scene.from_json (dict, JSON text or file path).

    A loaded scene keeps its runs of "triangle" and "line" items as their checked arrays (drawn, bounded and
    counted from them); the item objects are made on the first read of ``items``.

    >>> s = Scene.from_json({"width": 4, "height": 4, "items": [
    ...     {"type": "triangle", "points": [[0, 0], [4, 0], [0, 4]], "color": "#000"}]})
    >>> from glyphmask.scene import render_scene
    >>> render_scene(s).array[0, 0].tolist(), render_scene(s).array[3, 3].tolist()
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
    def from_json(cls, data: SceneSource, *, fonts: Callable | None = None) -> Scene:
        """A Scene from a dict, JSON text, bytes, or a path to a JSON file.

        ``fonts`` resolves text items' font names (name or None -> Font, ValueError for unknown names);
        default glyphmask.scene.default_fonts (the bundled fonts, DejaVu Sans for None).
        """
        if isinstance(data, Scene):
            return data
        if isinstance(data, (bytes, bytearray)):
            data = data.decode("utf-8")
        if isinstance(data, os.PathLike) or (isinstance(data, str) and not data.lstrip().startswith("{")):
            with open(data, encoding="utf-8") as f:
                data = f.read()
        if isinstance(data, str):
            try:
                data = json.loads(data)
            except json.JSONDecodeError as e:
                raise SceneError(f"scene: invalid JSON at line {e.lineno} column {e.colno}: {e.msg}") from None
            except RecursionError:
                raise SceneError("scene: invalid JSON: nested too deeply") from None
        if not isinstance(data, dict):
            check.bad("scene", data, "a JSON object")
        check.check_keys(
            data, "scene", ("width", "height", "background", "samples", "compositing", "edge_masks", "items")
        )
        for key in ("width", "height"):
            if key not in data:
                check.fail(key, f"missing (an integer in 1..{config.SCENE_MAX_SIDE})")
        w = check.integer(data["width"], "width", 1, config.SCENE_MAX_SIDE)
        h = check.integer(data["height"], "height", 1, config.SCENE_MAX_SIDE)
        bg = None if data.get("background") is None else check.color(data["background"], "background")
        samples = data.get("samples", 16)
        if samples not in config.SAMPLE_COUNTS or isinstance(samples, bool):
            check.bad("samples", samples, f"one of {', '.join(map(str, config.SAMPLE_COUNTS))}")
        comp = check.choice(data.get("compositing", "source-over"), "compositing", COMPOSITING)
        em = data.get("edge_masks")
        if em is not None:
            check.choice(em, "edge_masks", EDGE_MASKS)
        raw = data.get("items", [])
        if not isinstance(raw, list):
            check.bad("items", raw, "a list of items")
        pieces = _load_items(raw, fonts)
        scene = cls(w, h, pieces, bg, int(samples), comp, em)
        if any(isinstance(p, _Run) for p in pieces):  # bulk runs: their item objects are made when read
            del scene.items
            scene.__dict__["_pieces"] = pieces
        scene.check_limits()
        return scene

    def __getattr__(self, name: str) -> Any:
        # Only a loaded scene's "items", not read yet while its bulk runs are not made (from_json), gets here.
        pieces = self.__dict__.get("_pieces")
        if name != "items" or pieces is None:
            raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")
        items = list(chain.from_iterable(p.items if isinstance(p, _Run) else (p,) for p in pieces))
        items = self.__dict__.setdefault("items", items)  # two threads reading at once: one list for both
        self.__dict__.pop("_pieces", None)
        return items

    def runs(self) -> Iterator[tuple[Any, Any]]:
        """item_runs(self.items), without making the item objects of bulk runs not yet read (a _Run instead
        of the list: its len() and arrays are all that emit_many, bounds_many and cost_many read)."""
        pieces = self.__dict__.get("_pieces")
        if pieces is None or "items" in self.__dict__:
            yield from item_runs(self.items)
            return
        plain: list = []
        for p in pieces:
            if isinstance(p, _Run):
                yield from item_runs(plain)
                plain = []
                yield p.cls, p
            else:
                plain.append(p)
        yield from item_runs(plain)

    def check_limits(self) -> None:
        """Every item counts its real cost (primitives: triangles, stroke pieces, path points, characters)."""
        count = 0
        for many, run in self.runs():  # one figure per run of small items
            if many is not None:
                count += many.cost_many(run)
            else:
                it = run[0]
                count += it.cost() if hasattr(it, "cost") else max(it.triangle_count(), 1)
        if count > config.SCENE_MAX_TRIANGLES:
            check.fail(
                "items",
                f"{count} primitives (triangles, stroke pieces, path points, characters), "
                f"at most {config.SCENE_MAX_TRIANGLES:,} are allowed",
            )

    def work_estimate(self) -> int:
        """About the work of rendering, without rendering: the sum over items of the pixel area of each
        item's bounds (per primitive for batch items) clipped to the canvas, times the samples per pixel.

        Items with unknown bounds count the whole canvas; text items add their glyph rasters (see
        TextItem.raster_work). Cheap (no rasterization; text items lay out).

        >>> Scene(100, 100, [Triangle(np.array([[-50., 0], [50, 0], [0, 10]]))]).work_estimate()  # 50 x 10 px
        8000
        """
        W, H = self.width, self.height
        total, rasters = 0.0, 0
        for many, run in self.runs():
            if many is not None:
                b = many.bounds_many(run)
            else:
                it = run[0]
                bb = it.bounds() if hasattr(it, "bounds") else None
                b = np.array([[0, 0, W, H] if bb is None else bb], np.float64).reshape(1, 4)
                # Text items also rasterize their glyphs whole, visible or not (bounded per glyph, not by the canvas).
                rasters += it.raster_work(W, H, self.samples) if hasattr(it, "raster_work") else 0
            w = np.clip(np.ceil(np.minimum(b[:, 2], W)) - np.floor(np.maximum(b[:, 0], 0)), 0, None)
            h = np.clip(np.ceil(np.minimum(b[:, 3], H)) - np.floor(np.maximum(b[:, 1], 0)), 0, None)
            total += float(np.sum(w * h))
        return int(total) * self.samples + rasters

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
        """Font files the text items use (for an SVG renderer: resvg's font_files), each once, in the order
        the items name them (font, then its fallbacks)."""
        texts = (it.item if isinstance(it, Transformed) else it for it in self.items)  # transformed text too
        files = (f for it in texts if isinstance(it, TextItem) for f in it.font_files())
        return list(dict.fromkeys(files))

    def to_svg(self) -> str:
        """The equivalent SVG (glyphmask.scene.svg): width, height and viewBox equal the pixel size (identity
        transform), coordinates written as the float32 values a float32 renderer reads back.

        >>> import numpy as np
        >>> from glyphmask.scene import Triangle
        >>> print(Scene(2, 2, [Triangle(np.array([[0., 0], [2, 0], [0, 2]]), (1., 0, 0, .5))]).to_svg())
        <svg xmlns="http://www.w3.org/2000/svg" width="2" height="2" viewBox="0 0 2 2">
        <path d="M0 0L2 0L0 2Z" fill="#ff0000" fill-opacity="0.5"/>
        </svg>
        """
        return scene_svg(self)


#: What a scene argument may be: a Scene, its JSON form (a dict, JSON text or bytes) or a JSON file's path.
SceneSource = Scene | dict | str | bytes | os.PathLike


def _load_item(d: object, where: str, fonts: Callable | None) -> Item:
    if not isinstance(d, dict):
        check.bad(where, d, "an object with a 'type'")
    kind = d.get("type")
    if not isinstance(kind, str) or kind not in ITEM_TYPES:
        check.bad(f"{where}.type", kind, f"one of {', '.join(map(repr, sorted(ITEM_TYPES)))}")
    if "transform" in d:  # any item: loaded without it, then wrapped (glyphmask.scene.shapes.Transformed)
        return Transformed.from_json(d, where, lambda plain: _load_item(plain, where, fonts))
    cls: Any = ITEM_TYPES[kind]  # each item type's from_json (with fonts if it uses_fonts)
    return cls.from_json(d, where, fonts) if getattr(cls, "uses_fonts", False) else cls.from_json(d, where)


def _load_items(raw: list, fonts: Callable | None) -> list:
    """Items in order; runs of consecutive dicts of a type with ``from_json_many`` are checked in bulk (each a
    _Run in the list, or its items where the per-item checks named a problem)."""
    items: list = []
    k, n = 0, len(raw)
    while k < n:
        d = raw[k]
        kind = d.get("type") if isinstance(d, dict) else None
        cls = ITEM_TYPES.get(kind) if isinstance(kind, str) else None
        many = getattr(cls, "from_json_many", None)
        if many is None or "transform" in d:  # transformed items load one by one
            items.append(_load_item(d, f"items[{k}]", fonts))
            k += 1
            continue
        end = k + 1
        while end < n and isinstance(raw[end], dict) and raw[end].get("type") == kind and "transform" not in raw[end]:
            end += 1
        got = many(raw[k:end], k)
        items += [got] if isinstance(got, _Run) else got
        k = end
    return items


def item_runs(items: list) -> Iterator[tuple[Any, list]]:  # Any: a class with the bulk methods, or None
    """(cls, run) for runs of consecutive items of one class with bulk methods (emit_many, bounds_many, cost_many);
    (None, [item]) for every other item."""
    k, n = 0, len(items)
    while k < n:
        cls = type(items[k])
        if not hasattr(cls, "emit_many"):
            yield None, [items[k]]
            k += 1
            continue
        end = k + 1
        while end < n and type(items[end]) is cls:
            end += 1
        yield cls, items[k:end]
        k = end


def load_scene(scene: SceneSource, *, fonts: Callable | None = None) -> Scene:
    """A Scene from a Scene, dict, JSON text or file path (validated); ``fonts`` as for Scene.from_json."""
    return Scene.from_json(scene, fonts=fonts)
