"""Colours: CSS hex strings and (r, g, b[, a]) tuples -> straight-alpha floats in 0..1."""

from __future__ import annotations

import math
import re

__all__ = ["parse_color"]

_HEX = re.compile(r"#([0-9a-fA-F]{3,4}|[0-9a-fA-F]{6}|[0-9a-fA-F]{8})")


def parse_color(value, field: str = "color") -> tuple[float, float, float, float]:
    """Parse ``value`` into straight-alpha (r, g, b, a), each in 0..1.

    Accepts #rgb, #rgba, #rrggbb, #rrggbbaa, or a tuple (r, g, b[, a]) of
    0..255 integers, where alpha may also be a float in 0..1.

    >>> parse_color("#f80")
    (1.0, 0.5333333333333333, 0.0, 1.0)
    >>> parse_color((0, 0, 255, 0.5))
    (0.0, 0.0, 1.0, 0.5)
    """
    allowed = "expected #rgb, #rgba, #rrggbb, #rrggbbaa or (r, g, b[, a]) with 0..255 channels"
    if isinstance(value, str):
        m = _HEX.fullmatch(value.strip())
        if not m:
            raise ValueError(f"{field}: got {value!r}, {allowed}")
        h = m.group(1)
        if len(h) <= 4:
            h = "".join(ch * 2 for ch in h)
        chans = [int(h[i:i + 2], 16) / 255.0 for i in range(0, len(h), 2)]
        return tuple(chans + [1.0] * (4 - len(chans)))  # type: ignore[return-value]
    if isinstance(value, (tuple, list)) and len(value) in (3, 4):
        out = []
        for i, v in enumerate(value):
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f"{field}: got {value!r}, {allowed}")
            if i < 3 or isinstance(v, int):
                if not 0 <= v <= 255 or (i < 3 and v != int(v)):
                    raise ValueError(f"{field}: got {value!r}, {allowed}")
                out.append(v / 255.0)
            else:  # float alpha in 0..1
                if not 0.0 <= v <= 1.0:
                    raise ValueError(f"{field}: got {value!r}, alpha as a float must be in 0..1")
                out.append(float(v))
        return tuple(out + [1.0] * (4 - len(out)))  # type: ignore[return-value]
    raise ValueError(f"{field}: got {value!r}, {allowed}")
