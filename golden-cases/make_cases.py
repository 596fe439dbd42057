"""Write glyphmask's golden case scenes (golden-cases/<topic>/<case>.json), deterministically.

    python golden-cases/make_cases.py            # write/refresh every case JSON
    glyphmask golden update                # then render .svg + .png references through resvg-py

Every coordinate is a multiple of 1/256 px: it reads back exactly as float32 (what resvg uses) and
is unchanged by glyphmask's vertex snapping, so both renderers and the exact reference see the same
geometry. Random cases use Python's random.Random(seed), whose sequence is fixed across versions.
"""

from __future__ import annotations

import json
import math
import os
import random
import string
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
FONTS = ["DejaVuSans", "Cantarell-Regular", "InterVariable", "NotoSansArabic-Regular", "NotoSansDevanagari-Regular"]
SIZES = [8, 11, 16, 24, 48, 96]
#: Fonts without Latin letters: their multi-line case draws its Latin line with this fallback, named in the SVG.
LATIN_FALLBACK = {"NotoSansArabic-Regular": "DejaVuSans", "NotoSansDevanagari-Regular": "DejaVuSans"}


def q(v: float) -> float:
    """v rounded to a multiple of 1/256 (exact in float32 for |v| < 65536)."""
    return round(v * 256) / 256


def qp(x, y):
    return [q(x), q(y)]


# -- text -----------------------------------------------------------------------


def _samples(font: str, size: int) -> str:
    if font == "NotoSansArabic-Regular":
        return "مرحبا بالعالم" if size <= 24 else ("مرحبا" if size <= 48 else "سلام")
    if font == "NotoSansDevanagari-Regular":
        return "नमस्ते दुनिया" if size <= 24 else ("नमस्ते" if size <= 48 else "क्षि")
    return {
        8: "Hamburgefonstiv 0123 &@?",
        11: "Hamburgefonstiv 0123",
        16: "Hamburgefonstiv 01",
        24: "Hamburgefonts",
        48: "Ragfx",
        96: "Ag",
    }[size]


def _text_extent(item: dict) -> tuple[int, int]:
    """(right, bottom) of the item's ink box and advance box, rounded up (glyphmask's layout)."""
    from glyphmask.scene import Scene

    it = Scene.from_json({"width": 1, "height": 1, "items": [item]}).items[0]
    lay = it.layout()
    x1 = max(lay.bounds[2], lay.ink_bounds[2] + it.stroke_width if lay.ink_bounds else 0)
    y1 = max(lay.bounds[3], lay.ink_bounds[3] + it.stroke_width if lay.ink_bounds else 0)
    return math.ceil(x1), math.ceil(y1)


def _text_scene(items: list, pad: int = 3, **extra) -> dict:
    w = h = 1
    for it in items:
        r, b = _text_extent(it)
        w, h = max(w, r + pad), max(h, b + pad)
    return {"width": w, "height": h, **extra, "items": items}


#: Mixed-direction text (UAX #9 as glyphmask.bidi implements it; the SVG writes a right-to-left paragraph's
#: lines inside RLE ... PDF, so resvg orders them the same): DejaVu Sans alone, which has the Arabic, Hebrew,
#: Latin, digits and brackets used, so no character falls back to another font.
MIXED = {
    # paired brackets (rule N0) take the direction of their content or context, and RTL mirrors them
    "mixed-brackets-rtl": "قال (مرحبا) و [abc] و {نعم}",
    # European numbers, a percent sign, Arabic-Indic digits and a sign inside Arabic
    "mixed-numbers-rtl": "العدد 123 و 45.6% و ٣٤٥ و -7",
    # an embedded left-to-right run in Arabic, and one with brackets and a number in Hebrew
    "mixed-ltr-in-rtl": "مرحبا hello world بالعالم\nשלום (abc 123) עולם",
    # the reverse: Arabic and a bracketed list of numbers inside an English sentence
    "mixed-rtl-in-ltr": "Hello مرحبا بالعالم (1, 2) world",
}


def mixed_direction_cases() -> dict:
    out = {}
    for name, text in MIXED.items():
        item = {"type": "text", "text": text, "font": "DejaVuSans", "size": 15, "at": [q(3.5), q(16.25)]}
        out[name] = _text_scene([dict(item, line_height=1.3, color="#1a3360")], background="#ffffff")
    # a wrapped right-to-left paragraph with embedded numbers and Latin, right-aligned
    wrapped = dict(item, text="مرحبا بالعالم 2026 (abc) مرحبا بالعالم 42 نعم", max_width=120, align="right")
    out["mixed-wrapped-rtl"] = _text_scene([wrapped], pad=5)
    return out


