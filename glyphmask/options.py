"""Text options: one frozen, hashable object for everything layout_text, text_coverage and render_text take.

``TextOptions(size=24, features={"liga": False}, color="#336")`` checks every
field once, in its constructor, and keeps it normalised: fonts resolved to
Font objects, features as a sorted tuple of (tag, int), colours as (r, g, b, a)
floats in 0..1, numbers as floats, origin as a float pair. Equal options are
equal (and equal-hashing) keys: ``font="DejaVuSans"`` and ``font="dejavu
sans"`` name one Font, ``"#000"`` and ``"#000000ff"`` one colour.

Why fonts are resolved, not kept as given: a name, a path and a Font for one
face then make one key, a bad name fails where the options are made, and
every stage after this gets Font objects. Resolving costs a look-up only where
options are built, and the keyword functions keep built options by their raw
arguments (see :func:`options_for`), so a warm call resolves nothing.
Variations are not a field: instancing a variable font reads and instances
tables (milliseconds), so it stays with font loading (``Font(path,
variations=...)``, the service's variant cache); the Font carries its
variations and the options' key includes them.

The functions keep their keywords (``render_text("Hi", size=24)``) and also
take ``options=TextOptions(...)``; keywords given beside ``options`` override
its fields. Each function accepts the keywords of its groups: layout_text
``layout``; text_coverage ``layout``, ``canvas`` and ``coverage``; render_text
all of them. A full TextOptions may be passed to any of them: each reads its
part (``layout_key`` is the layout's cache key).

Adding a field is one line in the class below plus its check, e.g.::

    anchor: str = _opt("la", LAYOUT, _anchor)     # _anchor(value) -> normalised value, raises ArgumentError

The check receives the value as given and returns it normalised (raising
glyphmask.check's "field: got X, expected Y"); it must also accept its own
output. The field is then a keyword of every function that takes its group,
part of the options' equality and hash (render_text's plans), of
``layout_key`` (the layout cache) for a LAYOUT field and of ``canvas_key``
(text.py's prepared draws) for a CANVAS field, and listed by
``TextOptions.fields(group)``. Then read it where it acts (text.py, layout.py)
and, where it should be settable there, add it to the CLI's flags and the
service's TEXT_FIELDS (their defaults come from here).
"""

from __future__ import annotations

import dataclasses
import inspect
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar

from . import check, config
from .color import parse_color
from .font import BUNDLED, Font
from .glyphstroke import STROKE_STEPS, stroke_units
from .lru import LRUCache
from .samples import check_samples
from .shaping import (
    check_direction,
    check_fallback,
    check_features,
    check_font,
    check_language,
    check_script,
    font_chain,
)

__all__ = [
    "ALIGNS",
    "ANCHOR_X",
    "ANCHOR_Y",
    "CANVAS",
    "COVERAGE",
    "LAYOUT",
    "MAX_SIZE",
    "PAINT",
    "TextOptions",
    "options_for",
    "parse_features",
    "parse_variations",
    "text_options",
]

#: Largest accepted size, pixels per em.
MAX_SIZE = 2048.0
ALIGNS = ("left", "center", "right", "justify")
#: Pillow's text anchors: a horizontal letter, then a vertical one (glyphmask.text.anchor_point).
ANCHOR_X, ANCHOR_Y = "lmr", "atmsbd"

#: Field groups: what each stage reads (layout_text: LAYOUT; text_coverage: + CANVAS, COVERAGE; render_text: all).
LAYOUT, CANVAS, COVERAGE, PAINT = "layout", "canvas", "coverage", "paint"


# -- checks: value as given -> normalised value (idempotent) ---------------------------------------


def _size(v: Any) -> float:
    return check.number(
        v, "size", 0.0, MAX_SIZE, lo_open=True, expected=f"a number of pixels per em, > 0 and <= {MAX_SIZE:g}"
    )


def _origin(v: Any) -> tuple[float, float] | None:
    if v is None:
        return None
    x, y = check.pair(v, "origin", expected="None or (x, y) in px")
    return (
        check.number(x, "origin[0]", expected="a finite number (px)"),
        check.number(y, "origin[1]", expected="a finite number (px)"),
    )


def _max_width(v: Any) -> float | None:
    return None if v is None else check.number(v, "max_width", 0.0, lo_open=True, expected="None or a number of px > 0")


def _max_lines(v: Any) -> int | None:
    return check.integer(v, "max_lines", 1, 1_000_000, none_ok=True)


def _align(v: Any) -> str:
    return check.choice(v, "align", ALIGNS)


def _line_height(v: Any) -> float:
    return check.number(
        v, "line_height", 0.0, 100.0, lo_open=True, expected="a multiple of the font's line spacing, > 0 and <= 100"
    )


