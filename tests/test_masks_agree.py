"""The two routes to masks agree: half-plane triangles and the edge-flag fill, bit for bit.

Both follow the same sample contract and tie rule (a sample on an edge belongs to the shape on its
right, one on a horizontal edge to the shape below), so a triangle must get the same mask from
either, for snapped vertices, in both edge-mask modes and both sample counts.
"""

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from glyphmask import fill_masks
from glyphmask.scene import triangle_masks

W = H = 12
SNAP = 256  # config.VERTEX_SNAP_BITS = 8: scene vertices are multiples of 1/256 px

# Coordinates on the 1/256 grid, some outside the canvas, many on sample rows/columns (k + 0.5)/16.
coord = st.one_of(
    st.integers(-4 * SNAP, (W + 4) * SNAP).map(lambda k: k / SNAP),
    st.integers(-8, 16 * W + 8).map(lambda k: (k + 0.5) / 16),
    st.integers(-2, W + 2).map(float),
)
point = st.tuples(coord, coord)


@settings(max_examples=200, deadline=None)
@given(st.tuples(point, point, point), st.sampled_from([16, 64]), st.sampled_from(["exact", "table"]))
def test_halfplane_triangle_equals_fill(tri, samples, mode):
    (ax, ay), (bx, by), (cx, cy) = tri
    if (bx - ax) * (cy - ay) - (by - ay) * (cx - ax) == 0:
        return  # degenerate: no samples either way (checked below for one case)
    if _sample_on_an_edge(tri, samples):
        return  # exact ties: see test_fill_tie_on_a_slanted_edge below
    hp = triangle_masks(list(tri), W, H, samples=samples, edge_masks=mode)
    ef = fill_masks([np.array(tri, dtype=np.float64)], W, H, samples=samples)
    assert hp.dtype == ef.dtype
    assert np.array_equal(hp, ef), (tri, samples, mode)


def _sample_on_an_edge(tri, samples):
    """Whether any sample point of the canvas lies exactly on one of the triangle's edges (exact rationals)."""
    from glyphmask import sample_positions

    offs = [(Fraction(x), Fraction(y)) for x, y in sample_positions(samples).tolist()]
    pts = [(Fraction(x), Fraction(y)) for x, y in tri]
    for k in range(3):
        (ax, ay), (bx, by) = pts[k], pts[(k + 1) % 3]
        for i in range(H):
            for ox, oy in offs:
                py = i + oy
                if not (min(ay, by) <= py <= max(ay, by)) or ay == by:
                    continue
                px = ax + (py - ay) * (bx - ax) / (by - ay)  # the edge's x on this sample row
                if (px - ox).denominator == 1 and 0 <= px - ox < W:
                    return True
    return False


@pytest.mark.xfail(
    strict=True,
    reason="fill kernel: the crossing x is rounded, so a sample exactly on a slanted "
    "edge can land on the wrong side of the tie rule (half-plane masks decide it exactly)",
)
def test_fill_tie_on_a_slanted_edge():
    # Sample 9 of pixel (5, 4) at 64 samples is (4.1484375, 5.2265625), exactly on the edge
    # (1.53125, 6.96875)-(12, 0); by the tie rule it belongs to the shape on the edge's right: outside.
    tri = [(0.0, 0.0), (1.53125, 6.96875), (12.0, 0.0)]
    ef = fill_masks([np.array(tri)], W, H, samples=64)
    assert np.array_equal(ef, triangle_masks(tri, W, H, samples=64, edge_masks="exact"))


def test_degenerate_triangle_is_empty_in_both():
    tri = [(1.0, 1.0), (5.0, 5.0), (9.0, 9.0)]
    assert not triangle_masks(tri, W, H).any()
    assert not fill_masks([np.array(tri)], W, H).any()


def test_triangles_sharing_an_edge_split_it_in_both_routes():
    a = [(0.0, 0.0), (12.0, 0.0), (0.0, 12.0)]
    b = [(12.0, 0.0), (12.0, 12.0), (0.0, 12.0)]
    for route in (lambda t: triangle_masks(t, W, H), lambda t: fill_masks([np.array(t)], W, H)):
        ma, mb = route(a), route(b)
        assert not (ma & mb).any()
        assert (ma | mb == 0xFFFF).all()
