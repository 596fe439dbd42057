"""The font folder: the bundled fonts, the default and emoji fonts, the default fallback, resolve_font."""

from __future__ import annotations

import errno
import os
from functools import lru_cache
from pathlib import Path as FsPath
from typing import NamedTuple

from .face import Font
from .names import FontIndex, norm_name
from .sfnt import FontError

__all__ = [
    "BUNDLED",
    "DEFAULT_FONT_FILE",
    "EMOJI_FONT",
    "FONT_SUFFIXES",
    "FontInfo",
    "bundled_fallback",
    "default_font",
    "emoji_font",
    "font_dir",
    "list_fonts",
    "resolve_font",
]

#: File suffixes considered fonts by :func:`list_fonts` and :func:`resolve_font`.
FONT_SUFFIXES = (".ttf", ".otf", ".ttc", ".otc", ".woff", ".woff2")
#: The bundled default font (file name in :func:`font_dir`).
DEFAULT_FONT_FILE = "DejaVuSans.ttf"


class FontInfo(NamedTuple):
    """A bundled font as :func:`list_fonts` reports it."""

    name: str  # file stem, as accepted by resolve_font
    family: str
    style: str
    path: str
    num_glyphs: int
    axes: tuple  # tuple of Axis; empty for static fonts


# -- bundled fonts -------------------------------------------------------------


def font_dir() -> FsPath:
    """Folder of the bundled fonts.

    ``GLYPHMASK_FONTS`` (environment) wins; else ``glyphmask/fonts`` inside the
    package (the same folder in a checkout, an editable install and a wheel).

    >>> (font_dir() / "DejaVuSans.ttf").is_file()
    True
    """
    return _font_dir_for(os.environ.get("GLYPHMASK_FONTS") or "")


@lru_cache(maxsize=8)
def _font_dir_for(env: str) -> FsPath:
    # Cached: default_font() is on every layout call's path, and stat calls are slow.
    if env:
        return FsPath(env)
    return FsPath(__file__).resolve().parent.parent / "fonts"  # glyphmask/fonts


@lru_cache(maxsize=1)
def _default_font_cached(directory: str) -> Font:
    return Font(os.path.join(directory, DEFAULT_FONT_FILE))


def default_font() -> Font:
    """The bundled DejaVu Sans (loaded once per font directory).

    >>> default_font() is default_font()
    True
    """
    return _default_font_cached(str(font_dir()))


#: The bundled colour emoji font (Noto Color Emoji, COLR v1): the documented emoji fallback.
EMOJI_FONT = "NotoColorEmoji.woff2"


def emoji_font() -> Font:
    """The bundled Noto Color Emoji (COLR v1), for ``fallback=[emoji_font()]``; loaded once per font directory.

    >>> emoji_font().family, emoji_font() is emoji_font()
    ('Noto Color Emoji', True)
    """
    p = font_dir() / EMOJI_FONT
    return _open_cached(str(p), p.stat().st_mtime)  # the object resolve_font and bundled_fallback hand out


class _Bundled:
    """The default ``fallback``: the bundled fonts (see bundled_fallback)."""

    def __repr__(self) -> str:
        return "BUNDLED"


#: ``fallback=BUNDLED`` (the default of every text call): the bundled fonts, as the service falls back.
BUNDLED = _Bundled()


def bundled_fallback() -> tuple:
    """The default fallback chain: the bundled colour emoji font first (as the service orders its own:
    emoji presentation goes to it, UTS #51), then the other bundled fonts by file name. Fonts that fail
    to open are left out; loaded once per font directory (the emoji font's file is decompressed then).

    >>> [f.family for f in bundled_fallback()][:3]
    ['Noto Color Emoji', 'Cantarell', 'DejaVu Sans']
    """
    return _bundled_chain(str(font_dir()))


@lru_cache(maxsize=4)
def _bundled_chain(directory: str) -> tuple:
    files = sorted(_font_files(FsPath(directory)), key=lambda p: (p.name != EMOJI_FONT, p.name))
    out = []
    for p in files:
        try:
            out.append(_open_cached(str(p), p.stat().st_mtime))
        except (FontError, ValueError, OSError):
            continue
    return tuple(out)


def _font_files(directory: FsPath) -> list[FsPath]:
    if not directory.is_dir():
        return []
    return sorted(p for p in directory.iterdir() if p.suffix.lower() in FONT_SUFFIXES and p.is_file())


@lru_cache(maxsize=64)
def _info(path: str, mtime: float) -> FontInfo:
    f = Font(path)
    return FontInfo(FsPath(path).stem, f.family, f._default_style, path, f.num_glyphs, f.axes)


def list_fonts() -> list[FontInfo]:
    """The fonts in :func:`font_dir`, sorted by file name (unreadable files are skipped).

    >>> sorted(i.name for i in list_fonts())[0]
    'Cantarell-Regular'
    """
    out = []
    for p in _font_files(font_dir()):
        try:
            out.append(_info(str(p), p.stat().st_mtime))
        except (FontError, ValueError, OSError):
            continue
    return out


@lru_cache(maxsize=4)
def _bundled_index(infos: tuple) -> FontIndex:
    return FontIndex(infos)


@lru_cache(maxsize=64)
def _open_cached(path: str, mtime: float) -> Font:
    return Font(path)


def resolve_font(name_or_path) -> Font:
    """A Font from a Font, a path, a bundled file stem or a bundled family name.

    Names match case-insensitively, ignoring spaces, hyphens and underscores
    ("dejavu sans", "DejaVuSans", "Noto Sans Arabic"); a stem beats a family.
    A string with a path separator or a font suffix is taken as a path (a bare
    file name not found in the working directory is looked up in font_dir()). Fonts
    opened here are cached per path, so repeated look-ups share parsed glyphs.

    >>> resolve_font("dejavu sans").family
    'DejaVu Sans'
    """
    if isinstance(name_or_path, Font):
        return name_or_path
    if name_or_path is None:
        return default_font()
    if isinstance(name_or_path, (bytes, bytearray, memoryview)):
        return Font(name_or_path)
    if not isinstance(name_or_path, (str, os.PathLike)):
        raise ValueError(f"font: got {type(name_or_path).__name__}, expected a Font, a path or a bundled font name")
    s = os.fspath(name_or_path)
    looks_like_path = (
        isinstance(name_or_path, os.PathLike) or os.sep in s or "/" in s or s.lower().endswith(FONT_SUFFIXES)
    )
    if looks_like_path and not os.path.isfile(s) and os.path.basename(s) == s:
        bundled = font_dir() / s  # a bare file name: try the bundled fonts too
        if bundled.is_file():
            s = str(bundled)
    if looks_like_path or os.path.isfile(s):
        if not os.path.isfile(s):
            raise FileNotFoundError(errno.ENOENT, "font file not found", s)
        p = os.path.abspath(s)
        return _open_cached(p, os.stat(p).st_mtime)
    want = norm_name(s)
    for fp in _font_files(font_dir()):  # a stem is found among file names before any font is opened
        if norm_name(fp.stem) == want:
            return _open_cached(str(fp), fp.stat().st_mtime)
    infos = list_fonts()
    face = _bundled_index(tuple(infos)).find(s)
    if face is not None:
        return _open_cached(face.path, os.stat(face.path).st_mtime)
    names = ", ".join(i.name for i in infos) or f"none found in {font_dir()}"
    raise ValueError(f"font: {s!r} is neither a font file nor a bundled font; bundled: {names}")
