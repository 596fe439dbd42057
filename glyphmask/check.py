"""Argument checks: the one vocabulary, and the one message form ``field: got X, expected Y``.

Every check takes the value first and the field's name second, returns the
value normalised (a float, an int, ...) and raises ``error`` (default
:class:`ArgumentError`, a ValueError) naming the field, the value as given
and what is allowed. ``error`` also says how a value is shown: ``repr`` here,
JSON spelling for scene files (glyphmask.scene.validate.SceneError).

>>> number(2, "size", 0, 10)
2.0
>>> number(-1, "size", 0, 10, expected="a number of px per em in 0..10")
Traceback (most recent call last):
...
glyphmask.check.ArgumentError: size: got -1, expected a number of px per em in 0..10
"""

from __future__ import annotations

import math
from typing import Literal, NoReturn, overload

import numpy as np

__all__ = [
    "FALSE_WORDS",
    "TRUE_WORDS",
    "ArgumentError",
    "boolean",
    "choice",
    "fail",
    "finite",
    "integer",
    "is_number",
    "message",
    "number",
    "pair",
    "show",
    "text",
]


#: The one spelling of true and false as text (service query fields, GLYPHMASK_* settings), compared
#: lower-cased and stripped. Feature values keep their documented form, TAG=0|1|on|off.
TRUE_WORDS, FALSE_WORDS = ("1", "true", "yes", "on"), ("0", "false", "no", "off")


def show(value, limit: int = 80) -> str:
    """``repr(value)``, cut to ``limit`` characters."""
    s = repr(value)
    return s if len(s) <= limit else s[: limit - 3] + "..."


class ArgumentError(ValueError):
    """An argument out of its domain; the message is ``field: got X, expected Y``."""

    #: How a value is spelled in messages (a subclass may spell it as its input format does).
    show = staticmethod(show)

    def __init__(self, message: str, field: str | None = None):
        super().__init__(message)
        self.field = field


def message(field: str, value, expected: str, *, got: str | None = None, spell=show) -> str:
    """``field: got <value>, expected <expected>``, the one form; ``got`` replaces the shown value (a type
    name, a length) where the value itself says less; ``spell`` shows the value (default :func:`show`)."""
    return f"{field}: got {spell(value) if got is None else got}, expected {expected}"


def fail(field: str, value, expected: str, error: type = ArgumentError, *, got: str | None = None) -> NoReturn:
    """Raise ``error(message(field, value, expected))``, the value spelled by ``error.show``."""
    raise error(message(field, value, expected, got=got, spell=getattr(error, "show", show)))


def is_number(v) -> bool:
    """A real number that is not a bool (numpy scalars included)."""
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, (bool, np.bool_))


def finite(v) -> float | None:
    """float(v) when v is a finite number (not a bool), else None (integers beyond float range included)."""
    if not is_number(v):
        return None
    try:
        f = float(v)
    except OverflowError:
        return None
    return f if math.isfinite(f) else None


def number(
    value,
    field: str,
    lo: float = -math.inf,
    hi: float = math.inf,
    *,
    lo_open: bool = False,
    expected: str | None = None,
    error: type = ArgumentError,
) -> float:
    """A finite number in lo..hi (above lo with ``lo_open``) as a float."""
    f = finite(value)
    if f is None or not lo <= f <= hi or (lo_open and f == lo):
        fail(field, value, expected or f"a finite number in {lo:g}..{hi:g}", error)
    return f


@overload
def integer(
    value,
    field: str,
    lo: int,
    hi: int,
    *,
    none_ok: Literal[False] = False,
    expected: str | None = None,
    error: type = ArgumentError,
) -> int: ...
@overload
def integer(
    value,
    field: str,
    lo: int,
    hi: int,
    *,
    none_ok: bool,
    expected: str | None = None,
    error: type = ArgumentError,
) -> int | None: ...
def integer(
    value,
    field: str,
    lo: int,
    hi: int,
    *,
    none_ok: bool = False,
    expected: str | None = None,
    error: type = ArgumentError,
) -> int | None:
    """An integer in lo..hi (not a bool) as an int; None passes with ``none_ok``."""
    if value is None and none_ok:
        return None
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) or not lo <= value <= hi:
        fail(field, value, expected or f"{'None or ' if none_ok else ''}an integer in {lo}..{hi}", error)
    return int(value)


def choice(value, field: str, allowed, *, expected: str | None = None, error: type = ArgumentError):
    """One of ``allowed`` (bools never match numbers)."""
    try:
        ok = value in allowed and not isinstance(value, bool)
    except TypeError:  # an unhashable value against a set
        ok = False
    if not ok:
        fail(field, value, expected or f"one of {', '.join(map(repr, allowed))}", error)
    return value


def boolean(value, field: str, *, expected: str = "True or False", error: type = ArgumentError) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        fail(field, value, expected, error)
    return bool(value)


def text(
    value, field: str, *, max_len: int | None = None, expected: str | None = None, error: type = ArgumentError
) -> str:
    """A str (of at most ``max_len`` characters)."""
    if not isinstance(value, str) or (max_len is not None and len(value) > max_len):
        fail(
            field, value, expected or ("str" if max_len is None else f"a string of at most {max_len} characters"), error
        )
    return value


def pair(value, field: str, *, expected: str = "(x, y)", error: type = ArgumentError) -> tuple:
    """Two values: a tuple or list of two, or an array of shape (2,); not a str, bytes, set or iterator (whose
    items are characters, codes or in no fixed order). Unchecked inside: the caller checks each item."""
    if isinstance(value, np.ndarray):
        if value.shape != (2,):
            fail(field, value, expected, error, got=f"an array of shape {value.shape}")
    elif not isinstance(value, (tuple, list)) or len(value) != 2:
        fail(field, value, expected, error)
    a, b = value
    return a, b
