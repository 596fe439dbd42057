"""The scene format as JSON Schema: every item type with its fields, defaults in JSON spelling, and an example.

This is the description the service publishes (``/openapi.json``, ``/docs``); the loader (items.py,
model.py) stays the authority on what is accepted, and tests/test_scene_schema.py checks that the two list the
same fields for every registered item type and that the example loads.

>>> sorted(ITEM_SCHEMAS) == sorted(SCENE_SCHEMA["properties"]["items"]["items"]["discriminator"]["mapping"])
True
"""

from __future__ import annotations

from .. import config
from ..tiler.stroke import CAPS, JOINS
from .validate import COMPOSITING, EDGE_MASKS

__all__ = ["EXAMPLE", "ITEM_SCHEMAS", "SCENE_SCHEMA"]

_POINT = {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2, "description": "[x, y] in px"}
_COLOR = {
    "anyOf": [{"type": "string"}, {"type": "array", "items": {"type": "number"}, "minItems": 3, "maxItems": 4}],
    "description": "a CSS colour string or [r, g, b(, a)]",
}
_TRIANGLE = {"type": "array", "items": _POINT, "minItems": 3, "maxItems": 3}
_COLORS = {"type": "array", "items": _COLOR, "description": "one colour per shape (instead of color)"}


_PATH_DATA = {"type": "string", "description": "SVG path data (M L H V C S Q T A Z, absolute and relative)"}
_TRANSFORM = {
    "type": "array",
    "items": {"type": "number"},
    "minItems": 6,
    "maxItems": 6,
    "description": "SVG's matrix(a, b, c, d, e, f): x' = a x + c y + e, y' = b x + d y + f, invertible (a d - b c "
    "not 0); strokes are stroked in the item's units, then transformed; text is filled from its glyph "
    "outlines (not outline text or colour glyphs) (default: none)",
}


def _item(kind: str, doc: str, required: list[str], **fields) -> dict:
    props = {"type": {"const": kind}, **fields}
    if "color" not in props:
        props["color"] = {**_COLOR, "default": "#000"}
    props["transform"] = _TRANSFORM  # every item takes one (glyphmask.scene.shapes.Transformed)
    return {
        "type": "object",
        "title": kind,
        "description": doc,
        "required": ["type", *required],
        "properties": props,
        "additionalProperties": False,  # keys starting with "_" are ignored as comments: patternProperties
        "patternProperties": {"^_": {}},
    }


def _n(doc: str, default=None, **extra) -> dict:
    out = {"type": "number", "description": doc, **extra}
    if default is not None:
        out["default"] = default
    return out


def _choice(values, default: str, doc: str) -> dict:
    return {"type": "string", "enum": list(values), "default": default, "description": doc}


_CAP = _choice(CAPS, "butt", "line end")
_WIDTH = _n("stroke width in px (under 1 px: drawn 1 px wide at width x alpha)", 1.0, minimum=0)

ITEM_SCHEMAS: dict[str, dict] = {
    "triangle": _item(
        "triangle",
        "a filled triangle",
        ["points"],
        points=_TRIANGLE,
    ),
    "triangles": _item(
        "triangles",
        "many triangles, each its own shape (as triangle items)",
        ["points"],
        points={"type": "array", "items": _TRIANGLE},
        colors=_COLORS,
    ),
    "mesh": _item(
        "mesh",
        "indexed triangles; a single-colour mesh is one shape (no seams)",
        ["vertices", "triangles"],
        vertices={"type": "array", "items": _POINT},
        triangles={"type": "array", "items": {"type": "array", "items": {"type": "integer"}, "minItems": 3}},
        colors=_COLORS,
    ),
    "line": _item(
        "line",
        "a straight stroke",
        ["from", "to"],
        **{"from": _POINT, "to": _POINT},
        width=_WIDTH,
        cap=_CAP,
    ),
    "lines": _item(
        "lines",
        "many straight strokes, each its own shape (as line items)",
        ["segments"],
        segments={"type": "array", "items": {"type": "array", "items": _POINT, "minItems": 2, "maxItems": 2}},
        width=_WIDTH,
        widths={"type": "array", "items": {"type": "number", "minimum": 0}, "description": "one per segment"},
        cap=_CAP,
        colors=_COLORS,
    ),
    "polyline": _item(
        "polyline",
        "a stroked polyline, open or closed; one shape",
        ["points"],
        points={"type": "array", "items": _POINT, "minItems": 1},
        width=_WIDTH,
        join=_choice(JOINS, "miter", "corner shape"),
        miter_limit=_n("miter length / half width beyond which a miter join is bevelled", config.STROKE_MITER_LIMIT),
        cap=_CAP,
        closed={"type": "boolean", "default": False, "description": "join the last point to the first"},
    ),
    "path": _item(
        "path",
        "a filled SVG path (edge-flag fill)",
        ["d"],
        d=_PATH_DATA,
        fill_rule=_choice(("nonzero", "evenodd"), "nonzero", "fill rule"),
    ),
    "rect": _item(
        "rect",
        "a rectangle, corners optionally rounded (SVG's rect: one radius given sets both, each at most half its side)",
        ["width", "height"],
        x=_n("left edge in px", 0.0),
        y=_n("top edge in px", 0.0),
        width=_n("in px", minimum=0),
        height=_n("in px", minimum=0),
        rx=_n("corner radius along x in px (default: ry, else 0)", minimum=0),
        ry=_n("corner radius along y in px (default: rx, else 0)", minimum=0),
    ),
    "circle": _item(
        "circle",
        "a filled circle",
        ["r"],
        cx=_n("centre x in px", 0.0),
        cy=_n("centre y in px", 0.0),
        r=_n("radius in px", minimum=0),
    ),
    "ellipse": _item(
        "ellipse",
        "a filled axis-aligned ellipse (rotate it with transform)",
        ["rx", "ry"],
        cx=_n("centre x in px", 0.0),
        cy=_n("centre y in px", 0.0),
        rx=_n("radius along x in px", minimum=0),
        ry=_n("radius along y in px", minimum=0),
    ),
    "stroke": _item(
        "stroke",
        "SVG path data stroked (curves flattened, then joined and capped as a polyline); one shape",
        ["d"],
        d=_PATH_DATA,
        width=_WIDTH,
        join=_choice(JOINS, "miter", "corner shape"),
        miter_limit=_n("miter length / half width beyond which a miter join is bevelled", config.STROKE_MITER_LIMIT),
        cap=_CAP,
        dash={
            "type": "array",
            "items": {"type": "number", "minimum": 0},
            "minItems": 1,
            "maxItems": config.SCENE_MAX_DASH_ARRAY,
            "description": "dash and gap lengths in px, dash first (an odd count is repeated, as SVG's "
            f"stroke-dasharray); at most {config.SCENE_MAX_DASHES:,} dashes per item (default: solid)",
        },
        dash_offset=_n("how far into the dash pattern each subpath starts, px", 0.0),
    ),
    "text": _item(
        "text",
        "text laid out and drawn through the glyph cache; one shape",
        ["text"],
        text={"type": "string", "maxLength": config.SCENE_MAX_TEXT},
        font={"type": "string", "description": "a served font's name (GET /v1/fonts); default: the default font"},
        size=_n("font size in px", 16.0, exclusiveMinimum=0),
        at={
            **_POINT,
            "description": "[x, y] where anchor lands (no anchor: the first baseline's pen); default [0, size]",
        },
        anchor={
            "type": "string",
            "pattern": "^[lmr][atmsbd]$",
            "description": "Pillow's anchor: l|m|r then a|t|m|s|b|d (default: the first baseline's pen)",
        },
        fallback={
            "type": ["array", "null"],
            "items": {"type": "string"},
            "maxItems": config.SCENE_MAX_FALLBACK,
            "description": "fonts (served names) tried in order for the characters font lacks; default: the "
            "served fonts (emoji first); [] or null: none",
        },
        max_width=_n("wrap width in px (default: no wrapping)"),
        align=_choice(("left", "center", "right", "justify"), "left", "line alignment"),
        line_height=_n("line distance as a multiple of the font's", 1.0),
        letter_spacing=_n("extra advance per character in px", 0.0),
        stroke_width=_n("outline text: the glyphs grown by this many px", 0.0, minimum=0),
        stroke_color={**_COLOR, "description": "outline colour (default: color)"},
    ),
}

