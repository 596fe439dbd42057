"""Service settings: one frozen dataclass, read from GLYPHMASK_* environment variables.

Every field can be set from the environment as ``GLYPHMASK_<FIELD NAME IN CAPITALS>``:

====================================  ===========================  ====================================
variable                              default                      meaning
====================================  ===========================  ====================================
GLYPHMASK_FONTS                       the bundled fonts            folder of the fonts served (by name)
GLYPHMASK_DEFAULT_FONT                DejaVuSans                   font used when a request names none
GLYPHMASK_FALLBACK                    1                            1: other served fonts fill missing glyphs
GLYPHMASK_EMOJI_FONT                  NotoColorEmoji               served font tried first among the fallbacks
                                                                   (colour emoji); empty: folder order only
GLYPHMASK_CACHE_MEMORY_BYTES          268435456 (256 MiB)          all caches together (results 1/4, glyphs 1/4,
                                                                   font variants 1/8, library caches the rest)
GLYPHMASK_RESULT_CACHE_BYTES          0 (= 1/4 of the budget)      encoded images kept (within the budget)
GLYPHMASK_MAX_TEXT_CHARS              10000                        longest text
GLYPHMASK_MIN_SIZE / _MAX_SIZE        1 / 1024                     font size range, px per em
GLYPHMASK_MAX_SIDE                    4096                         widest / tallest output, px
GLYPHMASK_MAX_PIXELS                  16777216 (16 Mpx)            largest output area
GLYPHMASK_MAX_SCENE_ITEMS             100000                       most items in one scene
GLYPHMASK_MAX_BODY_BYTES              8388608 (8 MiB)              largest request body
GLYPHMASK_MAX_WORK                    2147483648                   most sample-pixels one request may cost (422)
GLYPHMASK_RENDER_TIMEOUT              10                           seconds a request may wait and render (503)
GLYPHMASK_RENDER_THREADS              0 (= CPU cores)              renders running at once
GLYPHMASK_INLINE_WORK                 0                            renders estimated below this many sample-
                                                                   pixels run on the event loop (no thread hop;
                                                                   measured slower for 16 px lines: README)
GLYPHMASK_OFFLOAD_BYTES               65536                        bodies larger than this are parsed, hashed
                                                                   and validated in a render thread
GLYPHMASK_BODY_TIMEOUT                30                           seconds a client may take to send a body (408)
====================================  ===========================  ====================================

>>> Settings.from_env({"GLYPHMASK_MAX_SIDE": "512", "GLYPHMASK_FALLBACK": "0"}).max_side
512
"""

from __future__ import annotations

import dataclasses
import os
from dataclasses import dataclass, field

from glyphmask import check, config

__all__ = ["ENV_PREFIX", "Settings"]

ENV_PREFIX = "GLYPHMASK_"


def _default_fonts() -> str:
    # The library's folder (which itself honours GLYPHMASK_FONTS), so the service and the CLI agree.
    from glyphmask import font_dir

    return str(font_dir())


@dataclass(frozen=True)
class Settings:
    """What the service serves and how much it accepts; see the module docstring for the variables."""

    fonts: str = field(default_factory=_default_fonts)
    default_font: str = "DejaVuSans"
    fallback: bool = True
    emoji_font: str = "NotoColorEmoji"
    cache_memory_bytes: int = config.CACHE_MEMORY_BYTES
    result_cache_bytes: int = 0
    max_text_chars: int = 10_000
    min_size: float = 1.0
    max_size: float = 1024.0
    max_side: int = 4096
    max_pixels: int = 16 * 1024 * 1024
    max_scene_items: int = 100_000
    max_body_bytes: int = 8 * 1024 * 1024
    max_work: int = 2**31
    render_timeout: float = 10.0
    render_threads: int = 0
    inline_work: int = 0
    offload_bytes: int = 64 * 1024
    body_timeout: float = 30.0

    @classmethod
    def from_env(cls, environ=None, **overrides) -> Settings:
        """Settings from ``GLYPHMASK_*`` variables (``environ`` defaults to os.environ); keywords win."""
        env = os.environ if environ is None else environ
        values = {}
        for f in dataclasses.fields(cls):
            raw = env.get(ENV_PREFIX + f.name.upper())
            if raw is None or raw == "":
                continue
            values[f.name] = _parse(f.name, str(f.type), raw)  # a string already (postponed annotations)
        values.update(overrides)
        return cls(**values)

    def replace(self, **changes) -> Settings:
        return dataclasses.replace(self, **changes)

    @property
    def threads(self) -> int:
        # One per core: renders are CPU-bound (numba releases the GIL), more threads only queue inside.
        return self.render_threads or (os.cpu_count() or 1)


def _parse(name: str, kind: str, raw: str):
    try:
        if kind == "bool":
            v = raw.strip().lower()
            if v not in check.TRUE_WORDS + check.FALSE_WORDS:
                raise ValueError(raw)
            return v in check.TRUE_WORDS
        if kind == "int":
            return int(raw)
        if kind == "float":
            return float(raw)
        return raw
    except ValueError:
        expected = {"bool": "a boolean (1, 0, true, false, yes, no, on, off)", "int": "an int"}.get(kind, "a number")
        raise check.ArgumentError(check.message(ENV_PREFIX + name.upper(), raw, expected)) from None
