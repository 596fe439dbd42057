"""Half-plane masks: the twin comparison, table vs exact, and watertightness on fans, grids, meshes, slivers."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from glyphmask.kernels.halfplane import build_table
from glyphmask.samples import pattern
from glyphmask.scene import Stats, polygon_masks, triangle_masks
from naive import inside_triangle_samples, triangle_sample_counts, unpack_masks

W, H = 20, 16
MODES = ("table", "exact")

# free floats, values on the 1/32 grid (sample points of the 16-sample pattern),
# and on the 1/2 grid (pixel corners and centres)
coord = st.one_of(
    st.floats(-4, 24, allow_nan=False),
    st.integers(-4 * 32, 24 * 32).map(lambda k: k / 32),
    st.integers(-8, 48).map(lambda k: k / 2),
)
triangle = st.tuples(*[st.tuples(coord, coord)] * 3)


def counts(tris, w, h, samples, mode, **kw):
    """How many of the triangles claim each sample, from the kernel's masks."""
    out = np.zeros((h, w, samples), np.int64)
    for t in tris:
        out += unpack_masks(triangle_masks(t, w, h, samples=samples, edge_masks=mode, **kw), samples)
    return out


def test_picture_of_a_right_triangle():
    # popcounts of the triangle (0,0) (4,0) (0,4): full below the diagonal, half on it
    got = np.bitwise_count(triangle_masks([(0, 0), (4, 0), (0, 4)], 4, 4)).tolist()
    assert got == [[16, 16, 16, 8], [16, 16, 8, 0], [16, 8, 0, 0], [8, 0, 0, 0]]


def test_sample_on_an_edge_belongs_to_its_right_and_below():
    p = pattern(16)
    b = 5
    x, y = p.positions[b]
    # vertical edge through sample b: the sample is claimed by the shape on its right only
    right = triangle_masks([(x, -10), (x + 10, 10), (x, 30)], 1, 1)
    left = triangle_masks([(x, -10), (x, 30), (x - 10, 10)], 1, 1)
    assert int(right[0, 0]) >> b & 1 and not int(left[0, 0]) >> b & 1
    below = triangle_masks([(-10, y), (10, y), (0, y + 10)], 1, 1)
    above = triangle_masks([(-10, y), (0, y - 10), (10, y)], 1, 1)
    assert int(below[0, 0]) >> b & 1 and not int(above[0, 0]) >> b & 1


@settings(max_examples=60, deadline=None)
@given(tri=triangle, samples=st.sampled_from([16, 64]), mode=st.sampled_from(MODES))
def test_triangle_equals_exact_twin(tri, samples, mode):
    got = unpack_masks(triangle_masks(tri, W, H, samples=samples, edge_masks=mode), samples)
    np.testing.assert_array_equal(got, inside_triangle_samples(tri, W, H, samples))


@settings(max_examples=40, deadline=None)
@given(
    polys=st.lists(st.lists(st.tuples(coord, coord), min_size=3, max_size=3), min_size=1, max_size=4),
    samples=st.sampled_from([16, 64]),
    tile=st.sampled_from([4, 16, 64]),
)
def test_table_exact_and_untiled_agree_bit_for_bit(polys, samples, tile):
    ref = polygon_masks(polys, W, H, samples=samples, edge_masks="exact", tiling=False)
    for mode in MODES:
        np.testing.assert_array_equal(polygon_masks(polys, W, H, samples=samples, edge_masks=mode, tile=tile), ref)


def test_quad_is_the_union_of_its_two_triangles():
    q = [(1.3, 2.1), (15.7, 0.4), (18.2, 13.9), (2.2, 12.6)]
    got = unpack_masks(polygon_masks([q], W, H), 16)
    want = inside_triangle_samples([q[0], q[1], q[2]], W, H) | inside_triangle_samples([q[0], q[2], q[3]], W, H)
    np.testing.assert_array_equal(got, want)


@pytest.mark.parametrize("samples", [16, 64])
def test_table_cells_are_sound(samples):
    """Certain and ambiguous masks are disjoint, and every (phi, d) in a cell agrees with the certain bits."""
    p = pattern(samples)
    A, D = 32, 32
    table, R, inv_dd = build_table(p.positions, p.dtype, A, D)
    assert not np.any(table[..., 0] & table[..., 1])
    rng = np.random.default_rng(0)
    o = p.positions - 0.5
    for _ in range(2000):
        k, j = rng.integers(A), rng.integers(D)
        phi = (k + rng.random()) * math.pi / A
        d = -R + (j + rng.random()) / inv_dd
        g = d - math.sin(phi) * o[:, 0] + math.cos(phi) * o[:, 1]
        inside = int(sum(1 << b for b in range(samples) if g[b] > 0))
        certain, amb = int(table[k, j, 0]), int(table[k, j, 1])
        assert inside & ~amb == certain & ~amb == certain


