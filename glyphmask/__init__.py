"""glyphmask: a 2D vector and font rasterizer built on coverage bitmasks.

>>> import glyphmask
>>> glyphmask.fill("M 0 0 H 2 V 2 H 0 Z", 4, 2).tolist()
[[1.0, 1.0, 0.0, 0.0], [1.0, 1.0, 0.0, 0.0]]
"""

from . import _env  # noqa: F401  (sets NUMBA_CACHE_DIR before numba loads)
from .color import parse_color
from .image import Canvas, Image
from .path import Path, PathPen
from .raster import coverage, fill, fill_batch, fill_masks
from .samples import sample_positions

__version__ = "0.1.0"

__all__ = [
    "Canvas",
    "Image",
    "Path",
    "PathPen",
    "coverage",
    "fill",
    "fill_batch",
    "fill_masks",
    "parse_color",
    "sample_positions",
    "__version__",
]
