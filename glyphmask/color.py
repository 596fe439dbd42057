"""Colours: CSS hex strings and (r, g, b[, a]) tuples -> straight-alpha floats in 0..1."""

from __future__ import annotations

import math
import re

from .check import fail

__all__ = ["parse_color"]

_HEX = re.compile(r"#([0-9a-fA-F]{3,4}|[0-9a-fA-F]{6}|[0-9a-fA-F]{8})")


def parse_color(value, field: str = "color") -> tuple[float, float, float, float]:
    """Parse ``value`` into straight-alpha (r, g, b, a), each in 0..1.

    One rule for alpha, whatever the form: in a hex string it is two (or
    one) hex digits like the other channels (``#ff000080``); in a tuple or
    list ``(r, g, b[, a])`` the channels are integers 0..255 and alpha is a
    number in 0..1, so ``1`` and ``1.0`` are both opaque (a JSON client cannot
    tell them apart). Alpha 0..255 is written only in hex.

    >>> parse_color("#f80")
    (1.0, 0.5333333333333333, 0.0, 1.0)
    >>> parse_color((0, 0, 255, 0.5)) == parse_color("#0000ff80")[:3] + (0.5,)
    True
    >>> parse_color([255, 0, 0, 1])
    (1.0, 0.0, 0.0, 1.0)
    """
    allowed = "#rgb, #rgba, #rrggbb, #rrggbbaa or (r, g, b[, a]) with 0..255 channels and alpha in 0..1"
    if isinstance(value, str):
        m = _HEX.fullmatch(value.strip())
        if not m:
            fail(field, value, allowed)
        h = m.group(1)
        if len(h) <= 4:
            h = "".join(ch * 2 for ch in h)
        chans = [int(h[i : i + 2], 16) / 255.0 for i in range(0, len(h), 2)]
        return tuple(chans + [1.0] * (4 - len(chans)))  # type: ignore[return-value]
    if isinstance(value, (tuple, list)) and len(value) in (3, 4):
        out = []
        for i, v in enumerate(value):
            if (
                isinstance(v, bool)
                or not isinstance(v, (int, float))
                or (isinstance(v, float) and not math.isfinite(v))
            ):
                fail(field, value, allowed)
            if i < 3:
                if not 0 <= v <= 255 or v != int(v):
                    fail(field, value, allowed)
                out.append(v / 255.0)
            else:
                if not 0 <= v <= 1:
                    fail(field, value, "alpha as a number in 0..1 (0..255 only in hex: #rrggbbaa)")
                out.append(float(v))
        return tuple(out + [1.0] * (4 - len(out)))  # type: ignore[return-value]
    fail(field, value, allowed)
