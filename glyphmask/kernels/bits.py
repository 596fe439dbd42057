"""Sample-mask bits shared by the kernels: popcount, the full masks, and the named slots of the tile kernels'
stats array (an int64 array in STAT_NAMES order; glyphmask.tiler.tiles.Stats reads it back by name).

>>> int(popcount64(np.uint64(0xF0F0))), hex(int(full_mask(16)))
(8, '0xffff')
"""

import numpy as np

from ._jit import jit

__all__ = [
    "ALL64",
    "ENTRIES",
    "ENTRIES_FULL",
    "ITEMS_CULLED",
    "PIXELS_EVALUATED",
    "PIXELS_FULL",
    "PRIMS_EMPTY",
    "SAMPLES_SHADED",
    "STAT_NAMES",
    "TABLE_EXACT",
    "TILES_TOTAL",
    "TILES_VISITED",
    "full_mask",
    "popcount64",
]

#: Every bit of a uint64 mask (the full mask of 64 samples).
ALL64 = np.uint64(0xFFFFFFFFFFFFFFFF)

_M1, _M2, _M4, _H01 = (
    np.uint64(0x5555555555555555),
    np.uint64(0x3333333333333333),
    np.uint64(0x0F0F0F0F0F0F0F0F),
    np.uint64(0x0101010101010101),
)


@jit
def popcount64(x):
    """Bit count of a uint64 (the SWAR form; LLVM turns it into one popcnt where the CPU has it)."""
    x = x - ((x >> np.uint64(1)) & _M1)
    x = (x & _M2) + ((x >> np.uint64(2)) & _M2)
    x = (x + (x >> np.uint64(4))) & _M4
    return (x * _H01) >> np.uint64(56)


@jit
def full_mask(n):
    """The mask of all ``n`` samples (1 <= n <= 64): bits 0 .. n - 1."""
    return ALL64 >> np.uint64(64 - n)


STAT_NAMES = (
    "tiles_total",
    "tiles_visited",
    "entries",
    "entries_full",
    "pixels_evaluated",
    "pixels_full",
    "items_culled",
    "prims_empty",
    "samples_shaded",
    "table_exact",
)
#: Slots of the stats array, by name (see glyphmask.tiler.tiles.Stats for what each counts).
(
    TILES_TOTAL,
    TILES_VISITED,
    ENTRIES,
    ENTRIES_FULL,
    PIXELS_EVALUATED,
    PIXELS_FULL,
    ITEMS_CULLED,
    PRIMS_EMPTY,
    SAMPLES_SHADED,
    TABLE_EXACT,
) = range(len(STAT_NAMES))
