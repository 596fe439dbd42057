"""Colours: CSS colour strings and (r, g, b[, a]) tuples -> straight-alpha floats in 0..1.

The one colour parser of the library, the CLI, the service and scenes. Forms:

- hex: ``#rgb``, ``#rgba``, ``#rrggbb``, ``#rrggbbaa``;
- the 148 CSS Color 4 names (``red``, ``rebeccapurple``, ...) and ``transparent``;
- ``rgb()``/``rgba()`` and ``hsl()``/``hsla()`` in comma or space syntax:
  ``rgb(255, 0, 0)``, ``rgb(100% 0% 0% / 50%)``, ``hsl(120deg 100% 25% / 0.5)``
  (channels 0..255 or percentages, hue in degrees or with a deg, rad, grad or
  turn unit, alpha a number 0..1 or a percentage; values out of range are
  refused, not clamped);
- a tuple or list ``(r, g, b[, a])`` read as Pillow reads it: integers are
  0..255 (alpha too: ``(255, 0, 0, 128)`` is half-transparent red), floats
  are 0..1; r, g and b are all integers or all floats, alpha either
  (``(255, 0, 0, 0.5)`` is also half-transparent red). So ``(255, 0, 0, 1)``
  is alpha 1/255, as in Pillow: write opaque as 255, 1.0 or leave alpha out.
"""

from __future__ import annotations

import colorsys
import math
import re
from collections.abc import Sequence
from typing import Any

from .check import fail, finite

__all__ = ["NAMED_COLORS", "parse_color"]

_HEX = re.compile(r"#([0-9a-fA-F]{3,4}|[0-9a-fA-F]{6}|[0-9a-fA-F]{8})")

# CSS Color 4 named colours (148; tests check them against Pillow's ImageColor.colormap).
_NAMES = (
    "aliceblue f0f8ff antiquewhite faebd7 aqua 00ffff aquamarine 7fffd4 azure f0ffff beige f5f5dc bisque ffe4c4 "
    "black 000000 blanchedalmond ffebcd blue 0000ff blueviolet 8a2be2 brown a52a2a burlywood deb887 cadetblue "
    "5f9ea0 chartreuse 7fff00 chocolate d2691e coral ff7f50 cornflowerblue 6495ed cornsilk fff8dc crimson dc143c "
    "cyan 00ffff darkblue 00008b darkcyan 008b8b darkgoldenrod b8860b darkgray a9a9a9 darkgreen 006400 darkgrey "
    "a9a9a9 darkkhaki bdb76b darkmagenta 8b008b darkolivegreen 556b2f darkorange ff8c00 darkorchid 9932cc darkred "
    "8b0000 darksalmon e9967a darkseagreen 8fbc8f darkslateblue 483d8b darkslategray 2f4f4f darkslategrey 2f4f4f "
    "darkturquoise 00ced1 darkviolet 9400d3 deeppink ff1493 deepskyblue 00bfff dimgray 696969 dimgrey 696969 "
    "dodgerblue 1e90ff firebrick b22222 floralwhite fffaf0 forestgreen 228b22 fuchsia ff00ff gainsboro dcdcdc "
    "ghostwhite f8f8ff gold ffd700 goldenrod daa520 gray 808080 green 008000 greenyellow adff2f grey 808080 "
    "honeydew f0fff0 hotpink ff69b4 indianred cd5c5c indigo 4b0082 ivory fffff0 khaki f0e68c lavender e6e6fa "
    "lavenderblush fff0f5 lawngreen 7cfc00 lemonchiffon fffacd lightblue add8e6 lightcoral f08080 lightcyan e0ffff "
    "lightgoldenrodyellow fafad2 lightgray d3d3d3 lightgreen 90ee90 lightgrey d3d3d3 lightpink ffb6c1 lightsalmon "
    "ffa07a lightseagreen 20b2aa lightskyblue 87cefa lightslategray 778899 lightslategrey 778899 lightsteelblue "
    "b0c4de lightyellow ffffe0 lime 00ff00 limegreen 32cd32 linen faf0e6 magenta ff00ff maroon 800000 "
    "mediumaquamarine 66cdaa mediumblue 0000cd mediumorchid ba55d3 mediumpurple 9370db mediumseagreen 3cb371 "
    "mediumslateblue 7b68ee mediumspringgreen 00fa9a mediumturquoise 48d1cc mediumvioletred c71585 midnightblue "
    "191970 mintcream f5fffa mistyrose ffe4e1 moccasin ffe4b5 navajowhite ffdead navy 000080 oldlace fdf5e6 olive "
    "808000 olivedrab 6b8e23 orange ffa500 orangered ff4500 orchid da70d6 palegoldenrod eee8aa palegreen 98fb98 "
    "paleturquoise afeeee palevioletred db7093 papayawhip ffefd5 peachpuff ffdab9 peru cd853f pink ffc0cb plum "
    "dda0dd powderblue b0e0e6 purple 800080 rebeccapurple 663399 red ff0000 rosybrown bc8f8f royalblue 4169e1 "
    "saddlebrown 8b4513 salmon fa8072 sandybrown f4a460 seagreen 2e8b57 seashell fff5ee sienna a0522d silver "
    "c0c0c0 skyblue 87ceeb slateblue 6a5acd slategray 708090 slategrey 708090 snow fffafa springgreen 00ff7f "
    "steelblue 4682b4 tan d2b48c teal 008080 thistle d8bfd8 tomato ff6347 turquoise 40e0d0 violet ee82ee wheat "
    "f5deb3 white ffffff whitesmoke f5f5f5 yellow ffff00 yellowgreen 9acd32"
).split()
#: CSS name -> "rrggbb" (lower case names; ``transparent`` is parsed apart).
NAMED_COLORS = dict(zip(_NAMES[::2], _NAMES[1::2]))

