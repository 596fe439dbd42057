"""The font folder: the bundled fonts, the default and emoji fonts, the default fallback, resolve_font."""

from __future__ import annotations

import errno
import os
import threading
from pathlib import Path as FsPath
from typing import NamedTuple

from .. import config
from ..lru import LRUCache
from .face import Font, FontSource
from .names import FontIndex, norm_name
from .sfnt import FontError

__all__ = [
    "BUNDLED",
    "DEFAULT_FONT_FILE",
    "EMOJI_FONT",
    "FONT_SUFFIXES",
    "FontInfo",
    "FontSet",
    "bundled_fallback",
    "default_font",
    "emoji_font",
    "font_dir",
    "font_set",
    "list_fonts",
    "open_font",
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


# -- opened fonts and font folders ----------------------------------------------------------------------

#: Fonts opened from files, by (absolute path, mtime): every caller of a file (resolve_font, the bundled
#: fonts, a FontSet, the service) shares one parsed Font; a rewritten file is opened again. Sized at twice
#: the sfnt bytes (the tables and outlines a Font comes to hold), a share of the one cache budget.
_FONTS = LRUCache("fonts", max_bytes=config.FONT_CACHE_BYTES, sizeof=lambda f: 2 * len(f.sfnt_data) + 4096)


def open_font(path: str | os.PathLike[str]) -> Font:
    """The Font of the file at ``path`` at its default location, opened once while the file is unchanged.

    >>> open_font(font_dir() / "DejaVuSans.ttf") is default_font()
    True
    """
    p = os.path.abspath(path)
    try:
        key = (p, os.stat(p).st_mtime_ns)
    except (FileNotFoundError, NotADirectoryError):
        raise FileNotFoundError(errno.ENOENT, "font file not found", p) from None
    f = _FONTS.get(key)
    if f is None:
        f = Font(p)
        _FONTS.put(key, f)
    return f


def _font_files(directory: FsPath) -> list[FsPath]:
    if not directory.is_dir():
        return []
    return sorted(p for p in directory.iterdir() if p.suffix.lower() in FONT_SUFFIXES and p.is_file())


class FontSet:
    """The fonts of one folder: its font files listed once (by file name), each opened once and held by the
    set (through open_font, so a set, resolve_font and the service share parsed fonts), looked up by file
    stem, then by family preferring the regular style (FontIndex). Files that do not open are left out of
    :attr:`infos` and :meth:`fallback`.

    >>> fs = FontSet(font_dir())
    >>> fs.find("DejaVu Sans").family, fs.find("nope"), fs.infos[0].name
    ('DejaVu Sans', None, 'Cantarell-Regular')
    """

    def __init__(self, folder: str | os.PathLike[str]) -> None:
        self.folder = FsPath(folder)
        self.files: tuple[FsPath, ...] = tuple(_font_files(self.folder))
        self._lock = threading.RLock()
        self._fonts: dict[str, Font] = {}  # by file name, at most one per file of the folder
        self._infos: tuple[FontInfo, ...] | None = None
        self._index: FontIndex | None = None
        self._chain: tuple[Font, ...] | None = None

    def open(self, name: str) -> Font:
        """The font of the folder's file ``name`` (a file name in the folder), opened once."""
        f = self._fonts.get(name)
        if f is None:
            with self._lock:
                f = self._fonts.get(name)
                if f is None:
                    f = self._fonts[name] = open_font(self.folder / name)
        return f

    @property
    def infos(self) -> tuple[FontInfo, ...]:
        """What each font file that opens is (file-name order)."""
        if self._infos is None:
            out = []
            for p in self.files:
                try:
                    f = self.open(p.name)
                except (FontError, ValueError, OSError):
                    continue
                out.append(FontInfo(p.stem, f.family, f._default_style, str(p), f.num_glyphs, f.axes))
            self._infos = tuple(out)
        return self._infos

    @property
    def index(self) -> FontIndex:
        """The look-up by name of :attr:`infos`."""
        if self._index is None:
            self._index = FontIndex(self.infos)
        return self._index

    def find(self, name: str) -> Font | None:
        """The font ``name`` names: a file stem (matched among the file names before any font is opened),
        else a family; None when none matches."""
        want = norm_name(name)
        for p in self.files:
            if norm_name(p.stem) == want:
                return self.open(p.name)
        face = self.index.find(name)
        return None if face is None else self.open(FsPath(face.path).name)

    def fallback(self) -> tuple[Font, ...]:
        """The folder's fonts as a fallback chain: EMOJI_FONT first (emoji presentation goes to it, UTS #51),
        then the others by file name."""
        if self._chain is None:
            out = []
            for p in sorted(self.files, key=lambda p: (p.name != EMOJI_FONT, p.name)):
                try:
                    out.append(self.open(p.name))
                except (FontError, ValueError, OSError):
                    continue
            self._chain = tuple(out)
        return self._chain


#: FontSets by GLYPHMASK_FONTS value ("": the bundled folder), each with the folder's mtime when listed.
_SETS = LRUCache("font-sets", max_entries=8)
_LAST: tuple = (None, None)  # (env, set) of the last look-up: the hot path skips the cache's lock
_PACKAGE_FONTS = FsPath(__file__).resolve().parent.parent / "fonts"  # glyphmask/fonts


def font_dir() -> FsPath:
    """Folder of the bundled fonts.

    ``GLYPHMASK_FONTS`` (environment) wins; else ``glyphmask/fonts`` inside the
    package (the same folder in a checkout, an editable install and a wheel).

    >>> (font_dir() / "DejaVuSans.ttf").is_file()
    True
    """
    env = os.environ.get("GLYPHMASK_FONTS") or ""
    return FsPath(env) if env else _PACKAGE_FONTS


def _mtime(folder: FsPath) -> int | None:
    try:
        return os.stat(folder).st_mtime_ns
    except OSError:
        return None


def font_set(*, fresh: bool = True) -> FontSet:
    """The FontSet of :func:`font_dir`. ``fresh``: listed again when the folder changed since (its mtime: a
    file added, removed or renamed); False: the set listed last, without a look at the folder (the hot path
    of default_font and bundled_fallback).

    >>> font_set() is font_set(fresh=False)
    True
    """
    global _LAST
    env = os.environ.get("GLYPHMASK_FONTS") or ""
    last = _LAST
    if not fresh and last[0] == env:
        return last[1]
    folder = FsPath(env) if env else _PACKAGE_FONTS
    hit = _SETS.get(env)
    if hit is None or fresh:
        mtime = _mtime(folder)
        if hit is None or hit[0] != mtime:
            hit = (mtime, FontSet(folder))
            _SETS.put(env, hit)
    _LAST = (env, hit[1])
    return hit[1]


def default_font() -> Font:
    """The bundled DejaVu Sans (loaded once per font directory).

    >>> default_font() is default_font()
    True
    """
    return font_set(fresh=False).open(DEFAULT_FONT_FILE)


#: The bundled colour emoji font (Noto Color Emoji, COLR v1): the documented emoji fallback.
EMOJI_FONT = "NotoColorEmoji.woff2"


def emoji_font() -> Font:
    """The bundled Noto Color Emoji (COLR v1), for ``fallback=[emoji_font()]``; loaded once per font directory.

    >>> emoji_font().family, emoji_font() is emoji_font()
    ('Noto Color Emoji', True)
    """
    return font_set(fresh=False).open(EMOJI_FONT)  # the object resolve_font and bundled_fallback hand out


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
    return font_set(fresh=False).fallback()


def list_fonts() -> list[FontInfo]:
    """The fonts in :func:`font_dir`, sorted by file name (unreadable files are skipped).

    >>> sorted(i.name for i in list_fonts())[0]
    'Cantarell-Regular'
    """
    return list(font_set().infos)


def resolve_font(name_or_path: Font | FontSource | None) -> Font:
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
        return open_font(s)
    fonts = font_set()
    f = fonts.find(s)
    if f is not None:
        return f
    names = ", ".join(i.name for i in fonts.infos) or f"none found in {font_dir()}"
    raise ValueError(f"font: {s!r} is neither a font file nor a bundled font; bundled: {names}")
