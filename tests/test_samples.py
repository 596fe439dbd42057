"""Sample patterns: ranks, n-rooks, positions, sub-scanline and shift tables."""

import numpy as np
import pytest

import glyphmask as gm
from glyphmask.samples import pattern

HT16 = "0 8000 8800 8880 8888 c888 cc88 ccc8 cccc eccc eecc eeec eeee feee ffee fffe".split()
VT16 = "0 1000 3000 7000 f000 f100 f300 f700 ff00 ff10 ff30 ff70 fff0 fff1 fff3 fff7".split()


@pytest.mark.parametrize("n", [16, 64])
def test_n_rooks_and_cells(n):
    p = pattern(n)
    side = p.n
    assert sorted(p.x_rank) == list(range(n)) and sorted(p.y_rank) == list(range(n))
    pos = gm.sample_positions(n)
    assert pos.shape == (n, 2) and pos.dtype == np.float64
    for b in range(n):
        r, c = divmod(b, side)
        # Each sample stays inside its own cell of the grid.
        assert c / side <= pos[b, 0] < (c + 1) / side and r / side <= pos[b, 1] < (r + 1) / side


def test_16_sample_positions_from_design():
    pos = gm.sample_positions(16)
    assert pos[0].tolist() == [0.5 / 16, 3.5 / 16]  # bit 0: X = 0, Y = 3
    assert pos[15].tolist() == [15.5 / 16, 12.5 / 16]  # bit 15: X = 15, Y = 12


def test_rotation_angle_is_atan_quarter():
    pos = gm.sample_positions(16)
    v = pos[1] - pos[0]  # neighbouring cells in a row
    assert np.degrees(np.arctan2(-v[1], v[0])) == pytest.approx(np.degrees(np.arctan(1 / 4)))


def test_shift_tables_match_design_literals():
    p = pattern(16)
    assert [format(int(m), "x") for m in p.ht] == HT16
    assert [format(int(m), "x") for m in p.vt] == VT16


@pytest.mark.parametrize("n", [16, 64])
def test_sub_scanline_tables(n):
    p = pattern(n)
    for j in range(n):
        b = int(p.sub_index[j])
        assert p.y_rank[b] == j and int(p.sub_bit[j]) == 1 << b
        assert p.sub_xoff[j] == (p.x_rank[b] + 0.5) / n


def test_window_formula_against_brute_force_for_all_offsets():
    """coverage x 16 of the shifted window equals popcount over the four texels with HT/VT, all 256 (h, v)."""
    p = pattern(16)
    rng = np.random.default_rng(1)
    pos = p.positions
    full = 0xFFFF
    for h in range(16):
        for v in range(16):
            tl, tr, bl, br = (int(x) for x in rng.integers(0, 1 << 16, 4))
            texels = {(0, 0): tl, (1, 0): tr, (0, 1): bl, (1, 1): br}
            # Brute force: the window [1 - f, 2 - f) x [1 - g, 2 - g) in a 2x2 texel block, f = h/16, g = v/16.
            f, g = h / 16, v / 16
            count = 0
            for (tx, ty), m in texels.items():
                for b in range(16):
                    sx, sy = tx + pos[b, 0], ty + pos[b, 1]
                    if 1 - f <= sx < 2 - f and 1 - g <= sy < 2 - g and m >> b & 1:
                        count += 1
            H, V = int(p.ht[h]), int(p.vt[v])
            formula = (
                bin(tl & H & V).count("1")
                + bin(tr & ~H & full & V).count("1")
                + bin(bl & H & ~V & full).count("1")
                + bin(br & ~H & ~V & full).count("1")
            )
            assert formula == count, (h, v)


def test_bad_sample_count():
    with pytest.raises(ValueError, match="samples: got 8, expected one of 16, 64"):
        gm.sample_positions(8)
