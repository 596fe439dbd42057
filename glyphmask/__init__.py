"""glyphmask: a 2D vector and font rasterizer built on coverage bitmasks.

>>> import glyphmask
>>> glyphmask.fill("M 0 0 H 2 V 2 H 0 Z", 4, 2).tolist()
[[1.0, 1.0, 0.0, 0.0], [1.0, 1.0, 0.0, 0.0]]
"""

from . import _env  # noqa: F401  (sets NUMBA_CACHE_DIR before numba loads)
from .cache import GlyphCache
from .color import parse_color
from .font import Font, FontError, default_font, emoji_font, font_dir, list_fonts, resolve_font
from .image import Canvas, Image, composite_layer
from .layout import Layout, layout_text
from .options import TextOptions
from .path import Path, PathPen
from .raster import coverage, fill, fill_batch, fill_masks
from .samples import sample_positions
from .scene import Scene, SceneError, Stats, draw_scene, render_scene
from .shaping import shape
from .text import anchor_point, draw_text, render_text, text_bbox, text_coverage, text_length

__version__ = "0.1.0"

__all__ = [
    "anchor_point",
    "Canvas",
    "Font",
    "FontError",
    "GlyphCache",
    "Image",
    "Layout",
    "Path",
    "PathPen",
    "composite_layer",
    "coverage",
    "default_font",
    "draw_scene",
    "draw_text",
    "emoji_font",
    "fill",
    "fill_batch",
    "fill_masks",
    "font_dir",
    "layout_text",
    "list_fonts",
    "parse_color",
    "render_text",
    "resolve_font",
    "render_scene",
    "sample_positions",
    "Scene",
    "SceneError",
    "Stats",
    "shape",
    "text_bbox",
    "text_coverage",
    "text_length",
    "TextOptions",
    "__version__",
]
