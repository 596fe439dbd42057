"""The numba decorators every kernel uses: nopython, nogil (threads and the service run them
concurrently), cached on disk (compiled once per machine, see glyphmask._env for the folder).

``jit_inline`` is for small per-pixel helpers: inlined in numba's IR, so their calls carry no
reference counting of array arguments (kernels/halfplane.py). Measure it: in kernels/window.py
writing the step out in the loop was faster still.

Compile time: a variable first bound to an int literal (``k = -1``, ``n = 0``) can reach a call of
a jitted helper typed ``Literal[int]`` while numba's type inference is still propagating, and the
helper is then compiled once per literal combination as well as for int64 (the glyf reader's
``_iup_segment`` compiled four times). Start such variables from a non-literal (``np.int64(0)``,
``lo - 1``) where they are passed to a helper. A literal written at the call (``f(a, 0)``,
``f(a, True)``) compiles a copy per value too: pass a numpy scalar global (``np.int64(0)``) unless the
copy is the point (kernels/halfplane.py's ``over``: one rasterizer per destination, measured faster).
"""

import numba

from . import _numbacache

_numbacache.install()  # several processes may share the cache: parallel warm-up, serve --workers N

jit = numba.njit(nogil=True, cache=True)
jit_inline = numba.njit(nogil=True, cache=True, inline="always")

__all__ = ["jit", "jit_inline"]
