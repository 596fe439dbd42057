"""The two routes to masks agree: half-plane triangles and the edge-flag fill, bit for bit.

Both follow the same sample contract and tie rule (a sample on an edge belongs to the shape on its
right, one on a horizontal edge to the shape below), so a triangle must get the same mask from
either, for snapped vertices, in both edge-mask modes and both sample counts.
"""

import numpy as np
from hypothesis import given, settings, strategies as st

from glyphmask import fill_masks
from glyphmask.scene import triangle_masks

W = H = 12
SNAP = 256  # config.VERTEX_SNAP_BITS = 8: scene vertices are multiples of 1/256 px

# Coordinates on the 1/256 grid, some outside the canvas, many on sample rows/columns (k + 0.5)/16.
coord = st.one_of(st.integers(-4 * SNAP, (W + 4) * SNAP).map(lambda k: k / SNAP),
                  st.integers(-8, 16 * W + 8).map(lambda k: (k + 0.5) / 16),
                  st.integers(-2, W + 2).map(float))
point = st.tuples(coord, coord)


@settings(max_examples=300, deadline=None)
@given(st.tuples(point, point, point), st.sampled_from([16, 64]), st.sampled_from(["exact", "table"]))
def test_halfplane_triangle_equals_fill(tri, samples, mode):
    (ax, ay), (bx, by), (cx, cy) = tri
    if (bx - ax) * (cy - ay) - (by - ay) * (cx - ax) == 0:
        return  # degenerate: no samples either way (checked below for one case)
    hp = triangle_masks(list(tri), W, H, samples=samples, edge_masks=mode)
    ef = fill_masks([np.array(tri, dtype=np.float64)], W, H, samples=samples)
    assert hp.dtype == ef.dtype
    assert np.array_equal(hp, ef), (tri, samples, mode)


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
