"""SVG export: a scene as the equivalent SVG document (what the golden references render with resvg).

Width, height and viewBox equal the pixel size (identity transform);
coordinates are written as the float32 values a float32 renderer reads back.
Built-in item types are written here (by type name); a registered item type
provides its own ``svg(fmt)``.
"""

from __future__ import annotations

from xml.sax.saxutils import escape

import numpy as np

from ..tiler.primitives import snap

__all__ = ["f32", "item_svg", "scene_svg"]


def f32(v: float) -> str:
    """The shortest decimal that reads back as float32(v): what tiny-skia will use."""
    return np.format_float_positional(np.float32(v), unique=True, trim="-")


def _paint(rgba, kind: str = "fill") -> str:
    r, g, b, a = (min(max(c, 0.0), 1.0) for c in rgba)
    text = f'{kind}="#{round(r * 255):02x}{round(g * 255):02x}{round(b * 255):02x}"'
    if a < 1.0:
        text += f' {kind}-opacity="{float(format(a, ".6g"))!r}"'
    return text


def _stroke_paint(rgba, width, cap, join=None, miter_limit=None) -> str:
    text = f'fill="none" {_paint(rgba, "stroke")} stroke-width="{float(format(width, ".9g"))!r}"'
    text += f' stroke-linecap="{cap}"'
    if join is not None:
        text += f' stroke-linejoin="{join}"'
        if join == "miter":
            text += f' stroke-miterlimit="{float(format(miter_limit, ".9g"))!r}"'
    return text


def _tri_path(tri: np.ndarray, fmt) -> str:
    (x0, y0), (x1, y1), (x2, y2) = tri
    if (x1 - x0) * (y2 - y0) - (y1 - y0) * (x2 - x0) < 0:  # one orientation, so nonzero = union
        (x1, y1), (x2, y2) = (x2, y2), (x1, y1)
    return f"M{fmt(x0)} {fmt(y0)}L{fmt(x1)} {fmt(y1)}L{fmt(x2)} {fmt(y2)}Z"


def _triangle(it, fmt) -> str:
    return f'<path d="{_tri_path(snap(it.points), fmt)}" {_paint(it.color)}/>'


def _mesh(it, fmt) -> str:
    tris = snap(it.vertices)[it.triangles]
    if it.colors is None:
        return f'<path d="{"".join(_tri_path(t, fmt) for t in tris)}" {_paint(it.color)}/>'
    return "\n".join(f'<path d="{_tri_path(t, fmt)}" {_paint(c)}/>' for t, c in zip(tris, it.colors.tolist()))


def _triangles(it, fmt) -> str:
    return "\n".join(
        f'<path d="{_tri_path(t, fmt)}" {_paint(c)}/>' for t, c in zip(snap(it.points), it.colors.tolist())
    )


def _line_element(x1, y1, x2, y2, rgba, width, cap, fmt) -> str:
    return f'<line x1="{fmt(x1)}" y1="{fmt(y1)}" x2="{fmt(x2)}" y2="{fmt(y2)}" {_stroke_paint(rgba, width, cap)}/>'


def _lines(it, fmt) -> str:
    return "\n".join(
        _line_element(*s[0], *s[1], c, w, it.cap, fmt)  # type: ignore[call-arg]  # s: two [x, y] pairs
        for s, w, c in zip(it.segments.tolist(), it.widths.tolist(), it.colors.tolist())
    )


def _line(it, fmt) -> str:
    return _line_element(*it.start, *it.end, it.color, it.width, it.cap, fmt)  # type: ignore[call-arg]  # two (x, y)


def _polyline(it, fmt) -> str:
    pts = " ".join(f"{fmt(x)},{fmt(y)}" for x, y in it.points.tolist())
    tag = "polygon" if it.closed else "polyline"
    return f'<{tag} points="{pts}" {_stroke_paint(it.color, it.width, it.cap, it.join, it.miter_limit)}/>'


def _path_data(d: str) -> str:
    return d.replace("&", "&amp;").replace('"', "&quot;").replace("<", "&lt;")


def _path(it, fmt) -> str:
    return f'<path d="{_path_data(it.d)}" fill-rule="{it.fill_rule}" {_paint(it.color)}/>'


def _rect(it, fmt) -> str:
    radii = f' rx="{fmt(it.rx)}" ry="{fmt(it.ry)}"' if it.rx else ""
    return (
        f'<rect x="{fmt(it.x)}" y="{fmt(it.y)}" width="{fmt(it.width)}" height="{fmt(it.height)}"{radii} '
        f"{_paint(it.color)}/>"
    )


def _circle(it, fmt) -> str:
    return f'<circle cx="{fmt(it.cx)}" cy="{fmt(it.cy)}" r="{fmt(it.r)}" {_paint(it.color)}/>'


