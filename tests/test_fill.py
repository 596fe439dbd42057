"""Edge-flag fill kernels against the per-sample winding-number twin, bit for bit."""

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import glyphmask as gm
from glyphmask.flatten import flatten
from naive import inside_samples, masks_from_inside

W, H = 24, 20

# Coordinates: free floats, and values on the 1/64 grid so that vertices and
# edges land exactly on sample points and pixel corners (the tie rule).
coord_x = st.one_of(st.floats(-6, W + 6, allow_nan=False), st.integers(-6 * 64, (W + 6) * 64).map(lambda k: k / 64))
coord_y = st.one_of(st.floats(-6, H + 6, allow_nan=False), st.integers(-6 * 64, (H + 6) * 64).map(lambda k: k / 64))
point = st.tuples(coord_x, coord_y)
polygon = st.lists(point, min_size=3, max_size=9)
polygons = st.lists(polygon, min_size=1, max_size=4)


def expected(path, samples, rule, w=W, h=H):
    return masks_from_inside(inside_samples(flatten(path), w, h, samples, rule))


@settings(max_examples=150, deadline=None)
@given(polys=polygons, rule=st.sampled_from(["nonzero", "evenodd"]), samples=st.sampled_from([16, 64]))
def test_fill_masks_equals_winding_twin(polys, rule, samples):
    path = gm.Path.from_polygons(polys)
    got = gm.fill_masks(path, W, H, fill_rule=rule, samples=samples)
    np.testing.assert_array_equal(got, expected(path, samples, rule))


def star(cx, cy, r, n=5, step=2):
    return [
        (cx + r * math.sin(2 * math.pi * k * step / n), cy - r * math.cos(2 * math.pi * k * step / n)) for k in range(n)
    ]


@pytest.mark.parametrize("samples", [16, 64])
@pytest.mark.parametrize("rule", ["nonzero", "evenodd"])
@pytest.mark.parametrize(
    "name,polys",
    [
        ("star", [star(12, 10, 9)]),
        ("star7", [star(12, 10, 11, 7, 3)]),
        ("square_with_hole", [[(2, 2), (20, 2), (20, 18), (2, 18)], [(6, 6), (6, 14), (16, 14), (16, 6)]]),
        ("same_direction_nested", [[(2, 2), (20, 2), (20, 18), (2, 18)], [(6, 6), (16, 6), (16, 14), (6, 14)]]),
        ("same_direction_overlap", [[(1, 1), (15, 1), (15, 15), (1, 15)], [(8, 5), (23, 5), (23, 19), (8, 19)]]),
        ("crossing_every_edge", [[(-5, -3), (30, -2), (29, 25), (-4, 24)], [(12, -8), (30, 10), (12, 28), (-8, 10)]]),
    ],
)
def test_fill_fixed_shapes(name, polys, rule, samples):
    path = gm.Path.from_polygons(polys)
    np.testing.assert_array_equal(
        gm.fill_masks(path, W, H, fill_rule=rule, samples=samples), expected(path, samples, rule)
    )


def test_nonzero_differs_from_evenodd_where_it_should():
    outer = [(2, 2), (20, 2), (20, 18), (2, 18)]
    inner_same = [(6, 6), (16, 6), (16, 14), (6, 14)]
    nz = gm.fill_masks([outer, inner_same], W, H, fill_rule="nonzero")
    eo = gm.fill_masks([outer, inner_same], W, H, fill_rule="evenodd")
    assert nz[10, 10] == 0xFFFF and eo[10, 10] == 0


@pytest.mark.parametrize("samples,levels", [(16, 17), (64, 65)])
@pytest.mark.parametrize("axis", ["vertical", "horizontal"])
def test_swept_edge_gives_every_level(samples, levels, axis):
    seen = set()
    for k in range(65):
        e = 1 + k / 64
        sq = [(0, 0), (e, 0), (e, 3), (0, 3)] if axis == "vertical" else [(0, 0), (3, 0), (3, e), (0, e)]
        cov = gm.coverage(gm.fill_masks([sq], 3, 3, samples=samples))
        seen.add(float(cov[1, 1] if axis == "horizontal" else cov[1, 1]))
    assert len(seen) == levels


