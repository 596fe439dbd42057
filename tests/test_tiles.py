"""Tile binning (glyphmask/kernels/tiles.py, set up by glyphmask/tiler/tiles.py): every primitive lands in every
tile it touches, in drawing order, "full" only where it covers the tile, and tiling never changes the masks.

``bins`` drives the binning kernel's two passes as glyphmask.tiler.tiles.run does; the per-primitive truth is
the exact per-sample twin of tests/naive.py.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from glyphmask import config
from glyphmask.kernels.tiles import STAT_NAMES, bin_prims
from glyphmask.scene import Stats, polygon_masks, render_scene
from glyphmask.tiler.primitives import SceneBuilder, snap
from naive import disc_samples, inside_triangle_samples, masks_from_inside

STAT = {name: k for k, name in enumerate(STAT_NAMES)}


def bins(builder: SceneBuilder, T: int, skip: bool = True):
    """({tile index: [(primitive, full), ...]}, stats counts) of the builder's primitives in T x T tiles."""
    a = builder.build(config.HALFPLANE_TABLE_ANGLES)
    W, H = builder.width, builder.height
    ntiles = ((W + T - 1) // T) * ((H + T - 1) // T)
    counts = np.zeros(len(STAT_NAMES), np.int64)
    start = np.zeros(ntiles + 1, np.int64)
    geometry = (a["prim_kind"], a["prim_e0"], a["prim_e1"], a["bbox"], a["edges"], skip)
    bin_prims(W, H, T, *geometry, start, np.zeros(1, np.int64), np.zeros(1, np.bool_), False, counts)
    np.cumsum(start, out=start)
    prim = np.full(max(int(start[-1]), 1), -1, np.int64)
    full = np.zeros(len(prim), np.bool_)
    bin_prims(W, H, T, *geometry, start, prim, full, True, counts)
    assert counts[STAT["entries"]] == start[-1] and counts[STAT["entries_full"]] == full[: start[-1]].sum()
    return {
        t: list(zip(prim[start[t] : start[t + 1]].tolist(), full[start[t] : start[t + 1]].tolist()))
        for t in range(ntiles)
    }, counts


def check_bins(prims, W, H, T, samples, skip=True):
    """prims: ("tri", points) or ("disc", (cx, cy, r)), one shape each, in order. Checks every tile's entries
    against the primitives' exact samples; returns the binning stats."""
    b = SceneBuilder(W, H, samples)
    truth = []
    for kind, geom in prims:
        if kind == "tri":
            b.triangles([geom], color=(0, 0, 0, 1))
            truth.append(inside_triangle_samples(geom, W, H, samples))
        else:
            b.polygons((0, 0, 0, 1), [], [geom])
            cx, cy, r = snap(np.array(geom)).tolist()
            truth.append(disc_samples(cx, cy, r, W, H, samples))
    tiles, counts = bins(b, T, skip)
    ntx = (W + T - 1) // T
    for t, entries in tiles.items():
        ty, tx = divmod(t, ntx)
        rows, cols = slice(ty * T, min(ty * T + T, H)), slice(tx * T, min(tx * T + T, W))
        ps = [p for p, _ in entries]
        assert ps == sorted(set(ps)), f"tile {t}: entries out of drawing order or repeated: {ps}"
        for p, inside in enumerate(truth):
            if inside[rows, cols].any():
                assert p in ps, f"primitive {p} touches tile {t} ({T} px tiles) but is not binned there"
        for p, full in entries:
            if full:
                ys, xs = np.nonzero(truth[p].any(axis=2))
                box = truth[p][
                    max(rows.start, ys.min()) : min(rows.stop, ys.max() + 1),
                    max(cols.start, xs.min()) : min(cols.stop, xs.max() + 1),
                ]
                assert box.all(), f"primitive {p} marked full in tile {t} but misses samples there"
    return counts


coord = st.one_of(
    st.floats(-10, 50, allow_nan=False),
    st.integers(-2, 12).map(lambda k: 4.0 * k),
    st.integers(-40, 400).map(lambda k: k / 8),
)
tri = st.tuples(*[st.tuples(coord, coord)] * 3)
disc = st.tuples(
    st.floats(-6, 46, allow_nan=False),
    st.floats(-6, 38, allow_nan=False),
    st.one_of(st.floats(0.05, 6.0), st.integers(1, 24).map(lambda k: k / 2)),
)
prim = st.one_of(tri.map(lambda t: ("tri", t)), disc.map(lambda d: ("disc", d)))


@settings(max_examples=60, deadline=None)
@given(st.lists(prim, min_size=1, max_size=6), st.sampled_from([1, 3, 4, 8, 16, 64]), st.sampled_from([16, 64]))
def test_every_primitive_lands_in_every_tile_it_touches(prims, T, samples):
    check_bins(prims, 37, 29, T, samples)  # neither side a multiple of the tile (partial tiles at the edges)


@pytest.mark.parametrize("T", [4, 8, 16])
def test_tile_edge_cases(T):
    """Vertices and edges on tile boundaries, a square exactly one tile, boxes ending exactly at a boundary,
    primitives over the canvas edge, slivers along a boundary, a disc centred on a tile corner."""
    W, H = 5 * T + 3, 4 * T + 1
    one_tile = [(T, T), (2 * T, T), (2 * T, 2 * T), (T, 2 * T)]
    prims = [
        ("tri", (one_tile[0], one_tile[1], one_tile[2])),
        ("tri", (one_tile[0], one_tile[2], one_tile[3])),
        ("tri", ((0, 0), (T, 0), (0, T))),  # ends exactly at the first tile's edge
        ("tri", ((T, 0), (T, 3 * T), (T + 1 / 256, 3 * T))),  # a sliver just right of a boundary
        ("tri", ((T - 1 / 256, 0), (T, 0), (T, 3 * T))),  # and just left of it
        ("tri", ((-T, -T), (W + T, H / 2), (W / 2, H + T))),  # over every canvas edge
        ("tri", ((W - 1, H - 1), (W + 5, H - 1), (W - 1, H + 5))),  # in the last, partial tile only
        ("disc", (2 * T, 2 * T, T / 2)),
        ("disc", (3 * T, T, 0.25)),
        ("disc", (W, H, 2.0)),
    ]
    for samples in (16, 64):
        counts = check_bins(prims, W, H, T, samples)
        assert counts[STAT["entries_full"]] > 0
    ntx = (W + T - 1) // T
    square = SceneBuilder(W, H)
    square.polygons((0, 0, 0, 1), [one_tile])  # one convex primitive, exactly tile (1, 1)
    tiles, _ = bins(square, T)
    assert [t for t, e in tiles.items() if e] == [ntx + 1], "a square that is one tile is binned to that tile"
    square = SceneBuilder(W, H)
    square.polygons((0, 0, 0, 1), [[(T - 1, T - 1), (2 * T + 1, T - 1), (2 * T + 1, 2 * T + 1), (T - 1, 2 * T + 1)]])
    tiles, _ = bins(square, T)
    assert [t for t, e in tiles.items() if e] == [0, 1, 2, ntx, ntx + 1, ntx + 2, 2 * ntx, 2 * ntx + 1, 2 * ntx + 2]
    assert tiles[ntx + 1] == [(0, True)], "a pixel larger on every side: the tile inside is full"


def _builder(tris, W, H, samples=16):
    b = SceneBuilder(W, H, samples)
    for t in tris:
        b.triangles([t], color=(0, 0, 0, 1))
    return b


def test_empty_and_off_canvas_primitives_bin_nowhere():
    W, H, T = 20, 12, 4
    prims = [
        ((1, 1), (5, 5), (9, 9)),  # zero area
        ((30, 1), (40, 1), (35, 9)),  # right of the canvas
        ((-9, -9), (-1, -9), (-5, -1)),  # above and left
        ((2, 2), (6, 2), (2, 6)),
    ]  # the one that draws
    tiles, counts = bins(_builder(prims, W, H), T)
    assert {p for e in tiles.values() for p, _ in e} == {3}
    assert counts[STAT["prims_empty"]] >= 2  # off the canvas: an empty clipped box


@settings(max_examples=40, deadline=None)
@given(st.lists(prim, min_size=1, max_size=5), st.sampled_from([16, 64]))
def test_masks_are_the_same_for_every_tile_size(prims, samples):
    """The union of masks does not depend on the tile size, nor on tiling at all, and is the twins' union."""
    W, H = 37, 29
    tris = [list(g) for k, g in prims if k == "tri"]
    discs = [g for k, g in prims if k == "disc"]
    want = np.zeros((H, W, samples), bool)
    for t in tris:
        want |= inside_triangle_samples(t, W, H, samples)
    for d in discs:
        want |= disc_samples(*snap(np.array(d)).tolist(), W, H, samples)
    want = masks_from_inside(want)
    for T in (1, 5, 8, 64):
        for tiling in (True, False):
            got = polygon_masks(tris, W, H, discs=discs or None, samples=samples, tile=T, tiling=tiling)
            np.testing.assert_array_equal(got, want.astype(got.dtype), err_msg=f"T={T} tiling={tiling}")


def test_stats_count_tiles_and_entries():
    """tiles_total is the tile grid; a primitive inside one tile visits one; entries count (primitive, tile)."""
    st1 = Stats()
    polygon_masks([[(9, 9), (11, 9), (9, 11)]], 64, 40, tile=8, stats=st1)
    assert (st1.tiles_total, st1.tiles_visited, st1.entries) == (8 * 5, 1, 1)
    st2 = Stats()
    polygon_masks([[(0, 0), (64, 0), (64, 40), (0, 40)]], 64, 40, tile=8, stats=st2)
    assert st2.tiles_visited == st2.entries == st2.entries_full == 40  # its edges on tile borders: all full
    st3 = Stats()
    polygon_masks([[(8, 16), (16, 16), (16, 24), (8, 24)]], 64, 40, tile=8, stats=st3)
    assert (st3.entries, st3.entries_full, st3.pixels_evaluated) == (1, 1, 0)  # a square exactly one tile


coord = st.floats(-8, 72, allow_nan=False).map(lambda v: round(v * 64) / 64)
xy = st.tuples(coord, coord).map(list)
rgba = st.tuples(st.integers(0, 255), st.integers(0, 255), st.integers(0, 255), st.sampled_from([1.0, 0.25, 0.7]))
scene_item = st.one_of(
    st.builds(
        lambda p, c: {"type": "triangle", "points": p, "color": list(c)}, st.lists(xy, min_size=3, max_size=3), rgba
    ),
    st.builds(
        lambda a, b, w, cap, c: {"type": "line", "from": a, "to": b, "width": w, "cap": cap, "color": list(c)},
        xy,
        xy,
        st.sampled_from([0.3, 1.0, 1.5, 3.0, 9.0]),
        st.sampled_from(["butt", "round", "square"]),
        rgba,
    ),
    st.builds(
        lambda p, w, j, c: {"type": "polyline", "points": p, "width": w, "join": j, "color": list(c)},
        st.lists(xy, min_size=2, max_size=4),
        st.sampled_from([1.2, 4.0, 11.0]),
        st.sampled_from(["miter", "round", "bevel"]),
        rgba,
    ),
    st.builds(
        lambda x, y, w, h, c: {"type": "path", "d": f"M{x} {y} h{w} v{h} h{-w} z", "color": list(c)},
        st.integers(-4, 60),
        st.integers(-4, 60),
        st.integers(1, 40),
        st.integers(1, 40),
        rgba,
    ),
)


@settings(max_examples=25, deadline=None)
@given(
    st.lists(scene_item, min_size=1, max_size=8),
    st.sampled_from([16, 64]),
    st.sampled_from(["table", "exact"]),
    st.sampled_from(["source-over", "samples"]),
)
def test_spans_and_skips_render_what_every_sample_renders(items, samples, mode, comp):
    """Interior spans (opaque ones overwrite), excluded runs, full tiles and culling render bit for bit what
    tiling=False renders: every edge of every primitive at every sample of its box."""
    sc = {"width": 61, "height": 53, "items": items}
    want = render_scene(sc, samples=samples, edge_masks=mode, compositing=comp, tiling=False).array
    for T in (8, 16):
        got = render_scene(sc, samples=samples, edge_masks=mode, compositing=comp, tile=T).array
        np.testing.assert_array_equal(got, want, err_msg=f"T={T}")
