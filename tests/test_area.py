"""Exact area mode against polygon clipping and dense supersampling; masks against area within bounds."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import glyphmask as gm
from naive import exact_area, supersample

W, H = 16, 12


def convex(cx, cy, r, n, phase=0.0, ccw=True):
    s = 1 if ccw else -1
    return [
        (cx + r * math.cos(phase + s * 2 * math.pi * k / n), cy + r * math.sin(phase + s * 2 * math.pi * k / n))
        for k in range(n)
    ]


@settings(max_examples=60, deadline=None)
@given(
    cx=st.floats(-4, W + 4),
    cy=st.floats(-4, H + 4),
    r=st.floats(0.05, 9),
    n=st.integers(3, 9),
    phase=st.floats(0, 6.3),
    ccw=st.booleans(),
)
def test_area_equals_polygon_clipping_for_convex_polygons(cx, cy, r, n, phase, ccw):
    poly = convex(cx, cy, r, n, phase, ccw)
    got = gm.fill([poly], W, H, quality="area")
    np.testing.assert_allclose(got, exact_area([poly], W, H), atol=2e-6)


@pytest.mark.parametrize("rule", ["nonzero", "evenodd"])
def test_area_with_hole_and_canvas_crossing(rule):
    outer = [(-3.3, -2.2), (19.7, -1.1), (18.2, 14.9), (-2.5, 13.3)]
    hole = convex(8.2, 6.1, 3.7, 7, 0.3, ccw=False)
    got = gm.fill([outer, hole], W, H, quality="area", fill_rule=rule)
    np.testing.assert_allclose(got, exact_area([outer, hole], W, H), atol=2e-6)


def test_area_against_dense_supersampling_on_a_curve():
    # A circle made of cubics: exact area vs a 64x64 point grid per pixel of the same flattened polygon.
    from glyphmask.flatten import flatten

    d = "M 8 1.5 A 6.5 4.5 0 1 1 7.99 1.5 Z"
    segs = flatten(d)
    poly = segs[:, :2]
    got = gm.fill(d, W, H, quality="area")
    ref = supersample([poly], W, H, n=64)
    assert np.abs(got - ref).max() < 1 / 32  # the 64x64 grid's own error on an edge pixel
    x0, y0, x1, y1 = segs.T
    assert got.sum() == pytest.approx(0.5 * abs((x0 * y1 - x1 * y0).sum()), abs=1e-4)
    # Flattening stays within tolerance, so it loses at most tolerance x perimeter of area.
    from glyphmask import config

    assert 0 < math.pi * 6.5 * 4.5 - got.sum() < config.FLATTEN_TOLERANCE * 2 * math.pi * 6.5


def test_area_exact_for_axis_aligned_rectangle():
    got = gm.fill([[(1.25, 2.5), (5.75, 2.5), (5.75, 4.0), (1.25, 4.0)]], 8, 6, quality="area")
    assert got[2, 1] == pytest.approx(0.375) and got[3, 3] == 1.0 and got[2, 5] == pytest.approx(0.375)
    assert got.sum() == pytest.approx(4.5 * 1.5)


def test_area_huge_coordinates():
    band = [(-1e15, 4.5), (1e12, 4.5), (1e12, 8), (-1e15, 8)]
    got = gm.fill([band], W, H, quality="area")
    assert np.allclose(got[4], 0.5) and np.allclose(got[5:8], 1.0) and not got[:4].any() and not got[8:].any()


@pytest.mark.parametrize("quality,bound", [("mask16", 1 / 16), ("mask64", 1 / 64)])
def test_masks_agree_with_area_on_straight_edges(quality, bound):
    # Axis-aligned edges: every pixel is within one sample of the exact area (n-rooks).
    rect = [(1.3, 2.71), (13.62, 2.71), (13.62, 9.07), (1.3, 9.07)]
    err = np.abs(gm.fill([rect], W, H, quality=quality) - gm.fill([rect], W, H, quality="area"))
    corners = np.zeros_like(err, bool)
    corners[np.ix_([2, 9], [1, 13])] = True  # two edges meet there: the one-edge bound does not apply
    assert err[~corners].max() <= bound + 1e-7
    assert err[corners].max() <= 2 * bound


@pytest.mark.parametrize("quality,mean_bound", [("mask16", 0.03), ("mask64", 0.01)])
def test_masks_agree_with_area_on_slanted_shapes(quality, mean_bound):
    poly = convex(8, 6, 5.3, 7, 0.2)
    area = gm.fill([poly], W, H, quality="area")
    err = np.abs(gm.fill([poly], W, H, quality=quality) - area)
    inked = area > 0
    assert err[inked].mean() < mean_bound and err.max() <= 0.25