@pytest.mark.parametrize("samples", [16, 64])
def test_integer_translation_moves_masks_exactly(samples):
    poly = [(3.3, 2.1), (15.7, 4.2), (9.1, 13.9), (2.2, 9.5)]
    base = gm.fill_masks([poly], 32, 32, samples=samples)
    moved = gm.fill_masks([[(x + 5, y + 7) for x, y in poly]], 32, 32, samples=samples)
    np.testing.assert_array_equal(moved[7:, 5:], base[:-7, :-5])
    via_transform = gm.fill_masks([poly], 32, 32, samples=samples, transform=(1, 0, 0, 1, 5, 7))
    np.testing.assert_array_equal(via_transform, moved)


def test_shared_edge_never_claimed_twice_and_leaves_no_gap():
    # Two polygons share a slanted edge whose vertices sit on sample points.
    a = [(1, 1), (11 + 7 / 16, 2 + 3 / 16), (4 + 5 / 16, 15 + 1 / 16)]
    b = [(11 + 7 / 16, 2 + 3 / 16), (18, 12), (4 + 5 / 16, 15 + 1 / 16)]
    ma, mb = gm.fill_masks([a], W, H), gm.fill_masks([b], W, H)
    union = gm.fill_masks([[a[0], a[1], b[1], a[2]]], W, H)  # the quadrilateral a ∪ b
    assert not (ma & mb).any()
    np.testing.assert_array_equal(ma | mb, union)


def test_sample_exactly_on_vertical_edge_belongs_to_the_right_shape():
    x = 1 + 0.03125  # bit 0's sample x (rank 0) in column 1
    left = gm.fill_masks([[(0, 0), (x, 0), (x, 1), (0, 1)]], 3, 1)
    right = gm.fill_masks([[(x, 0), (3, 0), (3, 1), (x, 1)]], 3, 1)
    assert right[0, 1] & 1 and not left[0, 1] & 1


def test_huge_coordinates_render_like_clipped_ones():
    far = [(-1e15, 5.5), (1e12, 6.25), (12.3, 18.7)]
    got = gm.fill_masks([far], W, H)
    np.testing.assert_array_equal(got, expected(gm.Path.from_polygons([far]), 16, "nonzero"))
    # A half-plane reaching 1e12 to the right is full on its rows.
    band = [(-1e12, 4), (1e12, 4), (1e12, 8), (-1e12, 8)]
    assert (gm.fill_masks([band], W, H)[4:8] == 0xFFFF).all()
    assert not gm.fill_masks([band], W, H)[:4].any()


def test_huge_polygon_is_fast():
    import time

    gm.fill_masks([[(0, 0), (1, 0), (0, 1)]], 8, 8)  # compile outside the timing
    t = time.perf_counter()
    gm.fill_masks([[(-1e15, -1e15), (1e15, -1e12), (3, 1e15)]], 256, 256)
    # Not a benchmark: it only guards against visiting 1e15 rows or columns.
    assert time.perf_counter() - t < 1.0


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -float("inf")])
def test_non_finite_points_rejected_with_the_point(bad):
    with pytest.raises(ValueError, match=r"got point 2 at .*expected finite coordinates"):
        gm.fill_masks([[(0, 0), (4, 0), (bad, 4)]], 8, 8)


def test_transform_overflow_rejected():
    with pytest.raises(ValueError, match="got point 1 mapped to"):
        gm.fill_masks([[(0, 0), (1e200, 0), (0, 1)]], 8, 8, transform=(1e200, 0, 0, 1, 0, 0))


