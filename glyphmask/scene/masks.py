"""Sample masks of convex polygons and discs: the tiler's union output, for tests and callers that want
masks rather than a canvas (the scene's vocabulary checks the arguments)."""

from __future__ import annotations

import numpy as np

from .. import config
from ..tiler.primitives import SceneBuilder
from ..tiler.tiles import Stats, run
from . import validate as check

__all__ = ["polygon_masks", "triangle_masks"]


def polygon_masks(
    polygons,
    width: int,
    height: int,
    *,
    discs=None,
    samples: int = 16,
    edge_masks: str | None = None,
    tiling: bool = True,
    tile: int | None = None,
    stats: Stats | None = None,
) -> np.ndarray:
    """Sample masks (height, width) of the union of convex polygons (and ``discs``, rows cx, cy, r), by
    half-plane and disc masks.

    Bit b of pixel (i, j) is set when sample b lies inside a polygon (after
    vertex snapping); a sample on an edge belongs to the side on its right
    (+x), below a horizontal edge, as in ``fill_masks``. A sample is inside a
    disc when its distance from the (snapped) centre is below the radius.

    >>> polygon_masks([[(0, 0), (2, 0), (2, 1), (0, 1)]], 3, 1).tolist()
    [[65535, 65535, 0]]
    """
    check.check_render_options(edge_masks, samples)
    b = SceneBuilder(
        check.integer(width, "width", 1, config.SCENE_MAX_SIDE),
        check.integer(height, "height", 1, config.SCENE_MAX_SIDE),
        samples,
    )
    d = (
        None
        if discs is None
        else np.array([_disc(r, f"discs[{k}]") for k, r in enumerate(discs)], np.float64).reshape(-1, 3)
    )
    b.polygons((0.0, 0.0, 0.0, 1.0), [check.points(p, f"polygons[{k}]") for k, p in enumerate(polygons)], d)
    out = np.zeros((b.height, b.width), np.uint64)
    run(
        b,
        edge_masks=edge_masks or config.SCENE_EDGE_MASKS,
        tiling=tiling,
        tile=tile or config.SCENE_TILE,
        stats=stats,
        union_out=out,
    )
    return out.astype(b.pattern.dtype)


def _disc(row, where: str) -> tuple[float, float, float]:
    """One (cx, cy, r) row of polygon_masks' discs, checked like scene points and widths."""
    if isinstance(row, (str, bytes)) or not hasattr(row, "__len__") or len(row) != 3:
        check.bad(where, row, "[cx, cy, r]")
    cx, cy = check.point(row[:2], where)
    return cx, cy, check.number(row[2], f"{where}[2]", 0.0, check.LIMIT)


def triangle_masks(points, width: int, height: int, **options) -> np.ndarray:
    """Sample masks (height, width) of one triangle; options as for polygon_masks.

    >>> int(triangle_masks([(0, 0), (1, 0), (0, 1)], 1, 1)[0, 0]).bit_count()  # half the pixel
    8
    """
    return polygon_masks([check.points(points, "points", exact_len=3)], width, height, **options)
