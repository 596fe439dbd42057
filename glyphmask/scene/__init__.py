"""Scenes: the JSON scene model, validation, SVG export, and render_scene over half-plane masks and tiles.

The package's modules are the pipeline's stages, in order::

    validate.py    the checking vocabulary (SceneError naming the field)
    items.py       item types: JSON form, validation, what each draws
    shapes.py      rect, circle, ellipse, stroked paths, and the transform of any item
    model.py       Scene: the canvas and its items; load_scene
    stroke.py      lines and polylines -> quads, join polygons and discs
    primitives.py  SceneBuilder: shapes as snapped edge rows, discs and mask windows
    tiles.py       binning into tiles and shading (glyphmask.kernels.tiles / halfplane)
    render.py      render_scene / draw_scene: items -> primitives -> tiles -> the composited image (or one
                   drawn into); the CLI
    svg.py         the equivalent SVG document

A scene is a canvas and a list of items drawn in order::

    {"width": W, "height": H,              # 1..16384 px
     "background": "#fff",                 # optional, default transparent
     "samples": 16 | 64,                   # optional, default 16
     "compositing": "source-over" | "samples",   # optional, default "source-over"
     "edge_masks": "table" | "exact",      # optional, default config.SCENE_EDGE_MASKS
     "items": [...]}

Items (``color`` is optional everywhere, default "#000"; colours are CSS colours,
hex, names, rgb()/hsl(), or [r, g, b(, a)] with integers 0..255 or floats 0..1: glyphmask.color):

- ``{"type": "triangle", "points": [[x, y], [x, y], [x, y]], "color": ...}``
- ``{"type": "triangles", "points": [[[x, y], [x, y], [x, y]], ...], "colors": [one per triangle] or
  "color": ...}``: many triangles in one item, each its own shape (as "triangle" items)
- ``{"type": "mesh", "vertices": [[x, y], ...], "triangles": [[i, j, k], ...],
  "colors": [one per triangle] or "color": ...}``; a single-colour mesh is
  one shape (the union of its triangles), so it shows no seams even in
  source-over.
- ``{"type": "line", "from": [x, y], "to": [x, y], "width": w, "cap": "butt"|"square"|"round", "color": ...}``
- ``{"type": "lines", "segments": [[[x0, y0], [x1, y1]], ...], "widths": [one per segment] or "width": w,
  "cap": ..., "colors": [one per segment] or "color": ...}``: many segments, each its own shape (as "line" items)
- ``{"type": "polyline", "points": [...], "width": w, "join": "miter"|"bevel"|"round",
  "miter_limit": 4, "cap": ..., "closed": false, "color": ...}``
- ``{"type": "path", "d": "<SVG path data>", "fill_rule": "nonzero"|"evenodd", "color": ...}``
- ``{"type": "rect", "x": 0, "y": 0, "width": w, "height": h, "rx": r, "ry": r, "color": ...}``: radii
  optional (one given sets both, each at most half its side)
- ``{"type": "circle", "cx": x, "cy": y, "r": r}``, ``{"type": "ellipse", "cx": x, "cy": y, "rx": a, "ry": b}``
- ``{"type": "stroke", "d": "<SVG path data>", "width": w, "cap": ..., "join": ..., "miter_limit": 4,
  "dash": [on, off, ...], "dash_offset": 0, "color": ...}``: the path stroked (glyphmask.scene.shapes)
- ``"transform": [a, b, c, d, e, f]`` on any item: SVG's matrix(); strokes are stroked in the item's
  units, then transformed; text is filled from its glyph outlines (not outline text or colour glyphs)
- ``{"type": "text", "text": "...", "font": "DejaVuSans", "size": 16, "at": [x, y], "color": ...,
  "max_width": w, "align": "left"|"center"|"right"|"justify", "line_height": 1.0, "letter_spacing": 0,
  "anchor": "la"|"mm"|..., "fallback": ["NotoSansArabic-Regular", ...]}``:
  ``at`` is the pen position of the first baseline, or where ``anchor`` (Pillow's) lands; ``font`` a name
  for the scene's font resolver (``fonts=`` of load_scene / render_scene; by default the bundled fonts by
  file stem or family, see ``glyphmask fonts``); ``fallback`` names (same resolver) tried in order for the characters
  ``font`` lacks, all named in the SVG's font-family (default: the bundled fonts, a service's own chain, of
  which the SVG names those used; [] or null: none); all but ``text`` are optional
  (the resolver's default font, 16 px, at [0, size]). Text with a colour glyph (emoji) is drawn by
  render_text as a layer composited in the item's place, colour glyphs in their colours.

Python callers may pass numpy arrays wherever a list of points, indices,
widths or colours goes. A colour array is read as its lists would be: an
integer array holds 0..255 values (alpha too), a float array 0..1 values.

Lines are primitives of the mask core: a segment is an oriented rectangle
(four half-planes), square caps extend it, round caps and round joins are
discs (one distance test per sample), miter and bevel joins convex wedges;
a stroke's pieces are one shape, so no pixel is covered twice. Strokes
narrower than 1 px are drawn 1 px wide with the colour's alpha scaled by the
width, as Skia and tiny-skia draw hairlines: a 0.25 px line is a 1 px line at
a quarter of its alpha (the same ink as the exact 0.25 px area, spread over
the 1 px band). Keys starting
with "_" are ignored (comments, metadata); any other unknown key is an error.
Every error is a SceneError (a ValueError) naming the item and field, e.g.
``items[3].points[1]: got [1.0, NaN], expected two finite numbers``.

Compositing "source-over" composites each item's coverage (popcount / N
times alpha) in order in sRGB values, like tiny-skia and SVG; "samples" keeps
a colour per sample and resolves each pixel at the end, so shapes sharing an
edge leave no background seam.

Cost. Runs of consecutive "triangle" or "line" items are validated in bulk
(whole-array checks; any problem falls back to the per-item checks, so the
message is the same); every item counts its primitives against
config.SCENE_MAX_TRIANGLES; ``Scene.work_estimate()`` gives covered pixels x
samples from the items' bounds without rendering. Rendering runs in chunks of
tile rows with glyphmask.cancel.check() between them, and path and text masks
are produced per band of rows (config.SCENE_MASK_BAND_BYTES), so memory is the
canvas plus a band, whatever the number of items.
"""

from ..tiler.primitives import SceneBuilder, snap
from ..tiler.tiles import Stats
from .items import (
    ITEM_TYPES,
    Item,
    Line,
    Lines,
    Mesh,
    PathItem,
    Polyline,
    Triangle,
    Triangles,
    register_item_type,
)
from .masks import polygon_masks, triangle_masks
from .model import Scene, load_scene
from .render import add_scene_subcommand, draw_scene, render_scene, scene_command
from .shapes import Circle, Ellipse, Rect, StrokePath, Transformed
from .text import TextItem, default_fonts
from .validate import COMPOSITING, EDGE_MASKS, SceneError

__all__ = [
    "COMPOSITING",
    "EDGE_MASKS",
    "ITEM_TYPES",
    "Circle",
    "Ellipse",
    "Item",
    "Line",
    "Lines",
    "Mesh",
    "PathItem",
    "Polyline",
    "Rect",
    "Scene",
    "SceneBuilder",
    "SceneError",
    "Stats",
    "StrokePath",
    "TextItem",
    "Transformed",
    "Triangle",
    "Triangles",
    "add_scene_subcommand",
    "default_fonts",
    "draw_scene",
    "load_scene",
    "polygon_masks",
    "register_item_type",
    "render_scene",
    "scene_command",
    "snap",
    "triangle_masks",
]