# -- watertightness: every sample of the union in exactly one triangle ---------


def grid_mesh(nx, ny, x0, y0, x1, y1, jitter, rng):
    xs, ys = np.linspace(x0, x1, nx + 1), np.linspace(y0, y1, ny + 1)
    V = np.stack(np.meshgrid(xs, ys), -1).reshape(-1, 2)
    inner = (V[:, 0] > x0) & (V[:, 0] < x1) & (V[:, 1] > y0) & (V[:, 1] < y1)
    V[inner] += rng.uniform(-jitter, jitter, (inner.sum(), 2))
    tris = []
    for j in range(ny):
        for i in range(nx):
            a = j * (nx + 1) + i
            b, c, d = a + 1, a + nx + 1, a + nx + 2
            tris += [(a, b, d), (a, d, c)] if rng.random() < 0.5 else [(a, b, c), (b, d, c)]
    return V[np.array(tris)]


def split_mesh(n, rng, box=(-3.0, -3.0, W + 3.0, H + 3.0), sliver=0.3):
    """Random triangulation by repeated 1 -> 3 splits at interior points, some almost on an edge (slivers)."""
    x0, y0, x1, y1 = box
    tris = [np.array([(x0, y0), (x1, y0), (x1, y1)]), np.array([(x0, y0), (x1, y1), (x0, y1)])]
    for _ in range(n):
        t = tris.pop(rng.integers(len(tris)))
        w = rng.dirichlet([1, 1, 1])
        if rng.random() < sliver:
            w = np.array([0.5, 0.5 - 1e-6, 1e-6])[rng.permutation(3)]
        p = w @ t
        tris += [np.array([t[0], t[1], p]), np.array([t[1], t[2], p]), np.array([t[2], t[0], p])]
    return tris


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("samples", [16, 64])
def test_grids_cover_every_sample_once(mode, samples):
    rng = np.random.default_rng(1)
    for tris in (
        grid_mesh(5, 4, -1, -1, W + 1, H + 1, 0.0, rng),  # straight grid, vertices on pixel corners
        grid_mesh(7, 6, -2, -2, W + 2, H + 2, 1.2, rng),
    ):
        c = counts(tris, W, H, samples, mode)
        assert c.min() == 1 and c.max() == 1


@pytest.mark.parametrize("mode", MODES)
def test_random_split_meshes_with_slivers_cover_every_sample_once(mode):
    rng = np.random.default_rng(2)
    tris = split_mesh(40, rng)
    c = counts(tris, W, H, 16, mode)
    assert c.min() == 1 and c.max() == 1


@pytest.mark.parametrize("mode", MODES)
def test_fans_around_sample_points_and_pixel_corners(mode):
    rng = np.random.default_rng(3)
    p = pattern(16).positions
    for centre in (np.array([9.0, 7.0]) + p[6], np.array([9.0, 7.0]), np.array([9.5, 7.5])):
        for k in (3, 5, 12):
            ang = np.sort(rng.uniform(0, 2 * np.pi, k))
            ang[0] = 0.0  # one axis-aligned spoke: a horizontal edge through the centre
            ring = centre + 1000 * np.stack([np.cos(ang), np.sin(ang)], 1)
            fan = [(centre, ring[i], ring[(i + 1) % k]) for i in range(k)]
            c = counts(fan, W, H, 16, mode)
            np.testing.assert_array_equal(c, triangle_sample_counts(fan, W, H, 16))
            gaps = np.diff(np.concatenate([ang, [ang[0] + 2 * np.pi]]))
            if gaps.max() < np.pi:  # a fan (no triangle wider than a half turn) never overlaps itself
                assert c.max() == 1
            if gaps.max() < 0.9 * np.pi:  # ... and this one surrounds its centre and the canvas
                assert c.min() == 1


