"""The two routes to masks agree: half-plane triangles and the edge-flag fill, bit for bit.

Both follow the same sample contract and tie rule (a sample on an edge belongs to the shape on its
right, one on a horizontal edge to the shape below), both decide it exactly for snapped vertices,
so a triangle or convex polygon must get the same mask from either, samples on its edges included,
in both edge-mask modes and both sample counts.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from glyphmask import config, fill_masks, sample_positions
from glyphmask.path import CLOSE, LINE, MOVE
from glyphmask.raster import fill_packed
from glyphmask.samples import pattern
from glyphmask.scene import triangle_masks
from glyphmask.tiler.primitives import KIND_POLYGON, SceneBuilder
from glyphmask.tiler.tiles import run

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
    hp = triangle_masks(list(tri), W, H, samples=samples, edge_masks=mode)
    ef = fill_masks([np.array(tri, dtype=np.float64)], W, H, samples=samples)
    assert hp.dtype == ef.dtype
    assert np.array_equal(hp, ef), (tri, samples, mode)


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


# -- many random snapped shapes, many per call -----------------------------------------------------

MARGIN = 3  # shapes reach this far (px) outside their canvas on every side
CELL = W + 2 * MARGIN  # the half-plane side lays shapes out on one canvas, one cell each
GRID = 50  # cells per side of one half-plane canvas: 2,500 shapes per call
MAX_VERTS = 8


def _random_shapes(rng, count):
    """Snapped triangles and convex polygons within MARGIN px of a W x H canvas: (verts (V, 2), sizes).

    Half are triangles (any orientation, degenerate ones too), half the convex hulls of 4..8 points.
    Points: a third on the 1/256 grid at random; a third on sample rows and columns of both patterns
    and on pixel edges; a third with the first two on a line through a sample point (slanted ties).
    """
    lo, hi = -MARGIN * SNAP, (W + MARGIN) * SNAP
    pos = np.unique(np.concatenate([sample_positions(n).reshape(-1) for n in (16, 64)]))
    pos = np.round(pos * SNAP).astype(np.int64)  # (k + 0.5) / 16 and (k + 0.5) / 64 in 1/256 units
    kind = np.arange(count) % 3
    pts = rng.integers(lo, hi + 1, (count, MAX_VERTS, 2))
    on = (kind == 1)[:, None, None] & (rng.random((count, MAX_VERTS, 2)) < 0.8)
    special = rng.integers(-MARGIN, W + MARGIN, (count, MAX_VERTS, 2)) * SNAP
    special += np.where(rng.random((count, MAX_VERTS, 2)) < 0.8, rng.choice(pos, (count, MAX_VERTS, 2)), 0)
    pts = np.where(on, special, pts)
    # kind 2: points 0 and 1 at s -+ multiples of a small direction d, s a sample point of the canvas
    s = rng.integers(0, (W, H), (count, 2)) * SNAP + rng.choice(pos, (count, 2))
    d = rng.integers(-12, 13, (count, 2))
    d[:, 1] = np.where(d[:, 1] == 0, 1, d[:, 1])
    mq = rng.integers(1, 2 * SNAP // np.abs(d).max(axis=1, keepdims=True) + 2, (count, 2))
    line = np.stack([s - mq[:, :1] * d, s + mq[:, 1:] * d], axis=1)
    pts[:, :2] = np.where((kind == 2)[:, None, None], line, pts[:, :2])
    pts = np.clip(pts, lo, hi)

    tri = np.arange(count) % 2 == 0
    n = np.where(tri, 3, rng.integers(4, MAX_VERTS + 1, count))
    pts = np.where(np.arange(MAX_VERTS)[None, :, None] < n[:, None, None], pts, pts[:, :1])  # pad: repeats
    poly = pts[~tri]
    parts = [_hulls(poly[k : k + 4096]) for k in range(0, len(poly), 4096)]  # (P, K, K, K) work arrays: chunks
    hull, h = np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])
    verts = np.concatenate([pts[tri, :3].reshape(-1, 2), hull[np.arange(MAX_VERTS)[None, :] < h[:, None]]])
    sizes = np.concatenate([np.full(int(tri.sum()), 3), h])
    keep = np.repeat(sizes >= 3, sizes)
    return verts[keep] / SNAP, sizes[sizes >= 3]


def _hulls(pts):
    """Convex hulls of integer point sets (P, K, 2), vectorised: (vertices (P, K, 2) in order, counts (P,)).

    Edge i -> j is a hull edge when every other point lies strictly on its left, or on it between i and
    j; each corner of a hull has exactly one such outgoing edge, and collinear or repeated points none.
    Sets with fewer than 3 corners get count < 3.
    """
    P, K, _ = pts.shape
    dup = (pts[:, :, None, :] == pts[:, None, :, :]).all(-1) & np.tri(K, K, -1, bool)[None]
    dup = dup.any(axis=2)  # (P, K): a repeat of an earlier point
    e = pts[:, None, :, :] - pts[:, :, None, :]  # (P, i, j, 2): pj - pi
    r = pts[:, None, None, :, :] - pts[:, :, None, None, :]  # (P, i, 1, k, 2): pk - pi
    cross = e[:, :, :, None, 0] * r[..., 1] - e[:, :, :, None, 1] * r[..., 0]  # (P, i, j, k)
    dot = e[:, :, :, None, 0] * r[..., 0] + e[:, :, :, None, 1] * r[..., 1]
    between = (cross == 0) & (dot >= 0) & (dot <= (e * e).sum(-1)[..., None])
    ok = ((cross > 0) | between | dup[:, None, None, :]).all(-1)  # (P, i, j)
    ok &= ~dup[:, :, None] & ~dup[:, None, :] & ~np.eye(K, dtype=bool)[None]
    corner = ok.sum(axis=2) == 1
    ok &= corner[:, :, None]
    nxt = ok.argmax(axis=2)  # the one outgoing edge of each corner
    h = np.where(corner.sum(axis=1) >= 3, corner.sum(axis=1), 0)
    cur = corner.argmax(axis=1)
    rows = np.arange(P)
    order = np.empty((P, K), np.int64)
    for t in range(K):
        order[:, t] = cur
        cur = nxt[rows, cur]
    return pts[rows[:, None], order], h


def _fill_all(verts, sizes, samples, rule):
    """Edge-flag masks of every shape on its own W x H canvas: one fill_packed call, (n, H, W)."""
    n = len(sizes)
    verbs = np.full(int(sizes.sum()) + n, LINE, np.uint8)
    verb_off = np.concatenate([[0], np.cumsum(sizes + 1)])
    point_off = np.concatenate([[0], np.cumsum(sizes)])
    verbs[verb_off[:-1]] = MOVE
    verbs[verb_off[1:] - 1] = CLOSE
    masks = fill_packed(verbs, verb_off, verts, point_off, [(W, H)] * n, None, fill_rule=rule, samples=samples)
    return np.stack(masks)


def _halfplane_all(verts, sizes, samples, mode):
    """Half-plane masks of every shape, GRID x GRID shapes per canvas, one cell each: (n, H, W).

    The scene's own route for polygon_masks (SceneBuilder, tiles.run) without its per-point checks.
    """
    per = GRID * GRID
    first = np.concatenate([[0], np.cumsum(sizes)])
    out = []
    for c0 in range(0, len(sizes), per):
        c1 = min(c0 + per, len(sizes))
        cell = np.repeat(np.arange(c1 - c0), sizes[c0:c1])
        offs = np.stack([cell % GRID, cell // GRID], 1) * CELL + MARGIN  # integer shifts keep the snap grid
        b = SceneBuilder(GRID * CELL, GRID * CELL, samples)
        b.prims(
            np.full(c1 - c0, KIND_POLYGON), np.zeros(c1 - c0, np.int64), verts[first[c0] : first[c1]] + offs,
            sizes[c0:c1], np.zeros((0, 3)), (0.0, 0.0, 0.0, 1.0),
        )  # fmt: skip
        m = np.zeros((GRID * CELL, GRID * CELL), np.uint64)
        run(b, edge_masks=mode, tiling=True, tile=config.SCENE_TILE, stats=None, union_out=m)
        m = m.reshape(GRID, CELL, GRID, CELL).transpose(0, 2, 1, 3).reshape(per, CELL, CELL)
        out.append(m[: c1 - c0, MARGIN : MARGIN + H, MARGIN : MARGIN + W].astype(pattern(samples).dtype))
    return np.concatenate(out)


@pytest.fixture(scope="module")
def shapes():
    return _random_shapes(np.random.default_rng(2121), 100_000)


@pytest.mark.parametrize("samples", [16, 64])
def test_fill_equals_halfplane_on_100k_random_snapped_shapes(shapes, samples):
    verts, sizes = shapes
    assert len(sizes) > 95_000 and (sizes > 3).sum() > 40_000
    fills = {rule: _fill_all(verts, sizes, samples, rule) for rule in ("nonzero", "evenodd")}
    assert np.array_equal(fills["nonzero"], fills["evenodd"])  # convex: the rules agree
    first = np.concatenate([[0], np.cumsum(sizes)])
    for mode in ("table", "exact"):
        bad = np.flatnonzero((_halfplane_all(verts, sizes, samples, mode) != fills["nonzero"]).any(axis=(1, 2)))
        assert not bad.size, (mode, len(bad), verts[first[bad[0]] : first[bad[0] + 1]].tolist())
