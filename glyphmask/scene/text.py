"""The scene's text item: text laid out with glyphmask.layout_text, drawn as one shape through the glyph cache."""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from .. import config
from ..path import Path
from ..tiler.primitives import SceneBuilder
from . import validate as check
from .items import Item, _color_json, register_item_type
from .validate import SceneError

__all__ = ["TextItem", "default_fonts"]


def default_fonts(name: str | None):
    """The library's font resolver: a bundled font by stem or family name, or the default font for None.

    Scenes take any callable of this shape as ``fonts=`` (name or None -> Font,
    ValueError for names it does not know), so a service can serve its own set.
    """
    from ..shaping import check_font

    return check_font(name)


def _default_fallback(fonts, primary) -> Any:
    """A text item's fallback when it names none: the bundled fonts for the library's resolver, else what
    the resolver's ``fallback(primary)`` gives (a service's own chain), else none."""
    from ..font import BUNDLED

    if fonts is None or fonts is default_fonts:
        return BUNDLED
    chain = getattr(fonts, "fallback", None)
    return chain(primary) if chain is not None else ()


@dataclass
class TextItem(Item):
    """Text laid out with glyphmask.layout_text and drawn through the subpixel glyph cache.

    The item is one shape (the glyphs' coverage as sample masks), so it
    composites like any other item. ``font`` is a name for the scene's font
    resolver (None: the resolver's default); ``font_obj`` is the Font it
    resolved to. ``to_svg`` writes ``<text>`` with one ``<tspan>`` per laid-out
    line, at glyphmask's line positions, so an SVG renderer shapes and
    rasterizes the same lines itself.

    Outline text: ``stroke_width`` > 0 draws the glyphs grown by that many px
    (round joins) in ``stroke_color`` (None: ``color``) as a shape of its own,
    then the plain glyphs over it (one shape when the colours are equal), as
    render_text does.

    ``fallback``: font names (for the same resolver) tried in order for the
    characters ``font`` lacks, as layout_text's ``fallback``; ``fallback_objs``
    the Fonts they resolved to. The SVG names the whole chain in its font-family.
    None (no ``fallback`` in JSON): the resolver's default chain (the bundled
    fonts for the library's, a service's own), of which the SVG names the fonts
    the glyphs come from; () ([] or null): none.

    ``anchor``: Pillow's two letters, the point of the text that ``at`` places
    (None: the first baseline's pen). Text with colour glyphs (emoji) is drawn by render_text as a
    layer composited in the item's place (``colour_layer``), colour glyphs in their colours.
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
    stroke_width: float = 0.0
    stroke_color: tuple | None = None
    fallback: tuple | None = None
    fallback_objs: Any = field(default=None, repr=False, compare=False)  # Fonts, or BUNDLED for None
    anchor: str | None = None
    #: The layout options (glyphmask.options.TextOptions), checked and built once from the fields above.
    options: Any = field(default=None, init=False, repr=False, compare=False)
    #: Whether the text has colour glyphs (drawn as a layer: colour_layer).
    has_colour: bool = field(default=False, init=False, repr=False, compare=False)
    type: ClassVar[str] = "text"
    uses_fonts: ClassVar[bool] = True  # from_json takes the scene's ``fonts`` resolver

    def __post_init__(self):
        from ..options import text_options
        from ..text import anchor_point

        if self.font_obj is None:
            self.font_obj = default_fonts(self.font)
        if self.fallback is None:
            if self.fallback_objs is None:
                self.fallback_objs = _default_fallback(None, self.font_obj)
        else:
            self.fallback = tuple(self.fallback)
            if self.fallback_objs is None or len(self.fallback_objs) != len(self.fallback):
                self.fallback_objs = tuple(default_fonts(n) for n in self.fallback)
        # The pen of the first baseline: ``at``, else one em down (the top of the em box at y = 0).
        at = self.at if self.at is not None else (0.0, self.size)
        self.options = opts = text_options(
            font=self.font_obj,
            fallback=self.fallback_objs,
            anchor=self.anchor,
            size=self.size,
            origin=at,
            max_width=self.max_width,
            align=self.align,
            line_height=self.line_height,
            letter_spacing=self.letter_spacing,
            stroke_width=self.stroke_width,
        )
        if opts.anchor is not None:  # the anchor point onto ``at``: the layout moved by their difference
            ax, ay = anchor_point(self.layout(), opts.anchor)
            self.options = opts = opts.replace(origin=(2 * at[0] - ax, 2 * at[1] - ay))
        self.anchor = opts.anchor
        self.size, self.max_width, self.stroke_width = opts.size, opts.max_width, opts.stroke_width
        self.line_height, self.letter_spacing = opts.line_height, opts.letter_spacing
        colour = self.layout().colour_glyphs()[0]
        self.has_colour = colour is not None and bool(colour.any())

    def colour_layer(self, width: int, height: int, samples: int) -> tuple[np.ndarray, int, int] | None:
        """Text with colour glyphs (emoji: COLR, CBDT, sbix) as a premultiplied float32 (h, w, 4) layer at
        canvas pixel (top, left): (layer, top, left), drawn by render_text over the item's box on the
        canvas (colour glyphs in their colours over the rest, as it draws them), which the scene composites
        source-over in the item's place. None for text without them (one shape of the builder, ``emit``)."""
        if not self.has_colour:
            return None
        from ..text import render_text

        x0, y0, x1, y1 = self.bounds()
        left, top = max(math.floor(x0) - 1, 0), max(math.floor(y0) - 1, 0)
        right, bottom = min(math.ceil(x1) + 1, width), min(math.ceil(y1) + 1, height)
        if right <= left or bottom <= top:
            return np.zeros((0, 0, 4), np.float32), 0, 0
        # the pen of the first baseline is where the anchor put it (__post_init__); whole pixels keep its phase
        ox, oy = self.options.origin
        opts = self.options.replace(
            anchor=None,
            origin=(ox - left, oy - top),
            width=right - left,
            height=bottom - top,
            samples=samples,
            color=self.color,
            stroke_color=self.stroke_color,
        )
        rgba = render_text(self.text, options=opts).array.astype(np.float32) / 255.0
        rgba[..., :3] *= rgba[..., 3:]
        return rgba, top, left

    @classmethod
    def from_json(cls, d: dict, where: str, fonts: Callable | None = None) -> TextItem:
        check.check_keys(
            d,
            where,
            (
                "type",
                "text",
                "font",
                "size",
                "at",
                "color",
                "max_width",
                "align",
                "line_height",
                "letter_spacing",
                "stroke_width",
                "stroke_color",
                "fallback",
                "anchor",
            ),
        )
        text = check.text(d.get("text"), f"{where}.text", max_len=config.SCENE_MAX_TEXT)
        font = d.get("font")
        if font is not None and (not isinstance(font, str) or os.sep in font or "/" in font):
            check.bad(f"{where}.font", font, "a bundled font name (see 'glyphmask fonts')")
        try:
            font_obj = (fonts or default_fonts)(font)
        except (ValueError, FileNotFoundError) as e:
            raise SceneError(f"{where}.font: {e}") from None
        fallback = None if "fallback" not in d else [] if d["fallback"] is None else d["fallback"]  # null: none
        if fallback is not None and (not isinstance(fallback, list) or len(fallback) > config.SCENE_MAX_FALLBACK):
            check.bad(
                f"{where}.fallback", fallback, f"a list of at most {config.SCENE_MAX_FALLBACK} bundled font names"
            )
        fallback_objs = []
        for i, name in enumerate(fallback or ()):  # no "fallback": the resolver's chain (below)
            if not isinstance(name, str) or os.sep in name or "/" in name:
                check.bad(f"{where}.fallback[{i}]", name, "a bundled font name (see 'glyphmask fonts')")
            try:
                fallback_objs.append((fonts or default_fonts)(name))
            except (ValueError, FileNotFoundError) as e:
                raise SceneError(f"{where}.fallback[{i}]: {e}") from None
        at = None if d.get("at") is None else check.point(d["at"], f"{where}.at")
        color = check.color(d.get("color", "#000"), f"{where}.color")
        sc = None if d.get("stroke_color") is None else check.color(d["stroke_color"], f"{where}.stroke_color")
        try:  # the text fields are TextOptions' (its checks, its messages, under this item's name)
            return cls(
                text,
                font,
                d.get("size", 16.0),
                at,
                color,
                d.get("max_width"),
                d.get("align", "left"),
                d.get("line_height", 1.0),
                d.get("letter_spacing", 0.0),
                font_obj,
                d.get("stroke_width", 0.0),
                sc,
                None if fallback is None else tuple(fallback),
                _default_fallback(fonts, font_obj) if fallback is None else tuple(fallback_objs),
                d.get("anchor"),
            )
        except ValueError as e:
            raise SceneError(f"{where}.{e}") from None

    def outline_path(self) -> Path:
        """The glyphs' outlines where the layout puts them (scene px, y down): what the item fills under a
        transform (glyphmask.scene.shapes.Transformed), by the path fill rather than the glyph cache."""
        parts = []
        for g in self.layout().glyph_list():
            s = self.size / g.font.units_per_em
            parts.append(g.font.glyph_path(g.gid).transformed((s, 0.0, 0.0, -s, g.x, g.y)))
        return Path.concat(parts)

    def layout(self):
        from ..layout import layout_options

        return layout_options(self.text, self.options)

    def cost(self) -> int:
        return max(len(self.text), 1)

    def bounds(self):
        ink, r = self.layout().ink_bounds, self.stroke_width
        return (0.0, 0.0, 0.0, 0.0) if ink is None else (ink[0] - r, ink[1] - r, ink[2] + r, ink[3] + r)

    def raster_work(self, width: int, height: int, samples: int) -> int:
        """Sample-pixels of the glyph rasters drawing this item makes: each distinct glyph whose em box
        can touch the canvas is rasterized whole (about size^2 px), however little of it is visible;
        a stroked glyph adds glyphstroke.stroke_work."""
        g, s, r = self.layout().glyphs, self.size, self.stroke_width
        near = (g["x"] > -2 * s - r) & (g["x"] < width + s + r) & (g["y"] > -s - r) & (g["y"] < height + 2 * s + r)
        distinct = len(np.unique(g["font"][near].astype(np.uint64) << 32 | g["gid"][near]))
        work: float = distinct * math.ceil(s + 2) ** 2 * samples
        if r > 0:
            from ..glyphstroke import stroke_work

            work += distinct * stroke_work(s + 2, r, samples)
        return int(work)

    def svg_fonts(self) -> tuple:
        """The fonts an SVG of this item names, in the order shaping tries them: the font and the fallbacks
        it names, or of a default chain, the fonts its glyphs come from (the primary first)."""
        if self.fallback is not None:
            return (self.font_obj, *self.fallback_objs)
        lay = self.layout()
        return tuple(lay.fonts[i] for i in sorted(set(lay.glyphs["font"].tolist()) | {0}))

    def font_files(self) -> list[str]:
        """The files of svg_fonts, in the order shaping tries them."""
        return [f.path for f in self.svg_fonts() if f.path]

    def emit(self, builder: SceneBuilder) -> None:
        from ..text import glyphs_coverage

        lay = self.layout()
        if lay.ink_bounds is None:
            return
        x0, y0, x1, y1 = self.bounds()
        left, top = max(math.floor(x0) - 1, 0), max(math.floor(y0) - 1, 0)
        right, bottom = min(math.ceil(x1) + 1, builder.width), min(math.ceil(y1) + 1, builder.height)
        if right <= left or bottom <= top:
            return
        glyphs, size, n = lay.glyph_list(), lay.size, builder.samples
        stroke = self.color if self.stroke_color is None else self.stroke_color
        layers = [(self.color, 0.0)]  # (colour, stroke width): the stroke layer under the fill, as render_text
        if self.stroke_width > 0:
            layers = [(stroke, self.stroke_width)] + ([] if stroke == self.color else layers)
        for color, width in layers:
            if color[3] <= 0:
                continue

            def band(r0, r1, width=width):
                cov = glyphs_coverage(
                    glyphs, size, right - left, r1 - r0, samples=n, dx=-left, dy=-r0, stroke_width=width
                )
                return builder.coverage_masks(cov)

            builder.mask_source(color, top, left, bottom - top, right - left, band)

    def to_json(self) -> dict:
        out: dict[str, Any] = {"type": "text", "text": self.text}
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
        if self.stroke_width:
            out["stroke_width"] = self.stroke_width
        if self.stroke_color is not None:
            out["stroke_color"] = _color_json(self.stroke_color)
        if self.fallback is not None:
            out["fallback"] = list(self.fallback)
        if self.anchor is not None:
            out["anchor"] = self.anchor
        return out


register_item_type(TextItem.type, TextItem)
