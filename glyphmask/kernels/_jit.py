"""The one numba decorator every kernel uses: nopython, nogil (threads and the service run them
concurrently), cached on disk (compiled once per machine, see glyphmask._env for the folder)."""

import numba

jit = numba.njit(nogil=True, cache=True)

__all__ = ["jit"]