def _letter_spacing(v: Any) -> float:
    return check.number(v, "letter_spacing", -10000.0, 10000.0, expected="a number of px, -10000..10000")


def _side(name: str) -> Callable[[Any], int | None]:
    return lambda v: check.integer(v, name, 1, config.MAX_TEXT_SIDE, none_ok=True)


def _padding(v: Any) -> int:
    return check.integer(v, "padding", 0, config.MAX_TEXT_SIDE)


def _gamma(v: Any) -> float:
    return check.number(v, "gamma", 0.1, 10.0, expected="a number in 0.1..10 (1 = linear coverage)")


def _color(name: str, none_ok: bool = False) -> Callable[[Any], _RGBA | None]:
    def parse(v: Any) -> _RGBA | None:
        if v is None and none_ok:
            return None
        if isinstance(v, _RGBA):  # already parsed (the check must accept its own output)
            return v
        return _RGBA(parse_color(v, name))

    return parse


class _RGBA(tuple):
    """A parsed colour: (r, g, b, a) floats in 0..1 (a tuple; marked so a second check passes it through)."""

    __slots__ = ()


def _linear(v: Any) -> bool:
    return check.boolean(v, "linear")


def _stroke_width(v: Any) -> float:
    return stroke_units(v) / STROKE_STEPS  # quantised: widths one glyph-cache entry serves are one key


def _anchor(v: Any) -> str | None:
    if v is None or (isinstance(v, str) and len(v) == 2 and v[0] in ANCHOR_X and v[1] in ANCHOR_Y):
        return v
    check.fail(
        "anchor",
        v,
        "None or two letters as Pillow's anchors: horizontal l (left), m (middle) or r "
        "(right), then vertical a (ascender), t (top), m (middle), s (baseline), b (bottom) or d "
        "(descender), e.g. 'la'",
    )


def _palette(v: Any) -> int:
    return check.integer(v, "palette", 0, 0xFFFE)


def _font_key(f: Font) -> tuple:
    # Fonts by the variation values asked for, not only the location they normalise to: a Layout hands
    # back these fonts, and their .variations must be what the caller gave.
    return (f.key, *f.variations.values()) if f.variations else f.key


def _opt(default: Any, group: str, chk: Callable[[Any], Any], key: Callable[[Any], Any] | None = None) -> Any:
    """A field: its default, group, check (value -> normalised value) and key (value -> hashable part)."""
    return field(default=default, metadata={"group": group, "check": chk, "key": key})


