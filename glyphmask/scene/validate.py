"""Scene validation: glyphmask.check's vocabulary raising SceneError, values spelled as JSON spells them.

Messages read ``items[3].points[1]: got [1.0, NaN], expected two finite numbers``.
"""

from __future__ import annotations

import json
import operator
from functools import partial
from itertools import chain, repeat
from typing import NoReturn, cast

import numpy as np

from .. import check as _check
from .. import config
from ..check import finite, is_number
from ..color import parse_color
from ..tiler.tiles import COMPOSITING, EDGE_MASKS

__all__ = [
    "COMPOSITING",
    "EDGE_MASKS",
    "LIMIT",
    "SceneError",
    "bad",
    "boolean",
    "check_keys",
    "check_render_options",
    "choice",
    "color",
    "colors",
    "colors_fast",
    "fail",
    "finite",
    "indices",
    "integer",
    "is_number",
    "keys_fast",
    "number",
    "numbers_fast",
    "point",
    "points",
    "show",
    "text",
]

LIMIT = config.SCENE_MAX_COORDINATE


def show(value, limit: int = 80) -> str:
    """A value as JSON would spell it (NaN, Infinity), cut to ``limit`` characters."""
    try:
        text = json.dumps(value, allow_nan=True, default=repr)
    except (TypeError, ValueError):
        text = repr(value)
    except RecursionError:
        text = f"a {type(value).__name__} nested too deeply"
    return text if len(text) <= limit else text[: limit - 3] + "..."


class SceneError(_check.ArgumentError):
    """Invalid scene input; the message names the field, the value and what is allowed."""

    show = staticmethod(show)


def fail(where: str, message: str):
    """Raise SceneError("where: message") for what is not a value against a domain (a missing field)."""
    raise SceneError(f"{where}: {message}")


def bad(where: str, value, expected: str, *, got: str | None = None) -> NoReturn:
    """Raise SceneError("where: got <value as JSON>, expected <expected>")."""
    _check.fail(where, value, expected, SceneError, got=got)


# The vocabulary, raising SceneError (value first, then the field's name).
number = partial(_check.number, error=SceneError)
integer = partial(_check.integer, error=SceneError)
choice = partial(_check.choice, error=SceneError)
boolean = partial(_check.boolean, expected="true or false", error=SceneError)
text = partial(_check.text, error=SceneError)


def point(v, where: str) -> tuple[float, float]:
    if isinstance(v, (list, tuple, np.ndarray)) and len(v) == 2 and None not in (xy := (finite(v[0]), finite(v[1]))):
        x, y = cast("tuple[float, float]", xy)  # neither is None (the condition above)
        if abs(x) <= LIMIT and abs(y) <= LIMIT:
            return x, y
        bad(where, v, f"two finite numbers within +-{LIMIT:g}")
    bad(where, v, "two finite numbers")


def points(v, where: str, min_len: int = 0, exact_len: int | None = None) -> np.ndarray:
    """An (N, 2) float64 array; errors name the first bad point. Large inputs take a numpy fast path."""
    if not isinstance(v, (list, tuple, np.ndarray)):
        bad(where, v, "a list of [x, y] points")
    n = len(v)
    if exact_len is not None and n != exact_len:
        bad(where, v, f"{exact_len} points", got=f"{n} points")
    if n < min_len:
        bad(where, v, f"at least {min_len} points", got=f"{n} points")
    if n > 64:
        a = numbers_fast(v, (n, 2))
        if a is not None:
            return a
    out = np.empty((n, 2), np.float64)
    for k, p in enumerate(v):
        out[k] = point(p, f"{where}[{k}]")
    return out


def color(v, where: str) -> tuple[float, float, float, float]:
    try:
        return parse_color(v, where)
    except ValueError as e:
        raise SceneError(str(e)) from None
    except OverflowError:  # an integer channel beyond float range
        bad(where, v, "a CSS colour or (r, g, b[, a]) with integers 0..255 or floats 0..1")


def colors(v, where: str, count: int) -> np.ndarray:
    """(count, 4) straight RGBA in 0..1 from a list of colours or an array (see colors_fast)."""
    if not isinstance(v, (list, tuple, np.ndarray)):
        bad(where, v, f"a list of {count} colours (one per triangle)")
    if len(v) != count:
        bad(where, v, f"{count} (one per triangle)", got=f"{len(v)} colours")
    out = colors_fast(v, count)
    if out is not None:
        return out
    if isinstance(v, np.ndarray):
        v = v.tolist()
    return np.array([color(c, f"{where}[{k}]") for k, c in enumerate(v)], np.float64).reshape(count, 4)


_NUMBER_TYPES = frozenset(
    {
        int,
        float,
        np.float64,
        np.float32,
        np.int64,
        np.int32,
        np.int16,
        np.int8,
        np.uint8,
        np.uint16,
        np.uint32,
        np.uint64,
    }
)


def _flat(v, shape: tuple):
    """The numbers of nested sequences v of ``shape`` as one flat list, or None when v is not of that shape."""
    flat = v
    for k in range(1, len(shape)):
        if set(map(len, flat)) != {shape[k]}:
            return None
        flat = list(chain.from_iterable(flat))
    return flat


