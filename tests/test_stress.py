"""Numerical stress: huge and far-off coordinates, tiny and degenerate triangles, slivers, ties, invariance."""

import threading
import time

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from glyphmask.samples import pattern
from glyphmask.scene import SceneError, Stats, render_scene, triangle_masks
from naive import inside_triangle_samples, triangle_sample_counts, unpack_masks

W, H = 24, 16
MODES = ("table", "exact")


def masks(tri, w=W, h=H, **kw):
    return triangle_masks(tri, w, h, **kw)


def timed(fn, *args, **kw):
    fn(*args, **kw)  # compile / warm
    t = time.perf_counter()
    out = fn(*args, **kw)
    return out, time.perf_counter() - t


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("big", [1e9, 1e15, 1e30])
def test_huge_coordinates_are_fast_and_clip_correctly(mode, big):
    full, dt = timed(masks, [(-big, -big), (big, -big), (0.0, big)], 1024, 1024, edge_masks=mode)
    assert np.all(full == 0xFFFF) and dt < 0.25
    off, dt = timed(masks, [(big / 2, big / 2), (big, big / 2), (big / 2, big)], 1024, 1024, edge_masks=mode)
    assert not off.any() and dt < 0.25
    # an edge with both ends far away crossing the canvas: the line y = x / 2 + 3 (no sample lies on it)
    # (at 1e30 the + 3 is below the coordinates' ulp, so the line is y = x / 2; no sample lies on either)
    c = 3.0 if big <= 1e15 else 0.0
    far = masks([(-big, -big / 2 + c), (big, big / 2 + c), (-big, big)], edge_masks=mode)
    near = masks([(-100, -50 + c), (100, 50 + c), (-100, 100)], edge_masks=mode)
    np.testing.assert_array_equal(far, near)


@pytest.mark.parametrize("mode", MODES)
def test_one_far_vertex_is_exact_at_the_near_ones(mode):
    p = pattern(16).positions
    v = np.array([5.0, 5.0]) + p[3]  # a vertex exactly on sample 3 of pixel (5, 5)
    tris = [
        (v, (1e15, 3e14), (1e15, -1e15)),
        (v, (1e15, -1e15), (-1e15, -1e15)),
        (v, (-1e15, -1e15), (-1e15, 1e15)),
        (v, (-1e15, 1e15), (1e15, 3e14)),
    ]
    c = sum(unpack_masks(masks(t, edge_masks=mode), 16).astype(int) for t in tris)
    assert c.min() == 1 and c.max() == 1


@pytest.mark.parametrize(
    "tri",
    [
        [(3.1, 4.2), (3.1 + 1e-5, 4.2), (3.1, 4.2 + 2e-4)],  # area 1e-9
        [(1.0, 1.0), (5.0, 5.0), (9.0, 9.0)],  # collinear
        [(2.5, 7.5), (2.5, 7.5), (20.0, 1.0)],  # repeated vertex
        [(4.0, 4.0), (4.0, 4.0), (4.0, 4.0)],  # a point
        [(-1e15, 3.0), (1e15, 3.0), (0.0, 3.0)],  # a collinear line across the canvas
    ],
)
def test_tiny_and_degenerate_triangles_cover_nothing(tri):
    for mode in MODES:
        for n in (16, 64):
            assert not masks(tri, samples=n, edge_masks=mode).any()


def test_tiny_triangle_on_a_sample_takes_at_most_that_sample():
    x, y = pattern(16).positions[9] + 7
    got = masks([(x, y), (x + 1e-3, y), (x, y + 1e-3)])  # snapped to a point: nothing
    assert not got.any()
    got = masks([(x, y), (x + 1 / 64, y), (x, y + 1 / 64)])  # contains its corner: the sample on it
    assert np.bitwise_count(got).sum() == 1 and int(got[7, 7]) == 1 << 9


@settings(max_examples=40, deadline=None)
@given(
    x=st.floats(-2, 26),
    y=st.floats(-2, 18),
    dx=st.floats(-30, 30),
    dy=st.floats(-1e-6, 1e-6),
    mode=st.sampled_from(MODES),
)
def test_near_parallel_edges(x, y, dx, dy, mode):
    # a thin wedge: two edges from one vertex at almost the same angle, and its complement in a quad split
    tri = [(x, y), (x + 1000, y + dx), (x + 1000, y + dx + dy)]
    got = unpack_masks(masks(tri, edge_masks=mode), 16)
    np.testing.assert_array_equal(got, inside_triangle_samples(tri, W, H, 16))


grid = st.one_of(
    st.integers(-4 * 32, 28 * 32).map(lambda k: k / 32),  # sample points (16)
    st.integers(-4 * 128, 28 * 128).map(lambda k: k / 128),  # sample points (64)
    st.integers(-4, 28).map(float),
)  # pixel corners


