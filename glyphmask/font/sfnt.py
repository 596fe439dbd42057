"""The sfnt container: the font error, font file reads (cached), the container and table directory checks.

A font's bytes are checked here before anything reads a table: a TTC member's or a plain sfnt's table
directory must lie inside the bytes, WOFF and WOFF2 are decompressed to plain sfnt (what HarfBuzz and the
outline reader read), once per file and machine: the plain sfnt of a WOFF/WOFF2 file is kept on disk
(config.SFNT_CACHE_FILES).
"""

from __future__ import annotations

import errno
import hashlib
import io
import os
import struct

from .. import _env, config
from ..lru import LRUCache

__all__ = ["REQUIRED", "FontError", "load_sfnt", "read_font_file"]

# Tables a usable font must have (checked in the table directory when it is opened).
REQUIRED = ("head", "maxp", "hhea", "hmtx", "cmap")

# Font files read recently, by (size, mtime, inode, device): reopening one neither reads nor hashes it
# again (Font.identity is a hash of the bytes), bounded by bytes like every cache.
_FILES = LRUCache("font files", max_bytes=config.FONT_FILE_CACHE_BYTES, sizeof=lambda v: len(v[0]) + 128)


def read_font_file(path: str) -> tuple[bytes, str]:
    """(bytes, content hash) of a font file."""
    try:
        st = os.stat(path)
        key = (st.st_size, st.st_mtime_ns, st.st_ino, st.st_dev)
        hit = _FILES.get(key)
        if hit is not None:
            return hit
        with open(path, "rb") as fh:
            data = fh.read()
    except (FileNotFoundError, IsADirectoryError, NotADirectoryError):
        raise FileNotFoundError(errno.ENOENT, "font file not found", path) from None
    v = (data, hashlib.blake2b(data, digest_size=12).hexdigest())
    if len(data) == st.st_size:
        _FILES.put(key, v)
    return v


class FontError(ValueError):
    """Bytes that are not a usable font: unknown format, truncated or corrupt tables."""


def _check_sfnt_directory(data: bytes, offset: int, label: str) -> None:
    """Reject truncated sfnt data: every table record must lie inside the bytes.

    fontTools reads tables lazily and silently returns short reads, so a file cut
    in half would otherwise load and fail (or draw garbage) much later.
    """
    if len(data) < offset + 12:
        raise FontError(f"{label}: truncated font (table directory cut off at {len(data)} bytes)")
    num_tables = struct.unpack_from(">H", data, offset + 4)[0]
    end_dir = offset + 12 + 16 * num_tables
    if num_tables == 0 or len(data) < end_dir:
        raise FontError(f"{label}: truncated or empty table directory ({num_tables} tables, {len(data)} bytes)")
    for k in range(num_tables):
        tag, _, toff, tlen = struct.unpack_from(">4sLLL", data, offset + 12 + 16 * k)
        if toff + tlen > len(data):
            name = tag.decode("latin-1", "replace")
            raise FontError(
                f"{label}: truncated font: table {name!r} needs bytes up to {toff + tlen}, file has {len(data)}"
            )


def _sfnt_cache_path(digest: str) -> str:
    import fontTools  # its version: another fontTools may serialise the tables otherwise

    return os.path.join(_env.cache_home(), "sfnt", f"{digest}-fonttools{fontTools.version}.sfnt")


def _store(path: str, sfnt: bytes) -> None:
    """Write ``sfnt`` to the disk cache (atomically) and drop the least recently used files past the bound."""
    folder = os.path.dirname(path)
    try:
        os.makedirs(folder, exist_ok=True)
        tmp = f"{path}.{os.getpid()}.tmp"
        with open(tmp, "wb") as fh:
            fh.write(sfnt)
        os.replace(tmp, path)
        kept = sorted((e for e in os.scandir(folder) if e.name.endswith(".sfnt")), key=lambda e: -e.stat().st_mtime)
        for e in kept[config.SFNT_CACHE_FILES :]:
            os.unlink(e.path)
    except OSError:  # a read-only or full disk: decompressed again next time
        pass


def _decompress(data: bytes, label: str, digest: str | None) -> bytes:
    """The plain sfnt of WOFF/WOFF2 ``data``: from the disk cache when a process decompressed this file before
    (``digest``: its content hash; None: bytes given directly, not kept)."""
    path = _sfnt_cache_path(digest) if digest is not None and config.SFNT_CACHE_FILES > 0 else None
    if path is not None:
        try:
            with open(path, "rb") as fh:
                sfnt = fh.read()
            _check_sfnt_directory(sfnt, 0, label)
            os.utime(path)  # recently used
            return sfnt
        except (OSError, FontError):  # not there yet, unreadable or cut short: decompress it again
            pass
    if data[:4] == b"wOF2":
        try:
            import brotli  # noqa: F401  (fontTools needs it for WOFF2)
        except ImportError:
            raise FontError(f"{label}: WOFF2 needs the 'brotli' package (pip install brotli)") from None
    from fontTools.ttLib import TTFont

    try:
        # HarfBuzz and the outline reader read sfnt only: re-serialise the decompressed tables.
        buf = io.BytesIO()
        raw = TTFont(io.BytesIO(data), lazy=True)
        raw.flavor = None
        raw.save(buf, reorderTables=False)
    except (MemoryError, RecursionError):
        raise FontError(f"{label}: corrupt font (parsing exhausted memory or recursion)") from None
    except Exception as e:
        raise FontError(f"{label}: corrupt or unsupported font ({type(e).__name__}: {e})"[:400]) from None
    sfnt = buf.getvalue()
    _check_sfnt_directory(sfnt, 0, label)
    if path is not None:
        _store(path, sfnt)
    return sfnt


def load_sfnt(data: bytes, index: int, label: str, digest: str | None = None) -> tuple[bytes, int]:
    """Check the container and table directory; return (plain sfnt bytes, directory offset). ``digest``: the
    content hash of a font file (read_font_file's), which keeps its decompressed WOFF/WOFF2 on disk."""
    sig = data[:4]
    if len(data) < 12:
        raise FontError(f"{label}: not a font, or truncated: only {len(data)} bytes")
    if sig in (b"ttcf",):
        if len(data) < 16:
            raise FontError(f"{label}: truncated font collection header")
        n = struct.unpack_from(">L", data, 8)[0]
        if index >= n:
            raise ValueError(f"index: got {index}, expected 0..{n - 1} (faces in this collection)")
        if len(data) < 12 + 4 * n:
            raise FontError(f"{label}: truncated font collection header")
        off = struct.unpack_from(">L", data, 12 + 4 * index)[0]
        _check_sfnt_directory(data, off, label)
        return data, off
    if sig in (b"\x00\x01\x00\x00", b"OTTO", b"true"):
        if index != 0:
            raise ValueError(f"index: got {index}, expected 0 (not a font collection)")
        _check_sfnt_directory(data, 0, label)
        return data, 0
    if sig in (b"wOFF", b"wOF2"):
        if index != 0:
            raise ValueError(f"index: got {index}, expected 0 (not a font collection)")
        return _decompress(data, label, digest), 0
    raise FontError(f"{label}: not a font file (unknown signature {sig!r})")
