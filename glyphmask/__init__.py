"""glyphmask: a 2D vector and font rasterizer built on coverage bitmasks.

>>> import glyphmask
>>> glyphmask.fill("M 0 0 H 2 V 2 H 0 Z", 4, 2).tolist()
[[1.0, 1.0, 0.0, 0.0], [1.0, 1.0, 0.0, 0.0]]
"""

from . import _env  # noqa: F401  (sets NUMBA_CACHE_DIR before numba loads)

# The public names load with their module on first use (PEP 562), so that ``import glyphmask`` costs
# milliseconds and a call pays only for what it uses (fontTools and HarfBuzz for text, numba and the
# cached kernels a call reaches, the scene package for scenes).
_LAZY = {
    "GlyphCache": "cache",
    "parse_color": "color",
    **dict.fromkeys(
        ("Font", "FontError", "default_font", "emoji_font", "font_dir", "list_fonts", "resolve_font"), "font"
    ),
    **dict.fromkeys(("Canvas", "Image", "composite_layer"), "image"),
    **dict.fromkeys(("Layout", "fit_size", "layout_text"), "layout"),
    "TextOptions": "options",
    **dict.fromkeys(("Path", "PathPen"), "path"),
    **dict.fromkeys(("coverage", "fill", "fill_batch", "fill_masks"), "raster"),
    "sample_positions": "samples",
    **dict.fromkeys(("Scene", "SceneError", "Stats", "draw_scene", "render_scene"), "scene"),
    "shape": "shaping",
    **dict.fromkeys(("anchor_point", "draw_text", "render_text", "text_bbox", "text_coverage", "text_length"), "text"),
}


def __getattr__(name: str):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'glyphmask' has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value  # later look-ups skip this function
    return value


def __dir__():
    return sorted(set(globals()) | set(_LAZY))


__version__ = "0.1.0"

__all__ = [
    "Canvas",
    "Font",
    "FontError",
    "GlyphCache",
    "Image",
    "Layout",
    "Path",
    "PathPen",
    "Scene",
    "SceneError",
    "Stats",
    "TextOptions",
    "__version__",
    "anchor_point",
    "composite_layer",
    "coverage",
    "default_font",
    "draw_scene",
    "draw_text",
    "emoji_font",
    "fill",
    "fill_batch",
    "fill_masks",
    "fit_size",
    "font_dir",
    "layout_text",
    "list_fonts",
    "parse_color",
    "render_scene",
    "render_text",
    "resolve_font",
    "sample_positions",
    "shape",
    "text_bbox",
    "text_coverage",
    "text_length",
]