_FORMS = (
    "a CSS colour: #rgb, #rgba, #rrggbb, #rrggbbaa, a name (red, transparent, ...), rgb(r, g, b[, a]), "
    "rgb(r g b [/ a]), hsl(h, s%, l%[, a]) or hsl(h s% l% [/ a]), or (r, g, b[, a]) with integers 0..255 "
    "or floats 0..1"
)
_ALPHA = "a in 0..1 or 0%..100%"
_RGB_FORMS = f"rgb(r, g, b[, a]) or rgb(r g b [/ a]) with r, g, b in 0..255 or 0%..100% and {_ALPHA}"
_HSL_FORMS = (
    f"hsl(h, s%, l%[, a]) or hsl(h s% l% [/ a]) with h in degrees (or deg, rad, grad, turn), s and l in "
    f"0%..100% and {_ALPHA}"
)
_FUNC = re.compile(r"(rgba?|hsla?)\((.*)\)", re.IGNORECASE | re.DOTALL)
_NUM = r"[+-]?(?:\d+\.?\d*|\.\d+)(?:e[+-]?\d+)?"
_TOKEN = re.compile(rf"({_NUM})(%|deg|rad|grad|turn)?", re.IGNORECASE)
_HUE_UNIT = {"": 1.0, "deg": 1.0, "rad": 180.0 / math.pi, "grad": 0.9, "turn": 360.0}


def _args(body: str) -> list[str] | None:
    """The arguments of rgb()/hsl(): three (or four) in comma syntax, or three [/ alpha] in space syntax."""
    body = body.strip()
    if "," in body:
        parts = [p.strip() for p in body.split(",")]
        return parts if len(parts) in (3, 4) and "/" not in body else None
    main, slash, alpha = body.partition("/")
    parts = main.split()
    if len(parts) != 3 or (slash and len(alpha.split()) != 1):
        return None
    return parts + ([alpha.strip()] if slash else [])


def _token(s: str, units: tuple[str, ...]) -> tuple[float, str] | None:
    m = _TOKEN.fullmatch(s)
    if not m or (m.group(2) or "").lower() not in units:
        return None
    v = float(m.group(1))
    return (v, (m.group(2) or "").lower()) if math.isfinite(v) else None


def _alpha(s: str) -> float | None:
    t = _token(s, ("", "%"))
    if t is None:
        return None
    a = t[0] / 100.0 if t[1] == "%" else t[0]
    return a if 0.0 <= a <= 1.0 else None