def text_cases() -> dict:
    out = {}
    for font in FONTS:
        short = font.split("-")[0].lower()
        for size in SIZES:
            s = _samples(font, size)
            first = {"type": "text", "text": s, "font": font, "size": size, "at": [2, round(size * 1.05) + 1]}
            lh = round(size * 1.3)
            second = dict(first, at=[q(2.37), q(first["at"][1] + lh + 0.61)])  # fractional origin
            out[f"{short}-{size:02d}px"] = _text_scene([first, second])
        fb = LATIN_FALLBACK.get(font)
        # A font without Latin draws its Latin line with the fallback: one word, since resvg draws a run with
        # the fallback font whole where that font has all of it (the space too), glyphmask only what the
        # first font lacks.
        out[f"{short}-multiline"] = _text_scene(
            [
                {
                    "type": "text",
                    "text": _samples(font, 16) + "\n" + _samples(font, 11) + ("\nLatin" if fb else "\nline three"),
                    "font": font,
                    **({"fallback": [fb]} if fb else {}),
                    "size": 15,
                    "at": [q(3.5), q(16.25)],
                    "line_height": 1.2,
                    "color": "#1a3360",
                }
            ],
            background="#ffffff",
        )
        para = (
            "The quick brown fox jumps over the lazy dog, twice."
            if short not in ("notosansarabic", "notosansdevanagari")
            else _samples(font, 16) + " " + _samples(font, 11) + " " + _samples(font, 16)
        )
        out[f"{short}-wrapped"] = _text_scene(
            [
                {
                    "type": "text",
                    "text": para,
                    "font": font,
                    "size": 13,
                    "at": [q(4.25), q(14.75)],
                    "max_width": 110,
                    "align": "center" if len(out) % 2 else "right",
                    "color": [40, 40, 40, 0.85],
                }
            ],
            pad=6,
        )
    out.update(mixed_direction_cases())
    out["dejavusans-translucent-on-dark"] = _text_scene(
        [
            {"type": "text", "text": "Light on dark 123", "size": 18, "at": [q(3.75), 22], "color": "#ffffffb3"},
            {
                "type": "text",
                "text": "spaced out",
                "size": 14,
                "at": [4, 44],
                "letter_spacing": 1.5,
                "color": "#ffcc00",
            },
        ],
        background="#202830",
    )
    out["inter-over-shapes"] = _text_scene(
        [
            {
                "type": "text",
                "text": "Text over colour",
                "font": "InterVariable",
                "size": 20,
                "at": [q(2.5), q(24.5)],
                "color": "#0044aacc",
            }
        ],
        pad=4,
    )
    out["inter-over-shapes"]["items"].insert(
        0, {"type": "triangle", "points": [[0, 0], [170, 6], [20, 34]], "color": "#ff880066"}
    )
    # Outline text (stroke_width, Pillow's meaning: the glyphs grown by the width, round joins, under the fill).
    # The SVG strokes the outline twice as wide with paint-order="stroke"; with an opaque fill over it that is
    # the same picture. Strokes stay above 1 px in SVG terms (tiny-skia draws thinner ones as hairlines).
    out["dejavusans-stroked"] = _text_scene(
        [
            {
                "type": "text",
                "text": "Outline 1 px",
                "size": 16,
                "at": [3, 19],
                "color": "#ffffff",
                "stroke_width": 1,
                "stroke_color": "#1d2b53",
            },
            {
                "type": "text",
                "text": "Outline 2.5 px",
                "size": 24,
                "at": qp(4.37, 49.61),
                "color": "#ffd700",
                "stroke_width": 2.5,
                "stroke_color": "#000000",
            },
        ],
        pad=4,
        background="#8fa0b0",
    )
    out["cantarell-stroked-wide"] = _text_scene(
        [
            {
                "type": "text",
                "text": "Rag&",
                "font": "Cantarell-Regular",
                "size": 44,
                "at": qp(6.25, 46.5),
                "color": "#7e2553",
                "stroke_width": 4.5,
            }
        ],
        pad=6,
    )
    out["inter-stroked-small"] = _text_scene(
        [
            {
                "type": "text",
                "text": "Small outlined text 0123",
                "font": "InterVariable",
                "size": 11,
                "at": qp(2.5, 12.25),
                "color": "#ffffff",
                "stroke_width": 0.75,
                "stroke_color": "#000000",
            }
        ],
        background="#3a7d44",
    )
    return out


def glyph_cases() -> dict:
    out = {}
    for c in string.printable[:95]:  # 0x20..0x7e in string.printable's order
        items = [
            {"type": "text", "text": c, "size": 16, "at": [3, 17]},
            {"type": "text", "text": c, "size": 16, "at": [q(25.3125), q(17.5625)]},
        ]
        out[f"u{ord(c):04x}"] = {"width": 48, "height": 24, "items": items}
    return dict(sorted(out.items()))


# -- triangles and meshes ------------------------------------------------------------