@dataclass(frozen=True, eq=False, kw_only=True)
class TextOptions:
    """Every option of layout_text / text_coverage / render_text, checked and normalised once.

    >>> a = TextOptions(size=20, features={"tnum": True, "liga": False}, color="#000")
    >>> a.features, a.color
    ((('liga', 0), ('tnum', 1)), (0.0, 0.0, 0.0, 1.0))
    >>> a == TextOptions(font="dejavu sans", size=20.0, features={"liga": 0, "tnum": 1}, color="#000000ff")
    True
    >>> a.replace(size=21).size
    21.0
    """

    # layout: shaping and line layout (layout_text's cache key)
    size: float = _opt(16.0, LAYOUT, _size)
    origin: tuple | None = _opt(None, LAYOUT, _origin)
    max_width: float | None = _opt(None, LAYOUT, _max_width)
    max_lines: int | None = _opt(None, LAYOUT, _max_lines)  # more lines: cut, the last ending in an ellipsis
    align: str = _opt("left", LAYOUT, _align)
    line_height: float = _opt(1.0, LAYOUT, _line_height)
    letter_spacing: float = _opt(0.0, LAYOUT, _letter_spacing)
    features: tuple = _opt(None, LAYOUT, check_features)
    direction: str | None = _opt(None, LAYOUT, check_direction)
    language: str | None = _opt(None, LAYOUT, check_language)
    script: str | None = _opt(None, LAYOUT, check_script)
    font: Any = _opt(None, LAYOUT, check_font, _font_key)
    fallback: tuple = _opt(BUNDLED, LAYOUT, check_fallback, lambda fb: tuple(map(_font_key, fb)))
    # canvas: the image's size and the layout's place on it
    width: int | None = _opt(None, CANVAS, _side("width"))
    height: int | None = _opt(None, CANVAS, _side("height"))
    padding: int = _opt(0, CANVAS, _padding)
    samples: int = _opt(16, CANVAS, check_samples)
    stroke_width: float = _opt(0.0, CANVAS, _stroke_width)  # outline text: glyphs grown by this many px
    palette: int = _opt(0, CANVAS, _palette)  # CPAL palette of colour fonts
    anchor: str | None = _opt(None, CANVAS, _anchor)  # the point of the text origin places (None:
    # the first baseline's pen; draw_text: "la")
    # coverage
    gamma: float = _opt(1.0, COVERAGE, _gamma)
    # paint: colours and blending
    color: tuple = _opt("#000000", PAINT, _color("color"))
    background: tuple | None = _opt(None, PAINT, _color("background", none_ok=True))
    linear: bool = _opt(False, PAINT, _linear)
    stroke_color: tuple | None = _opt(None, PAINT, _color("stroke_color", none_ok=True))  # None: color

    if TYPE_CHECKING:  # set per instance by _rekey (not fields; ClassVar keeps them out of the dataclass)
        layout_key: ClassVar[tuple]
        canvas_key: ClassVar[tuple]
        _key: ClassVar[tuple]
        _hash: ClassVar[int]

    def __post_init__(self) -> None:
        d = self.__dict__  # frozen to users; filled here once (faster than object.__setattr__ per field)
        for name, chk in _CHECKS:
            d[name] = chk(d[name])
        self._rekey()

    def _rekey(self) -> None:
        d = self.__dict__
        vals = tuple([k(d[n]) if k else d[n] for n, k in _KEYS])
        d["_key"], d["_hash"] = vals, hash(vals)
        d["layout_key"], d["canvas_key"] = vals[:_N_LAYOUT], tuple([vals[i] for i in _CANVAS_AT])

    def __eq__(self, other: object) -> bool:
        return self is other or (type(other) is type(self) and self._key == other._key)

    def __hash__(self) -> int:
        return self._hash

    @classmethod
    def of(cls, **kwargs: Any) -> TextOptions:
        """TextOptions(**kwargs); kept for symmetry with :meth:`replace`."""
        return cls(**kwargs)

    def replace(self, **changes: Any) -> TextOptions:
        """A copy with ``changes`` checked (the other fields are already normalised)."""
        if not changes:
            return self
        new = object.__new__(type(self))
        new.__dict__.update(self.__dict__)
        for name, value in changes.items():
            f = _BY_NAME.get(name)
            if f is None:
                raise TypeError(f"TextOptions.replace() got an unexpected keyword argument {name!r}")
            new.__dict__[name] = f.metadata["check"](value)
        new._rekey()
        return new

    @property
    def fonts(self) -> tuple:
        """(font, *fallback): the Font objects shaping tries, in order (the primary once)."""
        return font_chain(self.font, self.fallback)

    @staticmethod
    def fields(*groups: str) -> tuple[str, ...]:
        """Names of the fields of ``groups`` (all fields when none is given), in declaration order."""
        return tuple(f.name for f in _FIELDS if not groups or f.metadata["group"] in groups)


_FIELDS = tuple(f for f in dataclasses.fields(TextOptions) if "check" in f.metadata)
_BY_NAME = {f.name: f for f in _FIELDS}
# Layout fields first in the key, so its prefix is the layout's cache key.
_FIELDS = tuple(sorted(_FIELDS, key=lambda f: f.metadata["group"] != LAYOUT))
_KEYS = tuple((f.name, f.metadata["key"]) for f in _FIELDS)
_CHECKS = tuple((f.name, f.metadata["check"]) for f in _FIELDS)
_N_LAYOUT = sum(f.metadata["group"] == LAYOUT for f in _FIELDS)
_CANVAS_AT = tuple(i for i, f in enumerate(_FIELDS) if f.metadata["group"] == CANVAS)


# -- keyword calls -> TextOptions ------------------------------------------------------------------

#: TextOptions by the raw arguments that built them (a warm keyword call builds and checks nothing).
_MEMO = LRUCache(
    "text-options", max_entries=config.TEXT_OPTIONS_CACHE_ENTRIES, sizeof=lambda opts: 96 * len(_FIELDS) + 512
)  # the fields and key tuples; Fonts are shared
_UNSET: Any = object()  # font / size not passed (so options=... keeps its own); Any: any parameter's default
_ALL_FIELDS = frozenset(TextOptions.fields())


def options_for(
    fn: str, allowed: frozenset[str], font: Any, size: Any, options: Any, kw: dict[str, Any]
) -> TextOptions:
    """The TextOptions of a call ``fn(text, font, size, options=options, **kw)``: ``options`` (default:
    all defaults) with ``font``, ``size`` and ``kw`` overriding it; ``kw`` limited to ``allowed`` names.
    Remembered by the raw arguments while they are hashable."""
    key: tuple | None
    try:
        # A Font by identity: Fonts compare by location, but a Layout reports the variations asked for
        # (the memo holds the Font, so its id is not reused while the entry lives).
        key = (fn, id(font) if type(font) is Font else font, size, options, *kw, *kw.values())
        hit = _MEMO.get(key)
    except TypeError:  # an unhashable argument (a features dict, a list origin): build, no memo
        key = hit = None
    if hit is not None:
        return hit
    for name in kw:
        if name not in allowed:
            raise TypeError(f"{fn}() got an unexpected keyword argument {name!r}")
    if options is not None and not isinstance(options, TextOptions):
        check.fail("options", options, "None or a TextOptions")
    changes = dict(kw)
    if font is not _UNSET:
        changes["font"] = font
    if size is not _UNSET:
        changes["size"] = size
    if options is None:
        opts = TextOptions(**changes)
    else:
        opts = options.replace(**changes)
    if key is not None:
        _MEMO.put(key, opts)
    return opts