#: A small scene that uses every item type; it loads and renders (tests/test_scene_schema.py).
EXAMPLE: dict = {
    "width": 160,
    "height": 96,
    "background": "#ffffff",
    "items": [
        {"type": "triangle", "points": [[8, 8], [56, 12], [20, 52]], "color": "#e63946"},
        {"type": "triangles", "points": [[[64, 8], [88, 8], [76, 30]]], "colors": ["#457b9d"]},
        {"type": "mesh", "vertices": [[96, 8], [150, 8], [150, 40], [96, 40]], "triangles": [[0, 1, 2], [0, 2, 3]]},
        {"type": "line", "from": [8, 62], "to": [70, 62], "width": 3, "cap": "round", "color": "#2a9d8f"},
        {"type": "lines", "segments": [[[8, 70], [70, 70]], [[8, 76], [70, 76]]], "width": 1},
        {"type": "polyline", "points": [[80, 50], [100, 70], [120, 50], [140, 70]], "width": 4, "join": "round"},
        {"type": "path", "d": "M110 76 h40 v16 h-40 z M118 80 h24 v8 h-24 z", "fill_rule": "evenodd"},
        {"type": "text", "text": "glyphmask", "size": 14, "at": [8, 90], "color": "#1d3557"},
        {"type": "rect", "x": 84, "y": 78, "width": 20, "height": 14, "rx": 4, "color": "#f4a261"},
        {"type": "circle", "cx": 152, "cy": 56, "r": 6, "color": "#e76f51"},
        {
            "type": "ellipse",
            "cx": 0,
            "cy": 0,
            "rx": 10,
            "ry": 3,
            "color": "#264653",
            "transform": [0.96, -0.28, 0.28, 0.96, 122, 45],
        },
        {"type": "stroke", "d": "M60 44 C 68 30 80 52 92 36", "width": 2, "cap": "round", "dash": [4, 3]},
    ],
}

SCENE_SCHEMA: dict = {
    "type": "object",
    "title": "scene",
    "description": "a canvas and a list of items drawn in order (later items over earlier ones)",
    "required": ["width", "height"],
    "properties": {
        "width": {"type": "integer", "minimum": 1, "maximum": config.SCENE_MAX_SIDE},
        "height": {"type": "integer", "minimum": 1, "maximum": config.SCENE_MAX_SIDE},
        "background": {**_COLOR, "description": "canvas colour (default: transparent)"},
        "samples": {"type": "integer", "enum": [16, 64], "default": 16, "description": "samples per pixel"},
        "compositing": _choice(COMPOSITING, "source-over", "source-over per shape, or one union of samples"),
        "edge_masks": _choice(EDGE_MASKS, config.SCENE_EDGE_MASKS, "half-plane masks by table or exact"),
        "items": {
            "type": "array",
            "items": {
                "oneOf": list(ITEM_SCHEMAS.values()),
                "discriminator": {"propertyName": "type", "mapping": {k: k for k in ITEM_SCHEMAS}},
            },
        },
    },
    "additionalProperties": False,
    "patternProperties": {"^_": {}},
    "example": EXAMPLE,
}
