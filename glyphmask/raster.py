"""Rasterization front end: validate paths and arguments, allocate, call the fill and area kernels."""

from __future__ import annotations

from typing import Sequence

import numpy as np

from . import config
from .flatten import flatten_batch
from .kernels.area import area_coverage
from .kernels.fill import fill_evenodd, fill_nonzero
from .path import IDENTITY, Path, _check_matrix, as_path
from .samples import check_samples, pattern

__all__ = ["fill_masks", "coverage", "fill", "fill_batch", "FILL_RULES", "QUALITIES"]

FILL_RULES = ("nonzero", "evenodd")
QUALITIES = ("mask16", "mask64", "area")


def _check_size(width, height) -> tuple[int, int]:
    for name, v in (("width", width), ("height", height)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or not 1 <= v <= config.MAX_CANVAS_SIDE:
            raise ValueError(f"{name}: got {v!r}, expected an integer in 1..{config.MAX_CANVAS_SIDE}")
    return int(width), int(height)


def _check_choice(name, value, allowed):
    if value not in allowed:
        raise ValueError(f"{name}: got {value!r}, expected one of {', '.join(map(repr, allowed))}")
    return value


def _checked_points(path: Path, m: tuple) -> None:
    """Raise ValueError naming the first non-finite or out-of-range point (before or after ``m``)."""
    pts = path.points
    if not len(pts):
        return
    bad = ~np.isfinite(pts).all(axis=1)
    if bad.any():
        i = int(np.argmax(bad))
        raise ValueError(f"path: point {i} is ({pts[i, 0]!r}, {pts[i, 1]!r}); coordinates must be finite")
    a, b, c, d, e, f = m
    with np.errstate(over="ignore", invalid="ignore"):
        x = a * pts[:, 0] + c * pts[:, 1] + e
        y = b * pts[:, 0] + d * pts[:, 1] + f
        big = ~(np.abs(x) <= config.MAX_COORDINATE) | ~(np.abs(y) <= config.MAX_COORDINATE)
    if big.any():
        i = int(np.argmax(big))
        raise ValueError(f"path: point {i} maps to ({x[i]!r}, {y[i]!r}); coordinates must be finite "
                         f"and within +-{config.MAX_COORDINATE:g} after the transform")


def _flatten_many(paths: Sequence, transforms: Sequence) -> tuple[np.ndarray, np.ndarray]:
    ps = [as_path(p) for p in paths]
    mats = np.empty((len(ps), 6), np.float64)
    for g, (p, t) in enumerate(zip(ps, transforms)):
        m = _check_matrix(IDENTITY if t is None else t)
        _checked_points(p, m)
        mats[g] = m
    verb_off = np.zeros(len(ps) + 1, np.int64)
    point_off = np.zeros(len(ps) + 1, np.int64)
    verb_off[1:] = np.cumsum([p.verbs.size for p in ps])
    point_off[1:] = np.cumsum([len(p.points) for p in ps])
    verbs = np.concatenate([p.verbs for p in ps]) if ps else np.zeros(0, np.uint8)
    points = np.concatenate([p.points for p in ps]) if ps else np.zeros((0, 2))
    return flatten_batch(verbs, verb_off, points, point_off, mats)


def fill_batch(paths: Sequence, sizes: Sequence[tuple[int, int]], *, transforms: Sequence | None = None,
               fill_rule: str = "nonzero", quality: str = "mask16") -> list[np.ndarray]:
    """Rasterize many paths in one kernel call (the glyph cache and benchmarks use this).

    ``sizes`` holds one (width, height) per path. Returns, per path, masks
    (quality "mask16"/"mask64": uint16/uint64 (height, width)) or float32
    coverage (quality "area").

    >>> [m.shape for m in fill_batch(["M0 0 H4 V4 Z", "M1 1 H2 V3 Z"], [(4, 4), (3, 3)])]
    [(4, 4), (3, 3)]
    """
    _check_choice("fill_rule", fill_rule, FILL_RULES)
    _check_choice("quality", quality, QUALITIES)
    if len(sizes) != len(paths) or (transforms is not None and len(transforms) != len(paths)):
        raise ValueError(f"sizes/transforms: expected one per path ({len(paths)}), got "
                         f"{len(sizes)}/{'none' if transforms is None else len(transforms)}")
    whs = [_check_size(w, h) for w, h in sizes]
    segs, seg_off = _flatten_many(paths, transforms if transforms is not None else [None] * len(paths))
    widths = np.array([w for w, _ in whs], np.int64)
    heights = np.array([h for _, h in whs], np.int64)
    out_off = np.zeros(len(whs) + 1, np.int64)
    out_off[1:] = np.cumsum(widths * heights)
    if quality == "area":
        flat = np.zeros(out_off[-1], np.float32)
        area_coverage(segs, seg_off, heights, widths, out_off, flat, fill_rule == "evenodd")
    else:
        pat = pattern(16 if quality == "mask16" else 64)
        flat = np.zeros(out_off[-1], pat.dtype)
        kernel = fill_nonzero if fill_rule == "nonzero" else fill_evenodd
        kernel(segs, seg_off, heights, widths, out_off, flat, pat.sub_bit, pat.sub_xoff)
    return [flat[out_off[g]:out_off[g + 1]].reshape(heights[g], widths[g]) for g in range(len(whs))]


def fill_masks(path, width: int, height: int, *, fill_rule: str = "nonzero", samples: int = 16,
               transform=None) -> np.ndarray:
    """Sample masks of ``path`` on a width x height canvas: (height, width) uint16 (16) or uint64 (64).

    Bit b of pixel (i, j) is set exactly when the sample point (j + x_b, i + y_b)
    (see ``sample_positions``) is inside the path under ``fill_rule``. A sample
    exactly on an edge belongs to the side on its right (+x), and to the side
    below a horizontal edge, so two paths sharing an edge never both claim it.

    >>> fill_masks("M0 0 H1 V1 H0 Z", 2, 1).tolist()
    [[65535, 0]]
    """
    check_samples(samples)
    return fill_batch([path], [(width, height)], transforms=[transform], fill_rule=fill_rule,
                      quality="mask16" if samples == 16 else "mask64")[0]


def coverage(masks: np.ndarray) -> np.ndarray:
    """Coverage in [0, 1] (float32): popcount / samples, where uint16 masks hold 16 samples, uint64 64.

    >>> coverage(np.array([[0xFFFF, 0x00F0]], np.uint16)).tolist()
    [[1.0, 0.25]]
    """
    masks = np.asarray(masks)
    if masks.dtype == np.uint16:
        n = 16
    elif masks.dtype == np.uint64:
        n = 64
    else:
        raise ValueError(f"masks: got dtype {masks.dtype}, expected uint16 (16 samples) or uint64 (64 samples)")
    return np.bitwise_count(masks).astype(np.float32) * np.float32(1.0 / n)


def fill(path, width: int, height: int, *, fill_rule: str = "nonzero", quality: str = "mask16",
         transform=None) -> np.ndarray:
    """Alpha coverage (height, width) float32 in [0, 1]; quality "mask16", "mask64" or "area" (exact area).

    >>> fill("M0 0 H2 V1 H0 Z", 4, 1, quality="area").tolist()
    [[1.0, 1.0, 0.0, 0.0]]
    """
    _check_choice("quality", quality, QUALITIES)
    out = fill_batch([path], [(width, height)], transforms=[transform], fill_rule=fill_rule, quality=quality)[0]
    return out if quality == "area" else coverage(out)
