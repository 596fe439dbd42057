"""The public API: __all__ is exactly what the package exports, and every name has a docstring."""

import glyphmask


def test_all_names_exist_and_are_documented():
    for name in glyphmask.__all__:
        assert hasattr(glyphmask, name), name
        if name != "__version__":
            assert getattr(glyphmask, name).__doc__, name


def test_all_is_the_curated_list():
    assert set(glyphmask.__all__) == {
        "Canvas",
        "Font",
        "FontError",
        "GlyphCache",
        "Image",
        "Layout",
        "Path",
        "PathPen",
        "coverage",
        "default_font",
        "emoji_font",
        "fill",
        "fill_batch",
        "fill_masks",
        "font_dir",
        "layout_text",
        "list_fonts",
        "parse_color",
        "render_scene",
        "render_text",
        "resolve_font",
        "sample_positions",
        "Scene",
        "SceneError",
        "Stats",
        "shape",
        "text_coverage",
        "TextOptions",
        "draw_text",
        "draw_scene",
        "composite_layer",  # drawing into existing images
        "text_bbox",
        "text_length",
        "anchor_point",  # measuring, as Pillow's textbbox and getlength
        "fit_size",  # the largest size at which a text fits a box
        "__version__",
    }