def test_empty_and_degenerate_paths_give_zero_masks():
    assert not gm.fill_masks([], 5, 5).any()
    assert not gm.fill_masks("", 5, 5).any()
    assert not gm.fill_masks([[(1, 1), (3, 3), (4, 4)]], 5, 5).any()  # collinear
    assert not gm.fill_masks([[(1, 1), (1, 1), (1, 1)]], 5, 5).any()
    assert not gm.fill_masks([[(1, 2), (4, 2), (2, 2)]], 5, 5, samples=64).any()


def test_tiny_triangle_covers_at_most_one_sample():
    tri = [(2.5, 2.5), (2.5 + 1e-9, 2.5), (2.5, 2.5 + 1e-9)]
    assert int(np.bitwise_count(gm.fill_masks([tri], 5, 5)).sum()) <= 1


@pytest.mark.parametrize(
    "kwargs,match",
    [
        (dict(width=0, height=4), r"width: got 0, expected an integer in 1\.\.32768"),
        (dict(width=4, height=40000), r"height: got 40000"),
        (dict(width=4.5, height=4), r"width: got 4\.5"),
        (
            dict(width=4, height=4, fill_rule="winding"),
            r"fill_rule: got 'winding', expected one of 'nonzero', 'evenodd'",
        ),
        (dict(width=4, height=4, samples=32), r"samples: got 32, expected one of 16, 64"),
    ],
)
def test_bad_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        gm.fill_masks("M0 0 H1 V1 Z", **kwargs)


def test_fill_quality_argument():
    with pytest.raises(ValueError, match=r"quality: got 'mask32', expected one of 'mask16', 'mask64', 'area'"):
        gm.fill("M0 0 H1 V1 Z", 4, 4, quality="mask32")


def test_interior_pixels_are_full_masks_and_rows_outside_untouched():
    m = gm.fill_masks([[(2.3, 3.7), (40.2, 3.1), (38.8, 20.4), (3.1, 21.9)]], 48, 30, samples=64)
    assert (m[6:19, 5:37] == np.uint64(0xFFFFFFFFFFFFFFFF)).all()
    assert not m[:3].any() and not m[23:].any()


def test_batch_equals_single_calls():
    paths = ["M1 1 L9 2 L5 8 Z", "M0 0 H3 V3 H0 Z M1 1 V2 H2 V1 Z", "M2 0 Q 8 4 2 8 Z"]
    sizes = [(10, 9), (4, 4), (9, 9)]
    for rule in ("nonzero", "evenodd"):
        batch = gm.fill_batch(paths, sizes, fill_rule=rule)
        for p, (w, h), m in zip(paths, sizes, batch):
            np.testing.assert_array_equal(m, gm.fill_masks(p, w, h, fill_rule=rule))


def _packed(paths):
    ps = [gm.Path.from_svg(p) if isinstance(p, str) else gm.Path.from_polygons(p) for p in paths]
    verb_off = np.cumsum([0] + [p.verbs.size for p in ps])
    point_off = np.cumsum([0] + [len(p.points) for p in ps])
    return (
        np.concatenate([p.verbs for p in ps]),
        verb_off,
        np.concatenate([p.points for p in ps]).reshape(-1, 2),
        point_off,
    )