def _grid_mesh(nx, ny, x0, y0, dx, dy, jitter, seed):
    rnd = random.Random(seed)
    verts = []
    for j in range(ny + 1):
        for i in range(nx + 1):
            jx = jitter * (rnd.random() - 0.5) if 0 < i < nx else 0.0
            jy = jitter * (rnd.random() - 0.5) if 0 < j < ny else 0.0
            verts.append(qp(x0 + i * dx + jx, y0 + j * dy + jy))
    tris = []
    for j in range(ny):
        for i in range(nx):
            a = j * (nx + 1) + i
            b, c, d = a + 1, a + nx + 1, a + nx + 2
            tris += [[a, b, d], [a, d, c]] if (i + j) % 2 else [[a, b, c], [b, d, c]]
    return verts, tris


def triangle_cases() -> dict:
    out = {}
    tri = lambda pts, color="#000": {"type": "triangle", "points": [qp(*p) for p in pts], "color": color}  # noqa: E731
    out["large"] = {"width": 64, "height": 64, "items": [tri([(2.3, 3.1), (61.7, 9.4), (13.2, 60.6)])]}
    out["large-translucent-on-white"] = {
        "width": 64,
        "height": 64,
        "background": "#fff",
        "items": [
            tri([(2.3, 3.1), (61.7, 9.4), (13.2, 60.6)], "#3366cc80"),
            tri([(60.1, 58.2), (5.5, 40.25), (50.3, 2.7)], "#cc330099"),
        ],
    }
    out["pixel-aligned"] = {"width": 24, "height": 24, "items": [tri([(2, 2), (22, 2), (2, 22)])]}
    out["half-pixel-aligned"] = {"width": 24, "height": 24, "items": [tri([(2.5, 2.5), (21.5, 2.5), (2.5, 21.5)])]}
    out["obtuse"] = {"width": 64, "height": 24, "items": [tri([(1.2, 20.3), (62.4, 21.9), (30.7, 3.3)], "#a0f")]}
    rnd = random.Random(1)
    tiny = []
    for k in range(24):
        cx, cy = 3 + (k % 6) * 5 + rnd.random(), 3 + (k // 6) * 5 + rnd.random()
        r = 0.15 + 0.1 * (k % 6)
        tiny.append(
            tri(
                [
                    (cx + r * math.cos(a), cy + r * math.sin(a))
                    for a in (rnd.random() * 6.28, rnd.random() * 6.28 + 2.1, rnd.random() * 6.28 + 4.2)
                ]
            )
        )
    out["tiny"] = {"width": 32, "height": 24, "items": tiny}
    for width in (0.125, 0.5, 1.5):
        items = []
        for k, ang in enumerate((1, 8, 30, 45, 60, 89)):
            a = math.radians(ang)
            cx, cy = 16 + (k % 3) * 32, 16 + (k // 3) * 32
            ux, uy = math.cos(a) * 14, math.sin(a) * 14
            nx, ny = -math.sin(a) * width, math.cos(a) * width
            items.append(tri([(cx - ux, cy - uy), (cx + ux + nx, cy + uy + ny), (cx + ux - nx, cy + uy - ny)]))
        out[f"slivers-{str(width).replace('.', 'p')}px"] = {"width": 96, "height": 64, "items": items}
    rnd = random.Random(7)
    items = []
    for _ in range(40):
        pts = [(rnd.uniform(-4, 68), rnd.uniform(-4, 52)) for _ in range(3)]
        col = [rnd.randrange(256), rnd.randrange(256), rnd.randrange(256), round(rnd.uniform(0.2, 0.9), 3)]
        items.append(tri(pts, col))
    out["random-translucent"] = {"width": 64, "height": 48, "background": "#f0f0f0", "items": items}
    v, t = _grid_mesh(6, 4, 3.25, 2.75, 9.5, 10.25, 5.0, 3)
    out["mesh-union"] = {
        "width": 64,
        "height": 48,
        "items": [{"type": "mesh", "vertices": v, "triangles": t, "color": "#204080"}],
    }
    colors = [f"#{(37 * k) % 256:02x}{(91 * k + 40) % 256:02x}{(53 * k + 90) % 256:02x}" for k in range(len(t))]
    out["mesh-colors"] = {
        "width": 64,
        "height": 48,
        "background": "#fff",
        "items": [{"type": "mesh", "vertices": v, "triangles": t, "colors": colors}],
    }
    out["mesh-colors-samples"] = {
        "width": 64,
        "height": 48,
        "background": "#fff",
        "compositing": "samples",
        "_golden": {
            "criteria": ["b"],
            "why": "samples compositing resolves shared edges "
            "per sample (no background seams); tiny-skia composites each "
            "triangle source-over, so its shared edges show seams",
        },
        "items": [{"type": "mesh", "vertices": v, "triangles": t, "colors": colors}],
    }
    out["mesh-64-samples"] = {
        "width": 64,
        "height": 48,
        "samples": 64,
        "items": [{"type": "mesh", "vertices": v, "triangles": t, "color": "#000"}],
    }
    fan = [qp(32, 24)] + [
        qp(32 + 21 * math.cos(k * math.pi / 8), 24 + 21 * math.sin(k * math.pi / 8)) for k in range(16)
    ]
    out["mesh-fan-translucent"] = {
        "width": 64,
        "height": 48,
        "background": "#fff",
        "items": [
            {
                "type": "mesh",
                "vertices": fan,
                "triangles": [[0, 1 + k, 1 + (k + 1) % 16] for k in range(16)],
                "color": "#00806099",
            }
        ],
    }
    out["slope-quarter"] = {
        "width": 48,
        "height": 40,
        "_golden": {
            "criteria": ["a"],
            "why": "known limitation, reported: edges of slope 1/4 or 4 run parallel to the rows of "
            "the 16-sample rotated grid (atan(1/4)), whose samples then fall on 4 lines: 5 coverage levels, errors up "
            "to 1/8, while tiny-skia's spans of integer-vertex edges are nearly exact here",
        },
        "items": [tri([(1, 1), (15, 8), (3, 11)]), tri([(20, 3), (46, 24), (24, 37)], "#0058")],
    }
    out["edge-masks-exact"] = {
        "width": 64,
        "height": 64,
        "edge_masks": "exact",
        "items": [tri([(2.3, 3.1), (61.7, 9.4), (13.2, 60.6)], "#800")],
    }
    return out


# -- lines --------------------------------------------------------------------------

ANGLES = [0, 7, 15, 22.5, 30, 37, 45, 52, 60, 68, 75, 83, 90, 105, 135, 160]


def line_cases() -> dict:
    out = {}
    for width in (0.25, 0.5, 0.75, 1, 1.5, 2, 3, 5, 8, 12, 20):
        for cap in ("butt", "square", "round"):
            length = 14.0
            cell = math.ceil(length + width * (1.5 if cap != "butt" else 1.0) + 4)
            items = []
            for k, ang in enumerate(ANGLES):
                a = math.radians(ang)
                cx, cy = (k % 4 + 0.5) * cell + 0.3 * (k % 3), (k // 4 + 0.5) * cell + 0.2 * (k % 5)
                dx, dy = 0.5 * length * math.cos(a), 0.5 * length * math.sin(a)
                color = "#000" if k % 4 else "#1060c0a0"  # every fourth translucent
                items.append(
                    {
                        "type": "line",
                        "from": qp(cx - dx, cy - dy),
                        "to": qp(cx + dx, cy + dy),
                        "width": width,
                        "cap": cap,
                        "color": color,
                    }
                )
            sc = {"width": 4 * cell, "height": 4 * cell, "items": items}
            if width <= 1:
                sc["_golden"] = {
                    "criteria": ["b"],
                    "why": "hairline (width <= 1 px): tiny-skia draws it with its "
                    "hairline algorithm, glyphmask as a 1 px wide stroke with alpha scaled by the width "
                    "(for width 1, at full alpha); compared against the exact stroke of the true width",
                }
            out[f"w{str(width).replace('.', 'p')}-{cap}"] = sc
    pts = [qp(6, 40), qp(20, 8), qp(34, 36), qp(50, 10), qp(58, 30)]
    for join in ("miter", "bevel", "round"):
        out[f"polyline-{join}"] = {
            "width": 64,
            "height": 48,
            "items": [
                {"type": "polyline", "points": pts, "width": 5, "join": join, "cap": "butt", "color": "#333"},
                {
                    "type": "polyline",
                    "points": [qp(x, y + 2.5) for x, y in [(8, 44), (30, 42.5), (56, 45)]],
                    "width": 2.5,
                    "join": join,
                    "cap": "round",
                    "color": "#c0306080",
                },
            ],
        }
    out["polyline-closed"] = {
        "width": 48,
        "height": 48,
        "items": [
            {
                "type": "polyline",
                "points": [qp(8, 8), qp(40, 10), qp(36, 40), qp(10, 34)],
                "closed": True,
                "width": 3.5,
                "join": "miter",
                "color": "#060",
            }
        ],
    }
    return out


# -- paths --------------------------------------------------------------------------


def _star(n, cx, cy, R, rule, rot=-90.0):
    """{n/2} star path, and its exact decomposition into non-overlapping contours for ``rule``."""
    ang = [math.radians(rot + 360.0 * k / n) for k in range(n)]
    outer = [(cx + R * math.cos(a), cy + R * math.sin(a)) for a in ang]
    order = [(2 * k) % n for k in range(n)]
    d = "M" + " L".join(f"{q(outer[i][0])} {q(outer[i][1])}" for i in order) + " Z"
    # the edges cross on a circle of radius r, half-way between the outer vertices
    r = R * math.cos(2 * math.pi / n) / math.cos(math.pi / n)
    inner = [(cx + r * math.cos(a + math.pi / n), cy + r * math.sin(a + math.pi / n)) for a in ang]
    # the reference uses the exact star (the path's own vertices are 1/256-rounded: same to 1/512 px)
    if rule == "nonzero":
        pts = [p for k in range(n) for p in (outer[k], inner[k])]
        ref = "M" + " L".join(f"{x!r} {y!r}" for x, y in pts) + " Z"
    else:  # the points (winding 1); the centre has winding 2
        ref = "".join(
            f"M{inner[k - 1][0]!r} {inner[k - 1][1]!r} L{outer[k][0]!r} {outer[k][1]!r} "
            f"L{inner[k][0]!r} {inner[k][1]!r} Z "
            for k in range(n)
        )
    return d, ref


def _circle(cx, cy, r, sweep=1):
    return (
        f"M{q(cx - r)} {q(cy)} A{q(r)} {q(r)} 0 1 {sweep} {q(cx + r)} {q(cy)} "
        f"A{q(r)} {q(r)} 0 1 {sweep} {q(cx - r)} {q(cy)} Z"
    )


def path_cases() -> dict:
    out = {}
    P = lambda d, color="#000", rule="nonzero": {"type": "path", "d": d, "fill_rule": rule, "color": color}  # noqa
    out["quadratic"] = {
        "width": 64,
        "height": 48,
        "items": [P("M4.25 40.5 Q16 2 32.5 24 T60.75 20.25 L58 44 Q30 30.5 4.25 40.5 Z")],
    }
    out["cubic"] = {
        "width": 64,
        "height": 48,
        "items": [P("M3.5 24 C10 -6 28 50 36.25 20 S58 4 60.5 30 C50 46 20 46 3.5 24 Z", "#246")],
    }
    out["cubic-loop-evenodd"] = {
        "width": 64,
        "height": 48,
        "items": [P("M6 40 C70 -20 -6 -20 58 40 Z", "#600", "evenodd")],
    }
    out["circle-arcs"] = {"width": 48, "height": 48, "items": [P(_circle(24.3, 23.7, 19.6))]}
    out["small-circles"] = {
        "width": 64,
        "height": 16,
        "items": [P(_circle(4 + 7.5 * k + 0.37 * k, 8.2, 0.5 + 0.5 * k)) for k in range(8)],
    }
    out["ring-hole-nonzero"] = {
        "width": 48,
        "height": 48,
        "items": [P(_circle(24, 24, 20) + " " + _circle(24.5, 23.5, 11, sweep=0), "#0a5")],
    }
    out["ring-hole-evenodd"] = {
        "width": 48,
        "height": 48,
        "items": [P(_circle(24, 24, 20) + " " + _circle(24.5, 23.5, 11), "#0a5", "evenodd")],
    }
    out["rect-holes"] = {
        "width": 64,
        "height": 40,
        "items": [
            P(
                "M2.5 2.5 H61.5 V37.5 H2.5 Z M8 8 V20 H20 V8 Z M26.25 10.75 V30.25 H40.5 V10.75 Z "
                "M46 6 V34 H56.125 V6 Z",
                "#333",
            )
        ],
    }
    out["letter-like"] = {
        "width": 48,
        "height": 56,
        "items": [P("M6 52 L21 4 H28 L43 52 H35.5 L31.6 39.5 H17.4 L13.5 52 Z M19.5 32.5 H29.5 L24.5 15.5 Z", "#112")],
    }
    for n in (5, 7, 9):
        for rule in ("nonzero", "evenodd"):
            d, ref = _star(n, 32.25, 32.5, 28.5, rule)
            out[f"star{n}-{rule}"] = {
                "width": 64,
                "height": 64,
                "_golden": {"reference": {"d": ref, "fill_rule": "nonzero", "color": "#000"}},
                "items": [P(d, "#000", rule)],
            }
    out["overlap-translucent"] = {
        "width": 64,
        "height": 48,
        "background": "#fff",
        "items": [
            P(_circle(22, 24, 16), "#ff000080"),
            P(_circle(40, 22, 17), "#0000ff80"),
            P(_circle(31, 30, 12), "#00aa0080"),
        ],
    }
    out["thin-ring"] = {
        "width": 48,
        "height": 48,
        "items": [P(_circle(24, 24, 18) + " " + _circle(24, 24, 17.8125), "#000", "evenodd")],
        "_golden": {
            "criteria": ["b"],
            "why": "a 0.19 px ring: features thinner than 1/4 px vanish or alias in "
            "tiny-skia's quarter-pixel rows; glyphmask keeps about the true coverage",
            "reference": {"d": _circle(24, 24, 18) + " " + _circle(24, 24, 17.8125, sweep=0), "fill_rule": "nonzero"},
        },
    }
    out["thin-curves"] = {
        "width": 64,
        "height": 32,
        "items": [P("M2 28 C20 -4 44 36 62 4 L62 5.5 C44 37.5 20 -2.5 2 29.5 Z", "#000")],
    }
    return out


# -- clipping -------------------------------------------------------------------------


def clipping_cases() -> dict:
    out = {}
    tri = lambda pts, color="#000": {"type": "triangle", "points": [qp(*p) for p in pts], "color": color}  # noqa: E731
    W, H = 40, 32
    out["triangle-left"] = {"width": W, "height": H, "items": [tri([(-13.3, 4.2), (20.6, 15.1), (-6.2, 29.7)])]}
    out["triangle-right"] = {"width": W, "height": H, "items": [tri([(53.3, 4.2), (19.4, 17.1), (46.2, 29.7)])]}
    out["triangle-top"] = {"width": W, "height": H, "items": [tri([(4.2, -12.3), (20.1, 18.6), (35.7, -7.2)])]}
    out["triangle-bottom"] = {"width": W, "height": H, "items": [tri([(4.2, 43.3), (21.1, 12.4), (35.7, 39.2)])]}
    out["triangle-all-edges"] = {
        "width": W,
        "height": H,
        "items": [tri([(-30.1, -20.3), (90.2, 8.7), (-10.4, 70.6)], "#33669980")],
    }
    out["circle-corners"] = {
        "width": W,
        "height": H,
        "items": [
            {"type": "path", "d": "M-9 0 A9.25 9.25 0 1 1 9 0 A9.25 9.25 0 1 1 -9 0 Z", "color": "#a00"},
            {"type": "path", "d": "M31 32 A9.25 9.25 0 1 1 49 32 A9.25 9.25 0 1 1 31 32 Z", "color": "#0a0"},
            {"type": "path", "d": "M31 0 A9.25 9.25 0 1 1 49 0 A9.25 9.25 0 1 1 31 0 Z", "color": "#00a"},
            {"type": "path", "d": "M-9 32 A9.25 9.25 0 1 1 9 32 A9.25 9.25 0 1 1 -9 32 Z", "color": "#aa0"},
        ],
    }
    out["lines-crossing"] = {
        "width": W,
        "height": H,
        "items": [
            {"type": "line", "from": qp(-5.3, 10.2), "to": qp(45.7, 14.9), "width": 4, "cap": "round"},
            {
                "type": "line",
                "from": qp(12.2, -6.1),
                "to": qp(25.3, 40.4),
                "width": 6,
                "cap": "square",
                "color": "#0608",
            },
            {"type": "line", "from": qp(-3, 30), "to": qp(43, 2), "width": 2.5, "cap": "butt", "color": "#800"},
        ],
    }
    out["paths-far-outside"] = {
        "width": W,
        "height": H,
        "items": [
            {"type": "path", "d": "M-5000 -4000 L5000 -3000 L20.5 16.25 Z", "color": "#000"},
            {"type": "path", "d": "M-3000 5000 C-100 20 300 20 6000 5000 Z", "color": "#00f8"},
        ],
    }
    v, t = _grid_mesh(4, 3, -7.3, -5.6, 14.2, 14.7, 4.0, 11)
    out["mesh-crossing"] = {
        "width": W,
        "height": H,
        "items": [{"type": "mesh", "vertices": v, "triangles": t, "color": "#552200"}],
    }
    out["text-crossing"] = {
        "width": 60,
        "height": 24,
        "items": [
            {"type": "text", "text": "Clipped text", "size": 20, "at": [q(-7.5), q(13.25)]},
            {"type": "text", "text": "edges", "size": 20, "at": [q(30.5), q(30.5)], "color": "#0057"},
        ],
    }
    return out


# -- colour glyphs (drawn by render_text: golden-cases/README.md, glyphmask.golden.cases.TextCase) -------------


def color_cases() -> dict:
    """COLR v1 and v0 test fonts (tests/data, tools/gen_color_fonts.py), the bundled Noto Color Emoji and the
    CBDT test font, at an integer and a fractional pen, black text (resvg paints the foreground black).
    COLR glyphs whose paints resvg does not draw are left out: sweep gradients (g), composite modes
    (n-r), the foreground at half alpha (u); repeating gradients (c, f) too, whose wraps are colour jumps
    a float rounding puts on either side of a pixel centre."""
    fonts = {
        "colr1": ("tests/data/colr1.ttf", "abdehijklmst"),
        "colr0": ("tests/data/colr0.ttf", "AB"),
        "emoji": ("NotoColorEmoji", "🍎👍🌈🔥🎉🚀"),
        "cbdt": ("tests/data/cbdt.ttf", "😀🍎"),
    }
    out = {}
    for key, (font, text) in fonts.items():
        for size, at in ((40, (4, 44)), (17, (q(3.25), q(20.5625)))):
            w = math.ceil(len(text) * size * (1.3 if key in ("emoji", "cbdt") else 1.05)) + 8
            out[f"{key}-{size}px"] = {
                "width": w,
                "height": math.ceil(size * 1.45),
                "background": "#ffffff",
                "render_text": {"text": text, "font": font, "size": size, "at": list(at), "color": "#000000"},
                "_golden": {"criteria": ["a"], "why": "colour glyphs: no exact reference"},
            }
            if key == "cbdt":  # the 109 ppem PNGs shrunk 2.7x and 6.4x: two resampling filters
                out[f"{key}-{size}px"]["_golden"].update(
                    tolerance={"max_diff": 128},
                    why=(
                        "colour glyphs: no exact reference. Bitmap: glyphmask low-passes (Lanczos widened by the "
                        "reduction), resvg interpolates a few source pixels; at an internal edge of contrast C through "
                        "a pixel's middle they differ by up to C/2 = 128"
                    ),
                )
    return out


# -- shapes: rect, circle, ellipse, stroked paths, transforms ---------------------------------------------------


def shape_cases() -> dict:
    """The shape items against tiny-skia's own <rect>, <circle>, <ellipse>, stroked <path> and <g transform>.
    Fills have an exact reference; strokes (overlapping pieces) are compared with tiny-skia only. Dashes run
    along straight segments: along curves tiny-skia's dashes drift from their arc-length places (it measures a
    curve on chords within 1/2 px, Skia's contour measure), by up to 163 levels on these cases' curves and 143
    on a 2.5 px wide [3, 3] dash round a circle of radius 20 (tests/test_shapes.py checks dash lengths)."""
    rot = lambda deg, tx, ty: [  # noqa: E731  # a rotation about the origin, then a translation
        q(math.cos(math.radians(deg))),
        q(math.sin(math.radians(deg))),
        -q(math.sin(math.radians(deg))),
        q(math.cos(math.radians(deg))),
        tx,
        ty,
    ]
    curve = "M6 34 C 14 4 30 4 34 24 S 50 40 58 12 Q 62 4 70 10"
    out = {
        "rects": {
            "width": 72,
            "height": 40,
            "background": "#ffffff",
            "items": [
                {"type": "rect", "x": q(3.3), "y": q(4.6), "width": q(20.5), "height": q(12.25), "color": "#264653"},
                {"type": "rect", "x": 28, "y": 4, "width": 18, "height": 14, "rx": 4, "color": "#2a9d8f"},
                {"type": "rect", "x": q(50.5), "y": q(3.5), "width": 18, "height": 30, "rx": 9, "ry": 20},
                {
                    "type": "rect",
                    "x": q(4.75),
                    "y": 21,
                    "width": 40,
                    "height": q(14.5),
                    "ry": q(5.5),
                    "color": "#e76f5199",
                },
                {"type": "rect", "x": 14, "y": 14, "width": 24, "height": 12, "rx": 3, "color": "#f4a26180"},
            ],
        },
        "circles-ellipses": {
            "width": 80,
            "height": 48,
            "items": [
                {"type": "circle", "cx": q(6.3), "cy": q(6.6), "r": q(0.75)},
                {"type": "circle", "cx": q(14.5), "cy": q(7.25), "r": q(3.5), "color": "#1d3557"},
                {"type": "circle", "cx": q(34.2), "cy": q(22.7), "r": q(18.25), "color": "#457b9dcc"},
                {"type": "ellipse", "cx": q(60.4), "cy": 24, "rx": q(16.5), "ry": q(6.25), "color": "#e63946b3"},
                {"type": "ellipse", "cx": 62, "cy": 24, "rx": 4, "ry": q(19.5), "color": "#a8dadc"},
            ],
        },
        "transform-fills": {
            "width": 96,
            "height": 56,
            "background": "#fdf6e3",
            "items": [
                {"type": "rect", "x": -10, "y": -6, "width": 20, "height": 12, "transform": rot(30, 16, 16)},
                {
                    "type": "rect",
                    "x": 0,
                    "y": 0,
                    "width": 24,
                    "height": 16,
                    "rx": 5,
                    "color": "#268bd2",
                    "transform": [1, 0, q(0.4), 1, 34, 6],
                },
                {
                    "type": "ellipse",
                    "cx": 0,
                    "cy": 0,
                    "rx": 12,
                    "ry": 5,
                    "color": "#d33682b3",
                    "transform": rot(-35, 78, 16),
                },
                {
                    "type": "circle",
                    "cx": 0,
                    "cy": 0,
                    "r": 6,
                    "color": "#859900",
                    "transform": [2, 0, 0, q(0.75), 20, 42],
                },
                {
                    "type": "triangle",
                    "points": [[0, 0], [14, 2], [3, 12]],
                    "color": "#cb4b16",
                    "transform": rot(60, 52, 30),
                },
                {
                    "type": "path",
                    "d": "M0 0 h12 v12 h-12 z M3 3 v6 h6 v-6 z",
                    "fill_rule": "nonzero",
                    "color": "#6c71c4",
                    "transform": [q(1.5), q(0.25), q(-0.5), q(1.25), 70, 34],
                },
            ],
        },
    }
    out["transform-text"] = {  # text filled from its glyph outlines; tiny-skia turns its own <text> outlines
        "width": 96,
        "height": 64,
        "background": "#ffffff",
        "items": [
            {
                "type": "text",
                "text": "Turn",
                "size": 24,
                "at": [0, 0],
                "color": "#073642",
                "transform": rot(-20, 8, 40),
            },
            {
                "type": "text",
                "text": "skew",
                "font": "InterVariable",
                "size": 18,
                "at": [0, 0],
                "color": "#b58900",
                "transform": [1, 0, q(-0.3), 1, 52, 56],
            },
        ],
    }
    for join, cap in (("miter", "butt"), ("bevel", "square"), ("round", "round")):
        out[f"stroke-{join}-{cap}"] = {
            "width": 76,
            "height": 48,
            "items": [
                {"type": "stroke", "d": curve, "width": 5, "join": join, "cap": cap, "color": "#333"},
                {
                    "type": "stroke",
                    "d": "M8 40 L20 44 L32 38 Z M44 38 l10 8 l10 -8",
                    "width": q(2.5),
                    "join": join,
                    "cap": cap,
                    "color": "#c0306080",
                },
            ],
        }
    out["stroke-dashes"] = {
        "width": 80,
        "height": 56,
        "background": "#ffffff",
        "items": [
            {
                "type": "stroke",
                "d": "M4 30 L16 6 L28 30 L40 6 L52 30 L64 6 L76 30",
                "width": 3,
                "cap": "round",
                "join": "round",
                "dash": [6, 4],
                "color": "#1d3557",
            },
            {"type": "stroke", "d": "M6 42 H40 V52 H6 Z", "width": 2, "dash": [5, 3, 1, 3], "dash_offset": 2},
            {
                "type": "stroke",
                "d": "M48 40 L76 40 L76 52 L48 52 Z",
                "width": q(2.5),
                "cap": "butt",
                "join": "round",
                "dash": [3],
                "color": "#e76f51",
            },
        ],
    }
    out["transform-strokes"] = {
        "width": 96,
        "height": 56,
        "items": [
            {"type": "line", "from": [-12, 0], "to": [12, 0], "width": 4, "cap": "round", "transform": rot(25, 18, 14)},
            {
                "type": "polyline",
                "points": [[0, 0], [10, 8], [20, 0], [30, 8]],
                "width": 2,
                "join": "miter",
                "color": "#2a9d8f",
                "transform": [q(1.5), 0, 0, q(1.5), 40, 4],
            },
            {
                "type": "stroke",
                "d": "M0 0 C 8 -10 16 10 24 0",
                "width": 3,
                "cap": "round",
                "join": "round",
                "color": "#e63946",
                "transform": [2, 0, 0, 1, 4, 40],
            },
            {
                "type": "stroke",
                "d": "M0 0 L20 0 L20 12",
                "width": 3,
                "join": "bevel",
                "transform": [1, 0, q(0.5), 1, 66, 36],
            },
        ],
    }
    return out


TOPICS = {
    "text": text_cases,
    "glyphs": glyph_cases,
    "triangles": triangle_cases,
    "lines": line_cases,
    "paths": path_cases,
    "clipping": clipping_cases,
    "color": color_cases,
    "shapes": shape_cases,
}


def build_cases(root: str = HERE) -> list[str]:
    """Write every case JSON under ``root``; returns the case ids. Lists case files it did not write."""
    ids = []
    for topic, make in TOPICS.items():
        folder = os.path.join(root, topic)
        os.makedirs(folder, exist_ok=True)
        cases = make()
        for name, sc in cases.items():
            text = json.dumps(sc, indent=1, ensure_ascii=False) + "\n"
            path = os.path.join(folder, f"{name}.json")
            old = open(path, encoding="utf-8").read() if os.path.exists(path) else None
            if old != text:
                with open(path, "w", encoding="utf-8", newline="\n") as f:
                    f.write(text)
            ids.append(f"{topic}/{name}")
        for fn in sorted(os.listdir(folder)):
            if fn.endswith(".json") and fn[:-5] not in cases:
                print(f"not generated (remove it or add it here): {topic}/{fn}", file=sys.stderr)
    return ids


if __name__ == "__main__":
    print(f"{len(build_cases())} cases written under {HERE}")