def _ellipse(it, fmt) -> str:
    return f'<ellipse cx="{fmt(it.cx)}" cy="{fmt(it.cy)}" rx="{fmt(it.rx)}" ry="{fmt(it.ry)}" {_paint(it.color)}/>'


def _stroke(it, fmt) -> str:
    dash = ""
    if it.dash is not None:
        dash = f' stroke-dasharray="{" ".join(fmt(v) for v in it.dash)}" stroke-dashoffset="{fmt(it.dash_offset)}"'
    paint = _stroke_paint(it.color, it.width, it.cap, it.join, it.miter_limit)
    return f'<path d="{_path_data(it.d)}" {paint}{dash}/>'


#: Right-to-left embedding, pop directional formatting (UAX #9 X2, X9): an SVG renderer's bidi takes the
#: text's paragraph as left-to-right whatever its first strong character (resvg does, and so does CSS's
#: direction: ltr), so a right-to-left paragraph's lines are written embedded, which gives every character
#: the level the right-to-left paragraph gives it (the same visual order).
_RLE, _PDF = "\u202b", "\u202c"


def _rtl_paragraphs(text: str, direction) -> list[tuple[int, int]]:
    """[start, end) of the paragraphs of ``text`` whose base direction is right-to-left (rules P2/P3 unless
    ``direction`` sets it), split where layout_text splits them (str.splitlines' separators)."""
    from ..bidi import paragraph_level

    out, pos = [], 0
    for para in text.splitlines(keepends=True):
        if paragraph_level(para, direction) == 1:
            out.append((pos, pos + len(para)))
        pos += len(para)
    return out


def _font_family(fonts) -> str:
    """A CSS font-family list naming each font of the chain once, in order (quoted where not identifiers)."""
    names = []
    for f in fonts:
        fam = f.family
        ident = all(part.isidentifier() for part in fam.split(" ")) and "  " not in fam
        names.append(fam if ident else "'" + fam.replace("\\", "\\\\").replace("'", "\\'") + "'")
    return escape(", ".join(dict.fromkeys(names)), {'"': "&quot;"})


def _text(it, fmt) -> str:
    """``<text>`` with one ``<tspan>`` per laid-out line at glyphmask's line positions, so an SVG renderer
    shapes and rasterizes the same lines itself; font-family names the font and its fallbacks."""
    lay = it.layout()
    rtl = _rtl_paragraphs(lay.text, it.options.direction) if not lay.text.isascii() or it.options.direction else []
    spans = []
    for line in lay.lines:
        chunk = escape(lay.text[line.start : line.end])
        if chunk:
            if any(a <= line.start < b for a, b in rtl):
                chunk = _RLE + chunk + _PDF
            spans.append(f'<tspan x="{fmt(line.x)}" y="{fmt(line.baseline)}">{chunk}</tspan>')
    extra = f' letter-spacing="{fmt(it.letter_spacing)}"' if it.letter_spacing else ""
    if it.stroke_width > 0:  # SVG strokes both sides of the outline: twice the width, under the fill
        sc = it.color if it.stroke_color is None else it.stroke_color
        extra += (
            f' {_paint(sc, "stroke")} stroke-width="{fmt(2 * it.stroke_width)}" stroke-linejoin="round"'
            ' paint-order="stroke"'
        )
    return (
        f'<text font-family="{_font_family(it.svg_fonts())}" font-size="{fmt(it.size)}"{extra} '
        f'xml:space="preserve" {_paint(it.color)}>{"".join(spans)}</text>'
    )


_WRITERS = {
    "triangle": _triangle,
    "triangles": _triangles,
    "mesh": _mesh,
    "line": _line,
    "lines": _lines,
    "polyline": _polyline,
    "path": _path,
    "text": _text,
    "rect": _rect,
    "circle": _circle,
    "ellipse": _ellipse,
    "stroke": _stroke,
}


def item_svg(item, fmt=f32) -> str:
    """SVG elements for one built-in item (by its type name)."""
    return _WRITERS[item.type](item, fmt)


def scene_svg(scene) -> str:
    """The SVG document of a Scene (see Scene.to_svg)."""
    lines = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{scene.width}" height="{scene.height}" '
        f'viewBox="0 0 {scene.width} {scene.height}">'
    ]
    if scene.compositing == "samples":
        lines.append("<!-- compositing: samples (per-sample resolve); SVG composites shapes source-over -->")
    if scene.background is not None:
        lines.append(f'<rect width="{scene.width}" height="{scene.height}" {_paint(scene.background)}/>')
    lines += [it.svg(f32) for it in scene.items]
    lines.append("</svg>")
    return "\n".join(lines)
