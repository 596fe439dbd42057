"""Pillow's text calls, spelled as Pillow spells them, for code moving over from ``PIL.ImageDraw``.

``Draw(image)`` has ``text``, ``textbbox`` and ``textlength`` with ``ImageDraw.Draw``'s arguments
(``fill``, ``font``, ``anchor``, ``spacing``, ``align``, ``direction``, ``features``, ``language``,
``stroke_width``, ``stroke_fill``, ``embedded_color``, ``font_size``) and Pillow's defaults (white text,
anchor "la", 4 px between lines), drawn by glyphmask's draw_text; the module-level ``text(image, xy,
...)``, ``textbbox`` and ``textlength`` are the same calls without a Draw. ``font`` is a Pillow
``FreeTypeFont`` (its file, size and face index; a variable font's axes as set by
``set_variation_by_axes``/``set_variation_by_name``, which Pillow does not report, are passed with
``variation=``), a glyphmask Font, a path or a bundled font name; None is DejaVu Sans at ``font_size``
(default 10, Pillow's default size).

Placement is Pillow's within 1 px on the tests of text_bbox (tests/test_pillow.py); unlike Pillow,
characters the font lacks fall back to the bundled fonts (``embedded_color=True`` lets emoji come in
colour, as Pillow's flag does; without it the colour emoji font is left out of the chain).

>>> import numpy as np
>>> from glyphmask import pillow
>>> im = np.zeros((20, 60, 3), np.uint8)
>>> d = pillow.Draw(im)
>>> d.text((2, 2), "Hi", fill=(255, 0, 0), font_size=12)
>>> bool(im[..., 0].any()), bool(im[..., 1].any())
(True, False)
>>> [round(v) for v in d.textbbox((2, 2), "Hi", font_size=12)]
[2, 4, 14, 13]
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from . import check
from .font import Font, bundled_fallback, emoji_font, resolve_font
from .text import draw_text, text_bbox, text_length

__all__ = ["Draw", "font_of", "text", "textbbox", "textlength"]

_DEFAULT_SIZE = 10.0  # ImageFont.load_default()'s size


def font_of(
    font: Any = None, font_size: float | None = None, variation: Mapping[str, float] | str | None = None
) -> tuple[Font, float]:
    """(glyphmask Font, size in px) of Pillow's ``font``/``font_size`` (see the module docstring)."""
    if font is not None and hasattr(font, "getbbox") and hasattr(font, "path"):  # a Pillow FreeTypeFont
        path = font.path if isinstance(font.path, str) else None
        if path is None:
            check.fail("font", font, "a FreeTypeFont opened from a file (ImageFont.truetype(path, size))")
        size = float(font.size if font_size is None else font_size)
        return Font(path, index=font.index, variations=variation) if variation or font.index else resolve_font(
            path
        ), size
    if font is not None and hasattr(font, "getbbox"):
        check.fail("font", font, "a FreeTypeFont (ImageFont.truetype), a glyphmask Font, a path or a bundled name")
    f = resolve_font(font)
    if variation is not None:  # a font from bytes has no path: its own bytes, at its face of a collection
        f = Font(f.path or f.sfnt_data, index=f.identity[1], variations=variation)
    return f, float(_DEFAULT_SIZE if font_size is None else font_size)


def _fill(value: Any, field: str) -> Any:
    """Pillow's ink: an integer is a grey level (an L image's ink), anything else a colour."""
    if isinstance(value, int) and not isinstance(value, bool):
        check.integer(value, field, 0, 255)
        return (value, value, value)
    return value


