"""Font names: the one form names are matched in, the one look-up of faces by name, name table strings."""

from __future__ import annotations

import struct
from collections.abc import Iterable
from typing import Any

__all__ = ["DebugNames", "FontIndex", "decode_name", "norm_name"]


def norm_name(s: str) -> str:
    """The one form font names are matched in: case, spaces, hyphens and underscores ignored.

    >>> norm_name("Noto Sans-Arabic_Regular")
    'notosansarabicregular'
    """
    return "".join(ch for ch in s.casefold() if ch not in " -_")


class FontIndex:
    """The one font look-up by name: faces (objects with ``name``, the file stem, ``family`` and
    ``style``, as FontInfo) by normalised file stem, then by family preferring the regular style.

    Used by :func:`resolve_font` (the bundled fonts) and the service (the fonts it serves).

    >>> from glyphmask.font import list_fonts
    >>> idx = FontIndex(list_fonts())
    >>> idx.find("dejavu-sans").name, idx.find("NotoSansArabic-Regular").family, idx.find("nope")
    ('DejaVuSans', 'Noto Sans Arabic', None)
    """

    def __init__(self, faces: Iterable[Any]) -> None:
        self.faces = list(faces)
        self.by_stem: dict = {}
        self.by_family: dict = {}
        for f in self.faces:
            self.by_stem.setdefault(norm_name(f.name), f)
        for f in sorted(self.faces, key=lambda f: norm_name(f.style) not in ("regular", "book")):
            self.by_family.setdefault(norm_name(f.family), f)

    def find(self, name: str) -> Any:
        """The face ``name`` names (a stem beats a family), or None."""
        key = norm_name(name)
        return self.by_stem.get(key) or self.by_family.get(key)


class DebugNames:
    """fontTools' name.getDebugName(nameID) from the raw name table, decoding only the records asked for."""

    def __init__(self, data: bytes, where: tuple[int, int] | None) -> None:
        self._recs = []
        if where is None:
            return
        off, n = where
        b = data[off : off + n]
        if len(b) < 6:
            return
        count, strings = struct.unpack_from(">HH", b, 2)
        count = min(count, (len(b) - 6) // 12)
        self._b, self._strings = b, strings
        self._recs = [struct.unpack_from(">HHHHHH", b, 6 + 12 * k) for k in range(count)]

    def get(self, name_id: int) -> str | None:
        some = None
        for plat, enc, lang, nid, length, off in self._recs:
            if nid != name_id:
                continue
            try:
                text = decode_name(plat, enc, lang, self._b[self._strings + off : self._strings + off + length])
            except UnicodeDecodeError:
                continue
            some = text
            if (plat, lang) in ((1, 0), (3, 0x409)):
                return text
        return some


def _isascii(b: int) -> bool:
    return 0x20 <= b <= 0x7E or b in (0x09, 0x0A, 0x0D)


def decode_name(platform: int, encoding: int, language: int, raw: bytes) -> str:
    """A name record's string, as fontTools' NameRecord.toUnicode() decodes it (its repairs of misencoded
    UTF-16 included), without importing fontTools' name table module: with the OpenType tables it imports,
    0.07-0.14 s of every new process that opens a variable font (the bundled fallback chain has one)."""
    from fontTools.misc.encodingTools import getEncoding

    codec = getEncoding(platform, encoding, language, "ascii")
    if codec == "utf_16_be" and len(raw) % 2 == 1:  # odd UTF-16: fontTools' three repairs, in its order
        if raw[-1] == 0:
            raw = raw[:-1]
        elif all(b == 0 if i % 2 else _isascii(b) for i, b in enumerate(raw)):
            raw = b"\0" + raw
        elif raw[0] == 0 and all(_isascii(b) for b in raw[1:]):
            raw = b"".join(b"\0" + bytes((b,)) for b in raw[1:])
    text = raw.decode(codec)
    if all(ord(c) == 0 if i % 2 == 0 else _isascii(ord(c)) for i, c in enumerate(text)):  # UTF-16 twice over
        text = "".join(text[1::2])
    return text
