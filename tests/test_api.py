"""The public API: __all__ is exactly what the package exports, and every name has a docstring."""

import glyphmask


def test_all_names_exist_and_are_documented():
    for name in glyphmask.__all__:
        assert hasattr(glyphmask, name), name
        if name != "__version__":
            assert getattr(glyphmask, name).__doc__, name


def test_all_is_the_curated_list():
    # Compared as a list: sorted (ruff's RUF022 keeps it so), no name twice.
    assert glyphmask.__all__ == [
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
        "anchor_point",  # measuring, as Pillow's textbbox and getlength: anchor_point, text_bbox, text_length
        "composite_layer",  # drawing into existing images: composite_layer, draw_scene, draw_text
        "coverage",
        "default_font",
        "draw_scene",
        "draw_text",
        "emoji_font",
        "fill",
        "fill_batch",
        "fill_masks",
        "fit_size",  # the largest size at which a text fits a box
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
    assert glyphmask.__all__ == sorted(glyphmask.__all__)
