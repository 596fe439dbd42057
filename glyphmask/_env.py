"""Process environment set before numba is imported: a writable kernel cache folder.

numba caches compiled kernels beside their source by default, which fails for
read-only installs; unless the user chose NUMBA_CACHE_DIR, use a per-user
cache folder. Its name carries a hash of the package's sources: numba checks
only the timestamp of the file that defines a kernel, so a kernel that inlines
a changed helper from another file would otherwise load stale machine code.

Nothing here imports numba (``import glyphmask`` does not: the kernels load
with the first call that needs them).
"""

import hashlib
import os
from pathlib import Path

__all__ = ["cache_home", "source_digest"]

_digest = None


def source_digest() -> str:
    """A hash of every .py file of the package (12 hex digits; read once per process, about 2 ms)."""
    global _digest
    if _digest is None:
        h = hashlib.blake2b(digest_size=6)
        for src in sorted(Path(__file__).resolve().parent.rglob("*.py")):
            h.update(src.read_bytes())
        _digest = h.hexdigest()
    return _digest


def cache_home() -> str:
    """The per-user folder glyphmask's disk caches live in: $XDG_CACHE_HOME/glyphmask, else ~/.cache/glyphmask."""
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "glyphmask")


if not os.environ.get("NUMBA_CACHE_DIR"):
    os.environ["NUMBA_CACHE_DIR"] = os.path.join(cache_home(), "numba", source_digest())