def _options(
    text: str,
    font: Any,
    font_size: float | None,
    variation: Mapping[str, float] | str | None,
    spacing: float,
    align: str,
    direction: str | None,
    features: Sequence[str] | None,
    language: str | None,
    stroke_width: float,
    embedded_color: bool,
) -> dict[str, Any]:
    f, size = font_of(font, font_size, variation)
    chain = bundled_fallback() if embedded_color else tuple(x for x in bundled_fallback() if x is not emoji_font())
    kw = dict(
        font=f,
        size=size,
        fallback=chain,
        align=align,
        direction=direction,
        language=language,
        stroke_width=stroke_width,
    )
    if features:  # Pillow's ["-liga", "kern"] -> {"liga": 0, "kern": 1}
        kw["features"] = {t.lstrip("+-"): 0 if t.startswith("-") else 1 for t in features}
    if "\n" in text:  # Pillow's line distance: the bbox bottom of "A" (its ascender, whole px) + stroke + spacing
        px = size / f.units_per_em
        dist = math.ceil(f.ascender * px) + 2 * stroke_width + check.number(spacing, "spacing")
        kw["line_height"] = dist / (f.line_spacing * px)
    return kw


def text(
    image: Any,
    xy: Sequence[float],
    text: str,
    fill: Any = None,
    font: Any = None,
    anchor: str | None = None,
    spacing: float = 4,
    align: str = "left",
    direction: str | None = None,
    features: Sequence[str] | None = None,
    language: str | None = None,
    stroke_width: float = 0,
    stroke_fill: Any = None,
    embedded_color: bool = False,
    *,
    font_size: float | None = None,
    variation: Mapping[str, float] | str | None = None,
) -> None:
    """Pillow's ``ImageDraw.Draw(image).text(xy, text, ...)``: draws into ``image`` (a Pillow image or a
    numpy RGB(A) array) in place; ``fill`` None is white, as in Pillow."""
    kw = _options(
        text, font, font_size, variation, spacing, align, direction, features, language, stroke_width, embedded_color
    )
    color = _fill("#fff" if fill is None else fill, "fill")
    sc = None if stroke_fill is None else _fill(stroke_fill, "stroke_fill")
    draw_text(image, xy, text, anchor=anchor or "la", color=color, stroke_color=sc, **kw)


def textbbox(
    xy: Sequence[float],
    text: str,
    font: Any = None,
    anchor: str | None = None,
    spacing: float = 4,
    align: str = "left",
    direction: str | None = None,
    features: Sequence[str] | None = None,
    language: str | None = None,
    stroke_width: float = 0,
    embedded_color: bool = False,
    *,
    font_size: float | None = None,
    variation: Mapping[str, float] | str | None = None,
) -> tuple[float, float, float, float]:
    """Pillow's ``textbbox``: (left, top, right, bottom) of ``text`` drawn at ``xy`` (glyphmask.text_bbox)."""
    kw = _options(
        text, font, font_size, variation, spacing, align, direction, features, language, stroke_width, embedded_color
    )
    return text_bbox(xy, text, anchor=anchor or "la", **kw)


def textlength(
    text: str,
    font: Any = None,
    direction: str | None = None,
    features: Sequence[str] | None = None,
    language: str | None = None,
    embedded_color: bool = False,
    *,
    font_size: float | None = None,
    variation: Mapping[str, float] | str | None = None,
) -> float:
    """Pillow's ``textlength`` / ``FreeTypeFont.getlength`` (glyphmask.text_length)."""
    kw = _options(text, font, font_size, variation, 4, "left", direction, features, language, 0, embedded_color)
    return text_length(text, **kw)


class Draw:
    """``ImageDraw.Draw(image)`` for text: ``Draw(image).text(xy, text, fill=..., font=...)``."""

    def __init__(self, image: Any) -> None:
        self.image = image

    def text(self, xy: Sequence[float], text_: str, *args: Any, **kw: Any) -> None:
        text(self.image, xy, text_, *args, **kw)

    def textbbox(self, xy: Sequence[float], text_: str, *args: Any, **kw: Any) -> tuple[float, float, float, float]:
        return textbbox(xy, text_, *args, **kw)

    def textlength(self, text_: str, *args: Any, **kw: Any) -> float:
        return textlength(text_, *args, **kw)