@pytest.mark.parametrize("samples", [16, 64])
@pytest.mark.parametrize("rule", ["nonzero", "evenodd"])
def test_fill_packed_equals_fill_batch(rule, samples):
    paths = ["M1 1 L9 2 L5 8 Z", "M0 0 H3 V3 H0 Z M1 1 V2 H2 V1 Z", "M2 0 Q 8 4 2 8 Z", "M1 1 C 9 0 0 9 8 8"]
    sizes = np.array([(10, 9), (4, 4), (9, 9), (10, 10)])
    mats = np.array([(1, 0, 0, 1, 0, 0), (1, 0.2, 0, 1, 0.25, 0), (-1, 0, 0, 1, 9, 0.5), (0.5, 0, 0, 0.7, 1, 1)], float)
    got = gm.raster.fill_packed(*_packed(paths), sizes, mats, fill_rule=rule, samples=samples)
    want = gm.fill_batch(paths, sizes.tolist(), transforms=mats.tolist(), fill_rule=rule, quality=f"mask{samples}")
    assert [m.dtype for m in got] == [np.dtype(np.uint16 if samples == 16 else np.uint64)] * 4
    for a, b in zip(got, want):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize(
    "change,match",
    [
        (
            lambda v, vo, p, po: (v[1:], vo - np.r_[0, 1, 1], p[1:], po - np.r_[0, 1, 1]),
            r"verbs: got path 0 starting with code 1, expected MOVE \(0\) first",
        ),
        (lambda v, vo, p, po: (np.r_[v[:-1], 7], vo, p, po), r"verbs: got int64 values .*expected codes 0\.\.4"),
        (
            lambda v, vo, p, po: (v, vo + np.r_[0, 0, 1], p, po),
            r"verb_off: got \[0, 4, 9\], expected non-decreasing offsets from 0 to 8",
        ),
        (lambda v, vo, p, po: (v, vo[::-1], p, po), r"verb_off: got \[8, 4, 0\], expected non-decreasing"),
        (lambda v, vo, p, po: (v, vo, p, po[:2]), r"point_off: got int64 shape \(2,\), expected 3 integer offsets"),
        (
            lambda v, vo, p, po: (v, vo, p[:-1], po - np.r_[0, 0, 1]),
            r"points: got 2 for path 1, expected the 3 points its verbs need",
        ),
        (lambda v, vo, p, po: (v, vo, p.ravel(), po), r"points: got shape \(12,\), expected \(P, 2\)"),
        (lambda v, vo, p, po: (v, vo.astype(float), p, po), r"verb_off: got float64"),
        (
            lambda v, vo, p, po: (v, vo, np.where(p == 3, np.inf, p), po),
            r"paths\[1\]: got point 2 at \(1\.0, inf\), expected finite coordinates",
        ),
    ],
)
def test_fill_packed_rejects_inconsistent_arrays(change, match):
    v, vo, p, po = _packed([[[(0, 0), (4, 0), (0, 4)]], [[(1, 1), (4, 1), (1, 3)]]])
    with pytest.raises(ValueError, match=match):
        gm.raster.fill_packed(*change(v.astype(np.int64), vo, p, po), [(5, 5), (5, 5)], None)


# -- the row kernels (fill_paths, through fill_batch) against today's kernels, bit for bit -------------

from glyphmask.flatten import flatten_batch  # noqa: E402
from glyphmask.kernels.fill import WIND_LIMIT, fill_evenodd, fill_nonzero  # noqa: E402
from glyphmask.samples import pattern  # noqa: E402

DEJAVU = Path(__file__).resolve().parent.parent / "glyphmask" / "fonts" / "DejaVuSans.ttf"


def reference_masks(paths, sizes, mats, rule, samples):
    """The edge-flag kernels kept as the reference: flatten_batch, then fill_nonzero / fill_evenodd."""
    v, vo, p, po = gm.raster._pack(paths)
    segs, seg_off = flatten_batch(v, vo, p, po, np.asarray(mats, np.float64))
    w = np.array([s[0] for s in sizes], np.int64)
    h = np.array([s[1] for s in sizes], np.int64)
    off = np.zeros(len(sizes) + 1, np.int64)
    off[1:] = np.cumsum(w * h)
    pat = pattern(samples)
    flat = np.zeros(off[-1], pat.dtype)
    (fill_nonzero if rule == "nonzero" else fill_evenodd)(segs, seg_off, h, w, off, flat, pat.sub_bit, pat.sub_xoff)
    return [flat[off[g] : off[g + 1]].reshape(h[g], w[g]) for g in range(len(sizes))]


