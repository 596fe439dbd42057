"""Process environment set before numba is imported: a writable kernel cache folder.

numba caches compiled kernels beside their source by default, which fails for
read-only installs; unless the user chose NUMBA_CACHE_DIR, use a per-user
cache folder. Its name carries a hash of the package's sources: numba checks
only the timestamp of the file that defines a kernel, so a kernel that inlines
a changed helper from another file would otherwise load stale machine code.
"""

import hashlib
import os
from pathlib import Path

if not os.environ.get("NUMBA_CACHE_DIR"):
    _here = Path(__file__).resolve().parent
    _digest = hashlib.blake2b(digest_size=6)
    for _src in sorted(_here.rglob("*.py")):
        _digest.update(_src.read_bytes())
    _base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    os.environ["NUMBA_CACHE_DIR"] = os.path.join(_base, "glyphmask", "numba", _digest.hexdigest())
