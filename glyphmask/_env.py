"""Process environment set before numba is imported: a writable kernel cache folder.

numba caches compiled kernels beside their source by default, which fails for
read-only installs; unless the user chose NUMBA_CACHE_DIR, use a per-user
cache folder.
"""

import os

if not os.environ.get("NUMBA_CACHE_DIR"):
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    os.environ["NUMBA_CACHE_DIR"] = os.path.join(base, "glyphmask", "numba")
