"""Sample patterns: the rotated-grid bit layout, ranks, per-sub-scanline and shift tables.

This module is the single source of truth for where each bit's sample sits.
Every table is derived from the two rank arrays X(b) and Y(b); none is typed
by hand.

For an n x n grid (n = 4 for 16 samples, n = 8 for 64), cell column c and
row r (0 = left / top) hold bit b = n*r + c, with ranks X(b) = n*c + r and
Y(b) = n*r + (n - 1 - c). Bit b's sample sits at ((X + 0.5) / N, (Y + 0.5) / N)
inside the pixel (N = n*n, y down). Every x-rank and y-rank occurs exactly
once (n-rooks), so each of the N sub-scanlines holds exactly one sample per
pixel.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np

from .check import choice
from .config import SAMPLE_COUNTS

__all__ = ["Pattern", "check_samples", "pattern", "sample_positions"]


def check_samples(samples: object) -> int:
    """Return ``samples`` as an int, or raise ValueError saying what is allowed."""
    if type(samples) is int and samples in SAMPLE_COUNTS:  # every call's case: no message built (1 us a call)
        return samples
    return int(choice(samples, "samples", SAMPLE_COUNTS, expected=f"one of {', '.join(map(str, SAMPLE_COUNTS))}"))


@dataclass(frozen=True, eq=False)
class Pattern:
    """All tables of one sample pattern (read-only arrays).

    Attributes:
        n: samples: grid side and sample count (N = n*n).
        dtype: numpy mask type (uint16 or uint64).
        x_rank, y_rank: int64 (N,), the ranks X(b), Y(b) per bit.
        positions: float64 (N, 2), (x, y) of bit b inside its pixel.
        sub_bit: mask dtype (N,), the one bit whose sample lies on sub-scanline j.
        sub_index: int64 (N,), that bit's index.
        sub_xoff: float64 (N,), its x offset inside the pixel.
        sub_prefix: mask dtype (N + 1,), the bits of sub-scanlines 0..j-1 (j = 0..N).
        ht: mask dtype (N,), HT[h]: bits with X(b) >= N - h (taken from the left texel).
        vt: mask dtype (N,), VT[v]: bits with Y(b) >= N - v (taken from the upper texel).
        full: the mask with every bit set.
    """

    n: int
    samples: int
    dtype: type
    x_rank: np.ndarray
    y_rank: np.ndarray
    positions: np.ndarray
    sub_bit: np.ndarray
    sub_index: np.ndarray
    sub_xoff: np.ndarray
    sub_prefix: np.ndarray
    ht: np.ndarray
    vt: np.ndarray
    full: np.integer


def _frozen(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


def _masks_where(cond: np.ndarray, dtype: type[np.unsignedinteger]) -> np.ndarray:
    """Per row of a boolean (K, N) matrix, the mask of bits b where cond[k, b]."""
    weights = np.left_shift(np.ones(cond.shape[1], dtype=dtype), np.arange(cond.shape[1], dtype=dtype))
    return np.bitwise_or.reduce(np.where(cond, weights, dtype(0)), axis=1).astype(dtype)


@cache
def pattern(samples: int = 16) -> Pattern:
    """The tables for ``samples`` (16 or 64) samples per pixel.

    >>> p = pattern(16)
    >>> hex(int(p.ht[1])), hex(int(p.vt[1]))
    ('0x8000', '0x1000')
    """
    samples = check_samples(samples)
    n = 4 if samples == 16 else 8
    dtype = np.uint16 if samples == 16 else np.uint64
    b = np.arange(samples)
    r, c = b // n, b % n
    x_rank = n * c + r
    y_rank = n * r + (n - 1 - c)
    positions = np.stack([(x_rank + 0.5) / samples, (y_rank + 0.5) / samples], axis=1)
    sub_index = np.argsort(y_rank)  # y ranks are a permutation: bit on sub-scanline j
    one = np.ones(samples, dtype=dtype)
    sub_bit = np.left_shift(one, sub_index.astype(dtype))
    k = np.arange(samples)[:, None]
    ht = _masks_where(x_rank[None, :] >= samples - k, dtype)
    vt = _masks_where(y_rank[None, :] >= samples - k, dtype)
    full = dtype(np.iinfo(dtype).max)
    return Pattern(
        n=n,
        samples=samples,
        dtype=dtype,
        x_rank=_frozen(x_rank.astype(np.int64)),
        y_rank=_frozen(y_rank.astype(np.int64)),
        positions=_frozen(positions),
        sub_bit=_frozen(sub_bit),
        sub_index=_frozen(sub_index.astype(np.int64)),
        sub_xoff=_frozen(positions[sub_index, 0].copy()),
        sub_prefix=_frozen(np.concatenate([[dtype(0)], np.bitwise_or.accumulate(sub_bit)]).astype(dtype)),
        ht=_frozen(ht),
        vt=_frozen(vt),
        full=full,
    )


def sample_positions(samples: int = 16) -> np.ndarray:
    """The (x, y) offset of bit b's sample inside its pixel, shape (samples, 2), float64.

    >>> sample_positions(16)[0].tolist()   # bit 0: top-left cell
    [0.03125, 0.21875]
    """
    return pattern(samples).positions.copy()