def assert_same_as_reference(paths, sizes, mats):
    for rule in ("nonzero", "evenodd"):
        for samples in (16, 64):
            got = gm.fill_batch(paths, sizes, transforms=mats, fill_rule=rule, quality=f"mask{samples}")
            want = reference_masks(paths, sizes, mats, rule, samples)
            for g, (a, b) in enumerate(zip(got, want)):
                assert np.array_equal(a, b), f"path {g}, {rule}, {samples} samples: {np.argwhere(a != b)[:4]}"


@pytest.fixture(scope="module")
def dejavu_ascii():
    from fontTools.ttLib import TTFont

    font = TTFont(str(DEJAVU))
    gs, cmap = font.getGlyphSet(), font.getBestCmap()
    out = []
    for c in range(33, 127):
        pen = gm.PathPen(gs)
        gs[cmap[c]].draw(pen)
        out.append(pen.path)
    return out, font["head"].unitsPerEm


@pytest.mark.parametrize("size", [12, 16, 24, 48])
def test_row_kernels_equal_reference_on_dejavu_ascii(dejavu_ascii, size):
    paths, upem = dejavu_ascii
    s = size / upem
    sizes, mats = [], []
    for k, p in enumerate(paths):
        x0, y0, x1, y1 = p.bounds()
        ox, oy = (k % 8) / 8, (k % 5) / 5  # fractional pen positions too
        left, top = math.floor(x0 * s + ox) - 1, math.floor(-y1 * s + oy) - 1
        sizes.append((math.ceil(x1 * s + ox) + 1 - left, math.ceil(-y0 * s + oy) + 1 - top))
        mats.append((s, 0.0, 0.0, -s, ox - left, oy - top))
    assert_same_as_reference(paths, sizes, mats)


def test_row_kernels_equal_reference_on_random_self_intersecting_polygons():
    rng = np.random.default_rng(10)
    paths, sizes = [], []
    for _ in range(400):
        w, h = int(rng.integers(1, 40)), int(rng.integers(1, 40))
        polys = [
            rng.integers(-6 * 64, (max(w, h) + 6) * 64, (int(rng.integers(3, 14)), 2)) / 64
            for _ in range(int(rng.integers(1, 4)))
        ]
        paths.append(gm.Path.from_polygons(polys))
        sizes.append((w, h))
    assert_same_as_reference(paths, sizes, [(1, 0, 0, 1, 0, 0)] * len(paths))


def spiral(turns, cx=12.0, cy=10.0, r=9.0, n=7):
    """A polygon winding ``turns`` times around (cx, cy): winding numbers up to ``turns``."""
    t = np.arange(turns * n) * 2 * np.pi / n + 0.1
    rad = r * (0.4 + 0.6 * np.arange(turns * n) / (turns * n))
    return np.stack([cx + rad * np.cos(t), cy + rad * np.sin(t)], axis=1)