def _function(name: str, body: str) -> tuple | None:
    """rgb()/rgba()/hsl()/hsla() -> (r, g, b, a) in 0..1, None when malformed or out of range."""
    parts = _args(body)
    if parts is None:
        return None
    a = 1.0 if len(parts) == 3 else _alpha(parts[3])
    if a is None:
        return None
    if name.startswith("rgb"):
        out = []
        for p in parts[:3]:
            t = _token(p, ("", "%"))
            if t is None:
                return None
            v = t[0] / 100.0 if t[1] == "%" else t[0] / 255.0
            if not 0.0 <= v <= 1.0:
                return None
            out.append(v)
        return (*out, a)
    h = _token(parts[0], tuple(_HUE_UNIT))
    st, lt = _token(parts[1], ("%", "")), _token(parts[2], ("%", ""))
    if h is None or st is None or lt is None or ("," in body and "" in (st[1], lt[1])):
        return None  # the comma syntax takes s and l as percentages only (CSS)
    s, li = st[0] / 100.0, lt[0] / 100.0
    if not (0.0 <= s <= 1.0 and 0.0 <= li <= 1.0):
        return None
    rgb = colorsys.hls_to_rgb((h[0] * _HUE_UNIT[h[1]] / 360.0) % 1.0, li, s)
    return (*(min(max(round(c, 12), 0.0), 1.0) for c in rgb), a)  # float noise (0.9999999999999998) off


def _string(value: str, field: str) -> tuple:
    s = value.strip()
    m = _HEX.fullmatch(s)
    if m:
        h = m.group(1)
        if len(h) <= 4:
            h = "".join(ch * 2 for ch in h)
        chans = [int(h[i : i + 2], 16) / 255.0 for i in range(0, len(h), 2)]
        return tuple(chans + [1.0] * (4 - len(chans)))
    low = s.lower()
    if low in NAMED_COLORS:
        return _string("#" + NAMED_COLORS[low], field)
    if low == "transparent":
        return (0.0, 0.0, 0.0, 0.0)
    m = _FUNC.fullmatch(s)
    if not m or not s.isascii():
        fail(field, value, _FORMS)
    out = _function(m.group(1).lower(), m.group(2))
    if out is None:
        fail(field, value, _RGB_FORMS if m.group(1).lower().startswith("rgb") else _HSL_FORMS)
    return tuple(float(v) for v in out)


def _sequence(value: Sequence, field: str) -> tuple:
    kinds = []
    for v in value:
        if finite(v) is None:  # not a number, a bool, inf, NaN or an integer beyond float range
            fail(field, value, _FORMS)
        kinds.append(isinstance(v, int) or (hasattr(v, "dtype") and v.dtype.kind in "iu"))
    if len(set(kinds[:3])) != 1:
        fail(field, value, "r, g and b all integers 0..255 or all floats 0..1 (Pillow's tuples are integers)")
    out = []
    for i, (v, integer) in enumerate(zip(value, kinds)):
        name = ("r", "g", "b", "alpha")[i]
        if integer:
            if not 0 <= v <= 255:
                fail(field, value, f"{name} in 0..255 as an integer (or 0..1 as a float)")
            out.append(int(v) / 255.0)
        else:
            if not 0.0 <= v <= 1.0:
                fail(field, value, f"{name} in 0..1 as a float (or 0..255 as an integer, as in Pillow)")
            out.append(float(v))
    return tuple(out + [1.0] * (4 - len(out)))


def parse_color(value: Any, field: str = "color") -> tuple[float, float, float, float]:
    """Parse ``value`` into straight-alpha (r, g, b, a), each in 0..1 (the forms: this module's docstring).

    >>> parse_color("#f80")
    (1.0, 0.5333333333333333, 0.0, 1.0)
    >>> parse_color("red") == parse_color("rgb(255 0 0)") == parse_color((255, 0, 0)) == (1.0, 0.0, 0.0, 1.0)
    True
    >>> parse_color((255, 0, 0, 128)) == parse_color("rgba(255, 0, 0, 0.5019607843137255)")
    True
    >>> [round(c, 3) for c in parse_color("hsl(120deg 100% 25% / 50%)")]
    [0.0, 0.5, 0.0, 0.5]
    """
    if isinstance(value, str):
        return _string(value, field)
    if isinstance(value, (tuple, list)) and len(value) in (3, 4):
        return _sequence(value, field)
    if hasattr(value, "tolist") and getattr(value, "ndim", None) == 1 and len(value) in (3, 4):
        return _sequence(list(value), field)  # a numpy row: its dtype says integers or floats
    fail(field, value, _FORMS)