@pytest.mark.parametrize("mode", MODES)
def test_extreme_slopes_split_exactly(mode):
    # pairs sharing near-horizontal, near-vertical and 1e6:1 edges
    for a, b in [
        ((-5.0, 7.3), (25.0, 7.3 + 1e-9)),
        ((9.7, -5.0), (9.7 + 1e-9, 21.0)),
        ((-1e6, 3.0), (1e6, 9.0)),
        ((4.03125, -1e6), (4.0625, 1e6)),
    ]:
        a, b = np.array(a), np.array(b)
        n = np.array([-(b - a)[1], (b - a)[0]])
        n = n / np.hypot(*n) * 1e3
        mid = (a + b) / 2
        tris = [(a, b, mid + n), (a, b, mid - n)]
        c = counts(tris, W, H, 16, mode)
        assert c.max() == 1
        np.testing.assert_array_equal(c, triangle_sample_counts(tris, W, H, 16))


def test_tile_culling_is_visible_in_stats():
    st_on, st_off = Stats(), Stats()
    big = [(-50, -50), (100, 0), (0, 100)]
    a = triangle_masks(big, 64, 64, stats=st_on)
    b = triangle_masks(big, 64, 64, stats=st_off, tiling=False)
    np.testing.assert_array_equal(a, b)
    assert st_on.entries_full > 0 and st_on.pixels_full > st_on.pixels_evaluated
    assert st_off.pixels_full == 0 and st_off.pixels_evaluated == 64 * 64
    small = Stats()
    triangle_masks([(3, 3), (5, 3), (3, 5)], 256, 256, stats=small)
    assert small.tiles_visited == 1 and small.tiles_total == 256


# -- discs (round caps and joins) and far coordinates ---------------------------------------

disc = st.tuples(
    st.floats(-6, 26, allow_nan=False),
    st.floats(-6, 22, allow_nan=False),
    st.one_of(st.floats(0.01, 3.0), st.floats(3.0, 40.0), st.integers(1, 64).map(lambda k: k / 8)),
)


@settings(max_examples=60, deadline=None)
@given(disc, st.sampled_from([16, 64]), st.booleans())
def test_disc_masks_match_the_per_sample_twin(d, samples, tiling):
    from glyphmask.scene import snap
    from naive import disc_samples, masks_from_inside

    cx, cy, r = snap(np.array(d)).tolist()
    got = polygon_masks([], W, H, discs=[d], samples=samples, tiling=tiling)
    want = masks_from_inside(disc_samples(cx, cy, r, W, H, samples)).astype(got.dtype)
    np.testing.assert_array_equal(got, want)


@pytest.mark.parametrize("samples", [16, 64])
@pytest.mark.parametrize("mode", MODES)
def test_far_coordinates_give_the_right_pixels(samples, mode):
    full = (1 << samples) - 1
    # a band from y = -1e18 to 1e18, x in [-5, 3.5): columns 0..2 full, column 3 half, the rest empty
    band = polygon_masks([[(-5, -1e18), (3.5, -1e18), (3.5, 1e18), (-5, 1e18)]], 8, 6, samples=samples, edge_masks=mode)
    assert (band[:, :3] == full).all() and (band[:, 4:] == 0).all()
    assert {int(m).bit_count() for m in band[:, 3]} == {samples // 2}
    # a triangle with vertices at +-1e30 fills the canvas; one with a far edge at y = 2.5 fills rows 0..1
    big = polygon_masks([[(-1e30, -1e30), (1e30, -1e30), (0, 1e30)]], 8, 6, samples=samples, edge_masks=mode)
    assert (big == full).all()
    half = polygon_masks([[(1e30, 2.5), (-1e30, 2.5), (-1e30, -1e29)]], 8, 6, samples=samples, edge_masks=mode)
    assert (half[:2] == full).all() and (half[3:] == 0).all()
    assert {int(m).bit_count() for m in half[2]} == {samples // 2}
    # a disc of radius 1e15 whose edge crosses the canvas at x = 4: the left half is inside
    d = polygon_masks([], 8, 6, discs=[(4.0 - 1e15, 3.0, 1e15)], samples=samples, edge_masks=mode)
    assert (d[:, :3] == full).all() and (d[:, 5:] == 0).all()


@pytest.mark.parametrize(
    "disc, field",
    [
        ((1.0, 2.0), "discs[0]"),  # not three numbers
        ((float("nan"), 2.0, 1.0), "discs[0]"),  # NaN centre
        ((1.0, 2.0, -1.0), "discs[0][2]"),  # negative radius
        ((1e308, 2.0, 1.0), "discs[0]"),  # beyond the scene coordinate limit
        ((1.0, 2.0, 1e308), "discs[0][2]"),
    ],
)
def test_bad_discs_name_the_field(disc, field):
    from glyphmask.scene import SceneError

    with pytest.raises(SceneError) as e:
        polygon_masks([], 8, 6, discs=[disc])
    assert str(e.value).startswith(field)