def text_options(**kw: Any) -> TextOptions:
    """``TextOptions(**kw)``, remembered by the raw keywords while they are hashable (a service building
    the same options for every request checks them once).

    >>> text_options(size=12) is text_options(size=12)
    True
    """
    return options_for("TextOptions", _ALL_FIELDS, kw.pop("font", _UNSET), _UNSET, None, kw)


def keyword_signature(fn: Callable, groups: tuple[str, ...], extra: tuple[inspect.Parameter, ...] = ()) -> None:
    """Give ``fn(text, font=_UNSET, size=_UNSET, *, options=None, **kw)`` the signature it accepts
    (``help()`` and IDEs list every keyword with its default)."""
    P = inspect.Parameter
    params = [
        P("text", P.POSITIONAL_OR_KEYWORD, annotation=str),
        P("font", P.POSITIONAL_OR_KEYWORD, default=None),
        P("size", P.POSITIONAL_OR_KEYWORD, default=16.0, annotation=float),
        P("options", P.KEYWORD_ONLY, default=None),
    ]
    defaults = {f.name: f.default for f in dataclasses.fields(TextOptions)}
    params += [
        P(n, P.KEYWORD_ONLY, default=defaults[n]) for n in TextOptions.fields(*groups) if n not in ("font", "size")
    ]
    fn.__signature__ = inspect.Signature(params + list(extra))  # type: ignore[attr-defined]  # inspect reads it


# -- the string forms of features and variations (the CLI's flags, the service's query fields) ------

_ON, _OFF = ("", "1", "on", "true"), ("0", "off", "false")  # the feature form TAG=0|1|on|off (not yes/no)
_FEATURES_FORM = "TAG, TAG=0|1|on|off or TAG=N, e.g. liga=0,tnum"
_VARIATIONS_FORM = "TAG=NUMBER pairs, e.g. wght=700,wdth=80, or a named instance such as Bold"


def parse_features(value: Any) -> dict:
    """``"liga=0,tnum,salt=2"`` -> {"liga": 0, "tnum": 1, "salt": 2}; a mapping passes through; None, "" -> {}.

    Values: nothing, 1, on, true (on); 0, off, false (off); or an integer. Tags and values are
    checked by TextOptions (check_features).

    >>> parse_features("liga=0, tnum,salt=2")
    {'liga': 0, 'tnum': 1, 'salt': 2}
    >>> parse_features("liga=maybe")
    Traceback (most recent call last):
    ...
    glyphmask.check.ArgumentError: features: got 'liga=maybe', expected TAG, TAG=0|1|on|off or TAG=N, e.g. liga=0,tnum
    """
    if value is None:
        return {}
    if isinstance(value, Mapping):
        return dict(value)
    if not isinstance(value, str):
        check.fail("features", value, f"a string {_FEATURES_FORM}, or a dict")
    out = {}
    for item in filter(None, (t.strip() for t in value.split(","))):
        tag, _, val = item.partition("=")
        v = val.strip().lower()
        if v in _ON or v in _OFF:
            out[tag.strip()] = int(v in _ON)
        elif v.isdigit() and v.isascii():
            out[tag.strip()] = int(v)
        else:
            check.fail("features", item, _FEATURES_FORM)
    return out


def parse_variations(value: Any) -> dict | str | None:
    """``"wght=700,wdth=80"`` -> {"wght": 700.0, "wdth": 80.0}; text without ``=`` is a named instance
    ("Bold"); a mapping of finite numbers passes through; None, "", {} -> None. What Font(variations=) takes.

    >>> parse_variations("wght=700, wdth=80"), parse_variations(" Bold ")
    ({'wght': 700.0, 'wdth': 80.0}, 'Bold')
    """
    if value is None or value == "" or value == {}:
        return None
    if isinstance(value, str):
        if "=" not in value:
            return value.strip()
        out = {}
        for item in filter(None, (t.strip() for t in value.split(","))):
            tag, _, val = item.partition("=")
            try:
                x = float(val)
            except ValueError:
                x = math.nan
            if not math.isfinite(x):
                check.fail("variations", item, _VARIATIONS_FORM)
            out[tag.strip()] = x
        return out
    if not isinstance(value, Mapping):
        check.fail("variations", value, f"a string of {_VARIATIONS_FORM}, or a dict")
    for tag, v in value.items():
        check.number(v, f"variations[{str(tag)[:20]!r}]", expected="a finite number")
    return dict(value)