@settings(max_examples=40, deadline=None)
@given(
    centre=st.tuples(grid, grid),
    ring=st.lists(st.tuples(grid, grid), min_size=3, max_size=7, unique=True),
    samples=st.sampled_from([16, 64]),
    mode=st.sampled_from(MODES),
)
def test_vertices_on_sample_points_and_corners(centre, ring, samples, mode):
    # a fan around a vertex on the lattice, in ring order; compare with the exact twin sample by sample
    c = np.array(centre)
    pts = sorted(ring, key=lambda p: np.arctan2(p[1] - c[1], p[0] - c[0]))
    fan = [(centre, pts[i], pts[(i + 1) % len(pts)]) for i in range(len(pts))]
    got = sum(unpack_masks(masks(t, samples=samples, edge_masks=mode), samples).astype(int) for t in fan)
    np.testing.assert_array_equal(got, triangle_sample_counts(fan, W, H, samples))


@pytest.mark.parametrize("mode", MODES)
def test_million_pixel_slivers(mode):
    slivers = [
        [(-5e5, 7.3), (5e5, 8.1), (-5e5, 7.35)],
        [(0.2, -5e5), (0.21, 5e5), (0.8, 5e5)],
        [(-5e5, -5e5), (5e5, 5e5 + 0.3), (5e5, 5e5 + 0.31)],
    ]
    for tri in slivers:
        got, dt = timed(masks, tri, edge_masks=mode)
        np.testing.assert_array_equal(unpack_masks(got, 16), inside_triangle_samples(tri, W, H, 16))
        assert dt < 0.1


def random_scene(rng, n, w, h, shift=(0, 0)):
    items = []
    for _ in range(n):
        c = rng.uniform(-4, max(w, h) + 4, 2)
        pts = (c + rng.normal(0, 6, (3, 2)) + shift).round(5).tolist()
        col = "#{:02x}{:02x}{:02x}{:02x}".format(*rng.integers(0, 256, 4))
        items.append({"type": "triangle", "points": pts, "color": col})
    return items


@settings(max_examples=15, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    tx=st.integers(0, 40),
    ty=st.integers(0, 40),
    comp=st.sampled_from(["source-over", "samples"]),
    mode=st.sampled_from(MODES),
)
def test_integer_translation_invariance(seed, tx, ty, comp, mode):
    rng = np.random.default_rng(seed)
    base = random_scene(rng, 12, W, H)
    moved = [dict(it, points=[[x + tx, y + ty] for x, y in it["points"]]) for it in base]
    a = render_scene({"width": W, "height": H, "items": base, "compositing": comp, "edge_masks": mode}).array
    b = render_scene({"width": W + tx, "height": H + ty, "items": moved, "compositing": comp, "edge_masks": mode}).array
    np.testing.assert_array_equal(b[ty:, tx:], a)


@pytest.mark.parametrize(
    "value, shown", [(float("nan"), "NaN"), (float("inf"), "Infinity"), (float("-inf"), "-Infinity")]
)
def test_nan_and_inf_are_rejected_with_the_message(value, shown):
    for item, where in [
        ({"type": "triangle", "points": [[0, 0], [1.0, value], [2, 2]]}, "items[0].points[1]"),
        (
            {"type": "mesh", "vertices": [[0, 0], [1.0, value], [2, 2]], "triangles": [[0, 1, 2]]},
            "items[0].vertices[1]",
        ),
        ({"type": "polyline", "points": [[0, 0], [1.0, value]]}, "items[0].points[1]"),
        ({"type": "line", "from": [value, 1.0], "to": [2, 2]}, "items[0].from"),
    ]:
        with pytest.raises(SceneError) as e:
            render_scene({"width": 8, "height": 8, "items": [item]})
        want = f"[1.0, {shown}]" if not where.endswith("from") else f"[{shown}, 1.0]"
        assert str(e.value) == f"{where}: got {want}, expected two finite numbers"
    with pytest.raises(SceneError, match=rf"items\[0\]\.width: got {shown}, expected a finite number"):
        render_scene(
            {"width": 8, "height": 8, "items": [{"type": "line", "from": [0, 0], "to": [1, 1], "width": value}]}
        )


def test_deterministic_across_runs_and_threads():
    rng = np.random.default_rng(5)
    sc = {"width": 96, "height": 64, "items": random_scene(rng, 300, 96, 64), "compositing": "samples"}
    ref = render_scene(sc).to_png()
    results = []
    threads = [threading.Thread(target=lambda: results.append(render_scene(sc).to_png())) for _ in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert results == [ref] * 3 and render_scene(sc).to_png() == ref


def test_stats_show_skipping_on_a_sparse_canvas():
    st_ = Stats()
    items = [
        {"type": "triangle", "points": [[10, 10], [14, 10], [10, 14]]},
        {"type": "triangle", "points": [[1e15, 1e15], [2e15, 1e15], [1e15, 2e15]]},
    ]
    render_scene({"width": 4096, "height": 4096, "items": items}, stats=st_)
    assert st_.tiles_total == 65536 and st_.tiles_visited == 1 and st_.prims_empty == 1
