"""Scene validation vocabulary: every check raises SceneError naming the field, the value and what is allowed.

Messages read ``items[3].points[1]: expected two finite numbers, got [1.0, NaN]``.
"""

from __future__ import annotations

import json
import math

import numpy as np

from .. import config
from ..color import parse_color

__all__ = ["SceneError", "EDGE_MASKS", "COMPOSITING", "LIMIT", "show", "fail", "is_number", "point", "points",
           "number", "integer", "choice", "boolean", "color", "colors", "check_keys", "indices"]

EDGE_MASKS = ("table", "exact")
COMPOSITING = ("source-over", "samples")
LIMIT = config.SCENE_MAX_COORDINATE


class SceneError(ValueError):
    """Invalid scene input; the message names the field, the value and what is allowed."""


def show(value, limit: int = 80) -> str:
    """A value as JSON would spell it (NaN, Infinity), cut to ``limit`` characters."""
    try:
        text = json.dumps(value, allow_nan=True, default=repr)
    except (TypeError, ValueError):
        text = repr(value)
    return text if len(text) <= limit else text[:limit - 3] + "..."


def fail(where: str, message: str):
    raise SceneError(f"{where}: {message}")


def is_number(v) -> bool:
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, (bool, np.bool_))


def point(v, where: str) -> tuple[float, float]:
    if (isinstance(v, (list, tuple, np.ndarray)) and len(v) == 2 and all(is_number(c) for c in v)
            and all(math.isfinite(float(c)) for c in v)):
        x, y = float(v[0]), float(v[1])
        if abs(x) <= LIMIT and abs(y) <= LIMIT:
            return x, y
        fail(where, f"expected two finite numbers within +-{LIMIT:g}, got {show(v)}")
    fail(where, f"expected two finite numbers, got {show(v)}")


def points(v, where: str, min_len: int = 0, exact_len: int | None = None) -> np.ndarray:
    """An (N, 2) float64 array; errors name the first bad point. Large inputs take a numpy fast path."""
    if not isinstance(v, (list, tuple, np.ndarray)):
        fail(where, f"expected a list of [x, y] points, got {show(v)}")
    n = len(v)
    if exact_len is not None and n != exact_len:
        fail(where, f"expected {exact_len} points, got {n}")
    if n < min_len:
        fail(where, f"expected at least {min_len} points, got {n}")
    if n > 64:
        try:
            a = np.asarray(v, dtype=np.float64)
        except (TypeError, ValueError):
            a = None
        if a is not None and a.shape == (n, 2) and np.all(np.abs(a) <= LIMIT):  # NaN fails <=
            return a
    out = np.empty((n, 2), np.float64)
    for k, p in enumerate(v):
        out[k] = point(p, f"{where}[{k}]")
    return out


def number(v, where: str, lo: float, hi: float) -> float:
    if not is_number(v) or not math.isfinite(float(v)) or not lo <= float(v) <= hi:
        fail(where, f"expected a finite number in {lo:g}..{hi:g}, got {show(v)}")
    return float(v)


def integer(v, where: str, lo: int, hi: int) -> int:
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer)) or not lo <= v <= hi:
        fail(where, f"expected an integer in {lo}..{hi}, got {show(v)}")
    return int(v)


def choice(v, where: str, allowed) -> str:
    if v not in allowed:
        fail(where, f"expected one of {', '.join(map(repr, allowed))}, got {show(v)}")
    return v


def boolean(v, where: str) -> bool:
    if not isinstance(v, bool):
        fail(where, f"expected true or false, got {show(v)}")
    return v


def color(v, where: str) -> tuple[float, float, float, float]:
    try:
        return parse_color(v, where)
    except ValueError as e:
        raise SceneError(str(e)) from None


def colors(v, where: str, count: int) -> np.ndarray:
    """(count, 4) straight RGBA in 0..1; '#rrggbb' / '#rrggbbaa' lists of one length take a fast path."""
    if not isinstance(v, (list, tuple)):
        fail(where, f"expected a list of {count} colours (one per triangle), got {show(v)}")
    if len(v) != count:
        fail(where, f"expected {count} colours (one per triangle), got {len(v)}")
    if count > 64 and all(isinstance(c, str) for c in v):
        lens = {len(c) for c in v}
        if len(lens) == 1 and lens <= {7, 9}:
            width = lens.pop()
            try:
                raw = "".join(v).encode("ascii")
                chars = np.frombuffer(raw, np.uint8).reshape(count, width)
                if np.all(chars[:, 0] == ord("#")):
                    hexes = bytes(chars[:, 1:]).decode("ascii")
                    vals = np.frombuffer(bytes.fromhex(hexes), np.uint8).reshape(count, -1)
                    out = np.ones((count, 4), np.float64)
                    out[:, :vals.shape[1]] = vals / 255.0
                    return out
            except ValueError:
                pass  # a bad digit somewhere: the slow path names it
    return np.array([color(c, f"{where}[{k}]") for k, c in enumerate(v)], np.float64).reshape(count, 4)


def check_keys(d: dict, where: str, allowed) -> None:
    for key in d:
        if key not in allowed and not (isinstance(key, str) and key.startswith("_")):
            fail(where, f"unknown field {key!r}, expected one of {', '.join(map(repr, allowed))}")



def indices(v, where: str, nverts: int) -> np.ndarray:
    if not isinstance(v, (list, tuple, np.ndarray)):
        fail(where, f"expected a list of [i, j, k] vertex indices, got {show(v)}")
    a = None
    if len(v) > 64:
        try:
            a = np.asarray(v)
        except (TypeError, ValueError):
            a = None
    if a is None or a.shape != (len(v), 3) or a.dtype.kind not in "iu" or (a.size and (a.min() < 0 or a.max() >= nverts)):
        for k, t in enumerate(v):
            if (not isinstance(t, (list, tuple, np.ndarray)) or len(t) != 3
                    or not all(isinstance(i, (int, np.integer)) and not isinstance(i, (bool, np.bool_))
                               and 0 <= i < nverts for i in t)):
                fail(f"{where}[{k}]", f"expected three vertex indices in 0..{nverts - 1}, got {show(t)}")
        a = np.asarray(v, np.int64).reshape(-1, 3)
    return a.astype(np.int64)