@pytest.mark.parametrize("turns", [WIND_LIMIT // 2 - 1, WIND_LIMIT // 2, WIND_LIMIT // 2 + 1, 9, 16, 40])
def test_row_kernels_equal_reference_at_and_above_the_winding_bound(turns):
    # A sample row through the centre meets about 2 x turns edges: below, at and above WIND_LIMIT.
    paths = [
        gm.Path.from_polygons([spiral(turns)]),
        gm.Path.from_polygons([spiral(turns)[::-1], spiral(2)]),
        gm.Path.from_polygons([star(12, 10, 11, 2 * turns + 1, turns)]),
    ]
    assert_same_as_reference(paths, [(W, H)] * 3, [(1, 0, 0, 1, 0, 0), (1, 0.3, -0.2, 1, 0.5, 0), (1, 0, 0, 1, 0, 0)])
    for rule in ("nonzero", "evenodd"):
        np.testing.assert_array_equal(gm.fill_masks(paths[0], W, H, fill_rule=rule), expected(paths[0], 16, rule))


@pytest.mark.parametrize("far", [1e15, 1e18, 1e100, 1e300])
def test_row_kernels_huge_coordinates(far):
    polys = [
        [(-far, 5.5), (far / 1e3, 6.25), (12.3, 18.7)],
        [(3, -far), (3.5, -far), (9.25, far), (8, far)],
        [(-far, -far), (far, -far * 0.5), (far * 0.25, far)],
    ]
    paths = [gm.Path.from_polygons([p]) for p in polys]
    assert_same_as_reference(paths, [(W, H)] * 3, [(1, 0, 0, 1, 0, 0)] * 3)
    for path in paths:
        for rule in ("nonzero", "evenodd"):
            for samples in (16, 64):
                np.testing.assert_array_equal(
                    gm.fill_masks(path, W, H, fill_rule=rule, samples=samples), expected(path, samples, rule)
                )


@pytest.mark.parametrize("quality", ["mask16", "mask64", "area"])
def test_bands_spanning_1e300_fill_their_rows_and_columns(quality):
    # ceil(y * N - 0.5) of such y overflowed int64 and dropped the edge; the kernels now clamp first.
    rows = gm.fill([[(-1e300, 4), (1e300, 4), (1e300, 8), (-1e300, 8)]], W, H, quality=quality)
    cols = gm.fill([[(5, -1e300), (9, -1e300), (9, 1e300), (5, 1e300)]], W, H, quality=quality)
    tall = gm.fill([[(2, -1e18), (4, -1e18), (4, 1e18), (2, 1e18)]], W, H, quality=quality)
    assert (rows[4:8] == 1).all() and not rows[:4].any() and not rows[8:].any()
    assert (cols[:, 5:9] == 1).all() and not cols[:, :5].any() and not cols[:, 9:].any()
    assert (tall[:, 2:4] == 1).all() and tall.sum() == 2 * H


@pytest.mark.parametrize("quality", ["mask16", "mask64", "area"])
def test_curves_spanning_1e300(quality):
    # A curve's segment count came from ceil(sqrt(...)) converted to int64 before clamping.
    band = gm.fill("M -1e300 4 Q 0 4 1e300 4 L 1e300 8 C 1e299 8 -1e299 8 -1e300 8 Z", W, H, quality=quality)
    assert (band[4:8] == 1).all() and not band[:4].any() and not band[8:].any()


def test_kept_scratch_serves_only_the_rows_it_has():
    """A thread's scratch kept from earlier batches (row bounds from a tall 16-sample shape, per-sample-row
    counts sized at 16 samples) is not reused for a 64-sample batch with more sample rows than it counts: the
    winding-bound pass wrote past the end of its count array there (found by the bounds-checked CI run)."""
    import threading

    def star(w, h, n=40):  # more than WIND_LIMIT edges, so the per-sample-row count runs
        t = np.linspace(0, 2 * np.pi, n, endpoint=False)
        r = np.where(np.arange(n) % 2, 0.5, 0.25)
        return gm.Path.from_polygons([np.stack([w / 2 + w * r * np.cos(t), h / 2 + h * r * np.sin(t)], 1)])

    got = []

    def run():  # a fresh thread: fresh scratch, then the sequence that left too short a count array
        gm.fill_batch([star(200, 200)], [(200, 200)], quality="mask16")
        gm.fill_batch([star(1000, 10)], [(1000, 10)], quality="mask64")
        got.append(gm.fill_batch([star(150, 60)], [(150, 60)], quality="mask64")[0])

    t = threading.Thread(target=run)
    t.start()
    t.join()
    path = star(150, 60)
    np.testing.assert_array_equal(got[0], expected(path, 64, "nonzero", 150, 60))


@settings(max_examples=200, deadline=None)
@given(
    polys=st.lists(st.lists(point, min_size=3, max_size=24), min_size=1, max_size=6),
    samples=st.sampled_from([16, 64]),
)
def test_winding_bound_check_is_exact(polys, samples):
    """The check's one-pass bound (runs of segments going one way) never accepts a shape with a sample row
    meeting more than WIND_LIMIT edges; above the bound it counts, so its answer is the exact one."""
    from glyphmask.kernels.fill import _wind_bound_ok

    segs = flatten(gm.Path.from_polygons(polys))
    lo, hi = np.minimum(segs[:, 1], segs[:, 3]), np.maximum(segs[:, 1], segs[:, 3])
    y = (np.arange(H * samples) + 0.5) / samples
    most = int(((lo[None, :] <= y[:, None]) & (y[:, None] < hi[None, :])).sum(1).max())
    rowcount = np.zeros(H * samples + 1, np.int64)
    assert _wind_bound_ok(segs, len(segs), H, samples, rowcount) == (most <= WIND_LIMIT)


# -- all cores: a batch split over threads gives the single-thread masks bit for bit ----------------------


@pytest.mark.parametrize("samples", [16, 64])
@pytest.mark.parametrize("rule", ["nonzero", "evenodd"])
def test_batch_on_several_threads_is_bit_identical(four_cores, dejavu_ascii, rule, samples):
    paths, upem = dejavu_ascii
    rng = np.random.default_rng(samples)
    paths = list(paths) + [gm.Path.from_polygons([spiral(16)])]  # past WIND_LIMIT: the counters' fallback
    paths.insert(40, gm.Path.from_polygons([star(12, 10, 11, 33, 16)]))  # one in the middle of a part too
    sizes, mats = [], []
    for p in paths:
        s = float(rng.uniform(6, 40)) / upem if p.bounds()[2] > 100 else 1.0
        x0, y0, x1, y1 = p.bounds()
        ox, oy = rng.uniform(0, 1, 2)
        left, top = math.floor(x0 * s + ox) - 1, math.floor(-y1 * s + oy) - 1 if s < 1 else -1
        sy = -s if s < 1 else 1.0
        bottom = math.ceil(-y0 * s + oy) + 1 if s < 1 else math.ceil(y1 + oy) + 1
        sizes.append((math.ceil(x1 * s + ox) + 1 - left, bottom - top))
        mats.append((s, 0.0, 0.0, sy, ox - left, oy - top))
    q = f"mask{samples}"
    one = gm.fill_batch(paths, sizes, transforms=mats, fill_rule=rule, quality=q, threads=1)
    for threads in (None, 2, 3):
        got = gm.fill_batch(paths, sizes, transforms=mats, fill_rule=rule, quality=q, threads=threads)
        for g, (a, b) in enumerate(zip(got, one)):
            assert np.array_equal(a, b), f"path {g}, threads={threads}: {np.argwhere(a != b)[:4]}"
    assert four_cores._spare == 3  # every helper token given back
    v, vo, p, po = gm.raster._pack(paths)
    wh = np.array(sizes)
    out_off = np.r_[0, np.cumsum(wh[:, 0] * wh[:, 1])]
    if rule == "nonzero":  # the glyph cache's entry, into one array
        out = np.zeros(out_off[-1], pattern(samples).dtype)
        gm.raster.fill_packed_into(
            v, vo, p, po, wh[:, 0].copy(), wh[:, 1].copy(), np.array(mats), out_off, out, samples, threads=4
        )
        np.testing.assert_array_equal(out, np.concatenate([m.ravel() for m in one]))


def test_an_error_in_a_later_part_is_the_one_threads_1_raises(four_cores):
    paths = [f"M0 0 H{k % 7 + 2} V3 Z" for k in range(40)]
    mats = [(1, 0, 0, 1, 0, 0)] * 40
    mats[31] = (1e300, 0, 0, 1, 1e300, 0)
    for threads in (1, 4):
        with pytest.raises(ValueError, match=r"paths\[31\]: got point 1 mapped to"):
            gm.fill_batch(paths, [(10, 4)] * 40, transforms=mats, threads=threads)
    assert four_cores._spare == 3
    with pytest.raises(ValueError, match=r"threads: got 0, expected an integer"):
        gm.fill_batch(paths, [(10, 4)] * 40, threads=0)