def numbers_fast(v, shape: tuple) -> np.ndarray | None:
    """v (nested lists or an array) as a float64 array of ``shape`` when every entry is a finite number (no
    bools, no strings) within +-LIMIT; None otherwise, and the caller's per-item checks name the problem."""
    if isinstance(v, np.ndarray):
        if v.dtype.kind not in "iuf" or v.shape != shape:
            return None
        a = v.astype(np.float64)
    else:
        try:
            if len(v) != shape[0]:
                return None
            flat = _flat(v, shape)
            if flat is None or not set(map(type, flat)) <= _NUMBER_TYPES:
                return None
            a = np.array(flat, np.float64).reshape(shape)
        except (TypeError, ValueError, OverflowError, RecursionError):
            return None
    return a if np.all(np.abs(a) <= LIMIT) else None  # NaN fails <=


def colors_fast(v, count: int) -> np.ndarray | None:
    """(count, 4) straight RGBA from ``count`` colours in one form, or None (per-colour checks then name the bad one).

    Forms: '#rrggbb' or '#rrggbbaa' strings of one length; [r, g, b(, a)] lists with the meaning parse_color
    gives them (integers 0..255, floats 0..1; r, g, b of one kind); an integer array (count, 3|4) of 0..255
    values, a float array of 0..1 values.
    """
    try:
        if isinstance(v, np.ndarray):
            if v.dtype.kind not in "iuf" or v.ndim != 2 or v.shape[0] != count or v.shape[1] not in (3, 4):
                return None
            a = v.astype(np.float64)
            integer: np.ndarray = np.full(a.shape, v.dtype.kind in "iu")
        elif count and all(isinstance(c, str) for c in v):
            lens = {len(c) for c in v}
            if len(lens) != 1 or not lens <= {7, 9}:
                return None
            width = lens.pop()
            chars = np.frombuffer("".join(v).encode("ascii"), np.uint8).reshape(count, width)
            if not np.all(chars[:, 0] == ord("#")):
                return None
            vals = np.frombuffer(bytes.fromhex(bytes(chars[:, 1:]).decode("ascii")), np.uint8).reshape(count, -1)
            out = np.ones((count, 4), np.float64)
            out[:, : vals.shape[1]] = vals / 255.0
            return out
        else:
            lens = set(map(len, v))
            if len(v) != count or len(lens) != 1 or not lens <= {3, 4}:
                return None
            flat = list(chain.from_iterable(v))
            types = list(map(type, flat))
            if not set(types) <= {int, float}:
                return None
            width = lens.pop()
            a = np.array(flat, np.float64).reshape(count, width)
            integer = np.fromiter(map(operator.is_, types, repeat(int)), bool, len(types)).reshape(count, width)
    except (TypeError, ValueError, OverflowError, UnicodeEncodeError, RecursionError):
        return None
    if not np.all(integer[:, :3] == integer[:, :1]):  # r, g, b of one kind (color.parse_color)
        return None
    top = np.where(integer, 255.0, 1.0)
    if not (np.all((a >= 0) & (a <= top)) and np.all(~integer | (a == np.floor(a)))):
        return None
    out = np.ones((count, 4), np.float64)
    out[:, : a.shape[1]] = a / top
    return out


def keys_fast(dicts, allowed: frozenset) -> bool:
    """True when every dict's keys are in ``allowed`` (keys starting with "_" take the per-item path)."""
    return allowed.issuperset(chain.from_iterable(dicts))  # one C loop over all the keys


def check_keys(d: dict, where: str, allowed) -> None:
    for key in d:
        if key not in allowed and not (isinstance(key, str) and key.startswith("_")):
            if "type" in allowed:  # an item: the model loads its "transform"
                allowed = (*allowed, "transform")
            bad(where, key, f"one of the fields {', '.join(map(repr, allowed))}", got=f"unknown field {key!r}")


def indices(v, where: str, nverts: int) -> np.ndarray:
    if not isinstance(v, (list, tuple, np.ndarray)):
        bad(where, v, "a list of [i, j, k] vertex indices")
    a = None
    if len(v) > 64:
        try:
            a = np.asarray(v)
        except (TypeError, ValueError):
            a = None
    if (
        a is None
        or a.shape != (len(v), 3)
        or a.dtype.kind not in "iu"
        or (a.size and (a.min() < 0 or a.max() >= nverts))
    ):
        for k, t in enumerate(v):
            if (
                not isinstance(t, (list, tuple, np.ndarray))
                or len(t) != 3
                or not all(
                    isinstance(i, (int, np.integer)) and not isinstance(i, (bool, np.bool_)) and 0 <= i < nverts
                    for i in t
                )
            ):
                bad(f"{where}[{k}]", t, f"three vertex indices in 0..{nverts - 1}")
        a = np.asarray(v, np.int64).reshape(-1, 3)
    return a.astype(np.int64)


def check_render_options(edge_masks, samples=None, compositing=None) -> None:
    """The tiler's render options (None: not given), each checked against what glyphmask.tiler supports."""
    if edge_masks is not None:
        choice(edge_masks, "edge_masks", EDGE_MASKS)
    if samples is not None and samples not in config.SAMPLE_COUNTS:
        bad("samples", samples, f"one of {', '.join(map(str, config.SAMPLE_COUNTS))}")
    if compositing is not None:
        choice(compositing, "compositing", COMPOSITING)
