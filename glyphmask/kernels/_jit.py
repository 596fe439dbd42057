"""The numba decorators every kernel uses: nopython, nogil (threads and the service run them
concurrently), cached on disk (compiled once per machine, see glyphmask._env for the folder).

``jit_inline`` is for small per-pixel helpers: inlined in numba's IR, so their calls carry no
reference counting of array arguments (kernels/halfplane.py). Measure it: in kernels/window.py
writing the step out in the loop was faster still.
"""

import numba

jit = numba.njit(nogil=True, cache=True)
jit_inline = numba.njit(nogil=True, cache=True, inline="always")

__all__ = ["jit", "jit_inline"]
