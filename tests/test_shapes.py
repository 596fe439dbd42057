"""Scene shape items (rect, circle, ellipse, stroke) and the transform of any item: geometry against closed
forms and against the items they equal, dashes by arc length, validation, JSON and SVG round trips."""

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from glyphmask import config
from glyphmask.scene import SceneError, load_scene, render_scene
from glyphmask.scene.shapes import _subpaths
from glyphmask.tiler.stroke import dash_polyline

__all__ = []


def ink(items, w=64, h=64, **extra) -> np.ndarray:
    """Alpha coverage (float, 0..1) of the items drawn black on a transparent canvas."""
    sc = load_scene({"width": w, "height": h, "items": items, **extra})
    return render_scene(sc).array[..., 3].astype(np.float64) / 255.0


def pixels(items, w=64, h=64) -> np.ndarray:
    return render_scene(load_scene({"width": w, "height": h, "items": items})).array


@pytest.mark.parametrize(
    ("item", "area"),
    [
        ({"type": "circle", "cx": 31.3, "cy": 30.7, "r": 17.4}, math.pi * 17.4**2),
        ({"type": "circle", "cx": 10.5, "cy": 9.25, "r": 2.6}, math.pi * 2.6**2),
        ({"type": "ellipse", "cx": 32.2, "cy": 31.9, "rx": 25.5, "ry": 9.75}, math.pi * 25.5 * 9.75),
        ({"type": "rect", "x": 3.3, "y": 5.1, "width": 40.5, "height": 20.25}, 40.5 * 20.25),
        # a rounded rect loses (4 - pi) r^2 at its corners
        ({"type": "rect", "x": 3.3, "y": 5.1, "width": 40.5, "height": 30, "rx": 6}, 40.5 * 30 - (4 - math.pi) * 36),
        ({"type": "rect", "x": 2, "y": 2, "width": 50, "height": 20, "rx": 8, "ry": 5}, 1000 - (4 - math.pi) * 40),
    ],
)
def test_fill_coverage_is_the_area(item, area):
    # 16 samples per pixel: each edge pixel is off by at most 0.146, on average far less
    assert ink([item]).sum() == pytest.approx(area, rel=0.01, abs=0.5)


def test_radii_clamp_to_half_the_sides_and_one_radius_sets_both():
    a = pixels([{"type": "rect", "x": 4, "y": 4, "width": 20, "height": 10, "rx": 50}])
    b = pixels([{"type": "rect", "x": 4, "y": 4, "width": 20, "height": 10, "rx": 10, "ry": 5}])
    assert np.array_equal(a, b)
    c = pixels([{"type": "rect", "x": 4, "y": 4, "width": 20, "height": 10, "ry": 3}])
    d = pixels([{"type": "rect", "x": 4, "y": 4, "width": 20, "height": 10, "rx": 3, "ry": 3}])
    assert np.array_equal(c, d)


def test_plain_rect_is_the_polygon_and_a_circle_is_the_arc_path():
    rect = pixels([{"type": "rect", "x": 3.5, "y": 2.25, "width": 30, "height": 12.75}])
    mesh = pixels([{"type": "mesh", "vertices": [[3.5, 2.25], [33.5, 2.25], [33.5, 15], [3.5, 15]],
                    "triangles": [[0, 1, 2], [0, 2, 3]]}])  # fmt: skip
    assert np.array_equal(rect, mesh)
    circle = pixels([{"type": "circle", "cx": 20, "cy": 20, "r": 10}])
    arcs = pixels([{"type": "path", "d": "M30 20 A10 10 0 0 1 20 30 A10 10 0 0 1 10 20 A10 10 0 0 1 20 10 "
                    "A10 10 0 0 1 30 20 Z"}])  # fmt: skip
    assert np.abs(circle.astype(int) - arcs.astype(int)).max() <= 1  # the same cubics, rounded apart


def _apply(m, pts):
    a, b, c, d, e, f = m
    return [[a * x + c * y + e, b * x + d * y + f] for x, y in pts]


@pytest.mark.parametrize("m", [(0.8, 0.6, -0.6, 0.8, 20, 4), (1.5, 0.25, -0.5, 1.25, 10, 8), (-1, 0, 0, 1, 50, 0)])
def test_transformed_rect_and_triangle_are_their_transformed_polygons(m):
    corners = [[2, 3], [26, 3], [26, 17], [2, 17]]
    moved = _apply(m, corners)
    rect = pixels([{"type": "rect", "x": 2, "y": 3, "width": 24, "height": 14, "transform": list(m)}])
    mesh = pixels([{"type": "mesh", "vertices": moved, "triangles": [[0, 1, 2], [0, 2, 3]]}])
    assert np.array_equal(rect, mesh)
    tri = [[1, 1], [20, 4], [6, 18]]
    a = pixels([{"type": "triangle", "points": tri, "transform": list(m)}])
    assert np.array_equal(a, pixels([{"type": "triangle", "points": _apply(m, tri)}]))


def test_transformed_path_is_the_transformed_path_data():
    m = [1.5, 0.25, -0.5, 1.25, 20, 8]
    a = pixels([{"type": "path", "d": "M0 0 h12 v12 h-12 z M3 3 v6 h6 v-6 z", "fill_rule": "evenodd", "transform": m}])
    pts = _apply(m, [[0, 0], [12, 0], [12, 12], [0, 12], [3, 3], [3, 9], [9, 9], [9, 3]])
    d = "M{} {} L{} {} L{} {} L{} {} Z M{} {} L{} {} L{} {} L{} {} Z".format(*[v for p in pts for v in p])
    b = pixels([{"type": "path", "d": d, "fill_rule": "evenodd"}])
    assert np.array_equal(a, b)


@pytest.mark.parametrize("cap", ["butt", "square", "round"])
def test_stroke_of_a_straight_segment_is_the_line(cap):
    line = {"type": "line", "from": [5.25, 7.5], "to": [50.75, 40.125], "width": 6.5, "cap": cap}
    stroke = {"type": "stroke", "d": "M5.25 7.5 L50.75 40.125", "width": 6.5, "cap": cap}
    assert np.array_equal(pixels([line]), pixels([stroke]))


@pytest.mark.parametrize("join", ["miter", "bevel", "round"])
@pytest.mark.parametrize("closed", [False, True])
def test_stroke_of_straight_segments_is_the_polyline(join, closed):
    pts = [[6, 40], [20, 8], [34, 36], [50, 10], [58, 30]]
    d = "M" + " L".join(f"{x} {y}" for x, y in pts) + (" Z" if closed else "")
    common = {"width": 5, "join": join, "cap": "round", "miter_limit": 3}
    a = pixels([{"type": "polyline", "points": pts, "closed": closed, **common}])
    assert np.array_equal(a, pixels([{"type": "stroke", "d": d, **common}]))


def test_stroke_of_a_curve_is_its_offset_band():
    """A stroked quarter circle of radius 20 and width 6: the annulus sector, area (pi / 4) (23^2 - 17^2)."""
    d = "M42 10 A20 20 0 0 1 22 30"
    cov = ink([{"type": "stroke", "d": d, "width": 6}])
    assert cov.sum() == pytest.approx(math.pi / 4 * (23**2 - 17**2), rel=0.01)


def test_similarity_transform_scales_the_stroke_and_keeps_round_caps_round():
    # a rotation by 30 degrees and scale 2 of a line of width 3 is the line of width 6 between the moved ends
    c, s = 2 * math.cos(math.radians(30)), 2 * math.sin(math.radians(30))
    m = [c, s, -s, c, 12, 6]
    a = ink([{"type": "line", "from": [0, 0], "to": [15, 5], "width": 3, "cap": "round", "transform": m}])
    (x0, y0), (x1, y1) = _apply(m, [[0, 0], [15, 5]])
    b = ink([{"type": "line", "from": [x0, y0], "to": [x1, y1], "width": 6, "cap": "round"}])
    assert np.abs(a - b).max() <= 1 / 255 + 1e-9  # vertices rounded apart by the transform
    assert a.sum() == pytest.approx(2 * math.hypot(15, 5) * 6 + math.pi * 9, rel=0.01)


def test_general_transform_turns_round_caps_into_ellipses():
    """A dot of radius 4 under scale (3, 1): an ellipse of area pi 12 4."""
    cov = ink(
        [{"type": "line", "from": [0, 0], "to": [0, 0], "width": 8, "cap": "round", "transform": [3, 0, 0, 1, 32, 20]}]
    )
    assert cov.sum() == pytest.approx(math.pi * 12 * 4, rel=0.01)
    shear = [1, 0, 0.75, 1, 20, 20]  # area is kept by a shear
    cov = ink([{"type": "polyline", "points": [[0, 0], [10, 0]], "width": 6, "cap": "round", "join": "round",
                "transform": shear}])  # fmt: skip
    assert cov.sum() == pytest.approx(60 + math.pi * 9, rel=0.01)


def test_hairlines_are_decided_after_the_transform():
    """Width 0.5 scaled 4x is a 2 px stroke (full alpha); width 2 scaled 1/4 is a 0.5 px hairline."""
    wide = ink([{"type": "line", "from": [0, 2], "to": [10, 2], "width": 0.5, "transform": [4, 0, 0, 4, 4, 4]}])
    assert wide.max() == 1.0 and wide.sum() == pytest.approx(40 * 2, rel=0.01)
    thin = ink([{"type": "line", "from": [0, 42], "to": [160, 42], "width": 2, "transform": [0.25, 0, 0, 0.25, 4, 4]}])
    assert thin.max() == pytest.approx(0.5, abs=1 / 255) and thin.sum() == pytest.approx(40 * 0.5, rel=0.02)


def _dash_length_naive(total, pattern, offset):
    """On-length of the pattern over [0, total], walking it dash by dash."""
    period = sum(pattern)
    pos, k, on = -(offset % period), 0, 0.0
    while pos < total:
        end = pos + pattern[k % len(pattern)]
        if k % 2 == 0:
            on += max(0.0, min(end, total) - max(pos, 0.0))
        pos, k = end, k + 1
    return on


def _polyline_length(p):
    return float(np.hypot(*np.diff(p, axis=0).T).sum()) if len(p) > 1 else 0.0


@settings(max_examples=60, deadline=None)
@given(
    pattern=st.lists(st.floats(0.0, 9.0), min_size=2, max_size=6).filter(lambda p: sum(p) > 0.5 and len(p) % 2 == 0),
    offset=st.floats(-20, 20),
    closed=st.booleans(),
)
def test_dashes_cover_the_pattern_of_the_arc_length(pattern, offset, closed):
    (line, _), = _subpaths(load_scene({"width": 4, "height": 4, "items": [
        {"type": "stroke", "d": "M6 34 C 14 4 30 4 34 24 S 50 40 58 12"}]}).items[0].path, 1 / 64)  # fmt: skip
    if closed:
        line = np.concatenate([line, line[:1] + [0.0, 3.0], [[0.0, 40.0]]])
    total = _polyline_length(np.concatenate([line, line[:1]]) if closed else line)
    dashes = dash_polyline(line, closed, pattern, offset)
    assert sum(map(_polyline_length, dashes)) == pytest.approx(_dash_length_naive(total, pattern, offset), abs=1e-6)


def test_closed_dashes_join_through_the_start():
    square = [(0, 0), (8, 0), (8, 8), (0, 8)]
    dashes = dash_polyline(square, True, [5, 3, 2, 6])  # on at 0 and at the end (32 = 2 periods)
    assert [d.tolist() for d in dashes] == [[[0.0, 0.0], [5.0, 0.0]], [[8.0, 0.0], [8.0, 2.0]], [[8.0, 8.0], [3.0, 8.0]],
                                            [[0.0, 8.0], [0.0, 6.0]]]  # fmt: skip
    joined = dash_polyline(square, True, [4, 2], 1)  # on from 29 to 32 and from 0 to 3: one dash round (0, 0)
    assert joined[-1].tolist() == [[0.0, 3.0], [0.0, 0.0], [3.0, 0.0]]


def test_dashed_stroke_ink_is_the_dash_fraction():
    solid = ink([{"type": "stroke", "d": "M4 10 H60", "width": 4}]).sum()
    dashed = ink([{"type": "stroke", "d": "M4 10 H60", "width": 4, "dash": [3, 1]}]).sum()
    assert dashed == pytest.approx(solid * 0.75, rel=0.01)
    dots = ink([{"type": "stroke", "d": "M4 10 H60", "width": 4, "dash": [0, 8], "cap": "round"}])
    assert dots.sum() == pytest.approx(7 * math.pi * 4, rel=0.02)  # dots at 4, 12, ..., 52


def test_round_trip_json_and_svg():
    items = [
        {"type": "rect", "x": 1, "y": 2, "width": 20, "height": 9, "rx": 3, "color": "#f00"},
        {"type": "rect", "x": 30, "y": 2, "width": 20, "height": 9, "transform": [1, 0, 0.5, 1, 0, 0]},
        {"type": "circle", "cx": 10, "cy": 30, "r": 6},
        {"type": "ellipse", "cx": 40, "cy": 30, "rx": 10, "ry": 4, "transform": [0.8, 0.6, -0.6, 0.8, 0, 0]},
        {"type": "stroke", "d": "M4 50 Q 30 30 60 50", "width": 3, "join": "round", "dash": [4, 2, 1]},
        {"type": "triangle", "points": [[0, 0], [4, 0], [0, 4]], "transform": [2, 0, 0, 2, 50, 50]},
        {"type": "triangle", "points": [[0, 0], [4, 0], [0, 4]]},
    ]
    sc = load_scene({"width": 64, "height": 64, "items": items})
    again = load_scene(json.loads(json.dumps(sc.to_json())))
    assert again.to_json() == sc.to_json()
    assert np.array_equal(render_scene(again).array, render_scene(sc).array)
    assert sc.to_json()["items"][4]["dash"] == [4, 2, 1, 4, 2, 1]  # SVG's repeat of an odd dash array
    svg = sc.to_svg()
    assert '<rect x="1" y="2" width="20" height="9" rx="3" ry="3" fill="#ff0000"/>' in svg
    assert '<g transform="matrix(1 0 0.5 1 0 0)">\n<rect x="30"' in svg
    assert '<circle cx="10" cy="30" r="6" fill="#000000"/>' in svg
    assert 'stroke-linejoin="round" stroke-dasharray="4 2 1 4 2 1" stroke-dashoffset="0"/>' in svg


@pytest.mark.parametrize(
    ("item", "message"),
    [
        ({"type": "rect", "x": 0, "y": 0, "height": 3}, "items[0].width: missing (a length in 0..1e+30 px)"),
        ({"type": "rect", "width": -1, "height": 3}, "items[0].width: got -1, expected a finite number in 0..1e+30"),
        ({"type": "circle", "r": float("nan")}, "items[0].r: got NaN, expected a finite number in 0..1e+30"),
        ({"type": "ellipse", "rx": 1}, "items[0].ry: missing"),
        ({"type": "circle", "r": 1, "fill": "#f00"}, "items[0]: got unknown field 'fill', expected one of the fields"),
        ({"type": "stroke", "d": "L4 4"}, "items[0].d: "),
        (
            {"type": "stroke", "d": "M0 0 H9", "dash": [1, -1]},
            "items[0].dash[1]: got -1, expected a finite number in 0..1e+30",
        ),
        ({"type": "stroke", "d": "M0 0 H9", "dash": [0, 0]}, "items[0].dash: got [0.0, 0.0], expected a list of up to"),
        ({"type": "stroke", "d": "M0 0 H9", "dash": []}, "items[0].dash: got [], expected a list of up to"),
        ({"type": "stroke", "d": "M0 0 H9", "dash": "4 2"}, 'items[0].dash: got "4 2", expected a list of up to'),
        ({"type": "stroke", "d": "M0 0 H9", "join": "mitre"}, 'items[0].join: got "mitre", expected one of'),
        # a long path cut in tiny dashes: refused before any dash is cut
        (
            {"type": "stroke", "d": "M0 0 H1000000", "dash": [0.001, 0.001]},
            "items[0].dash: got dashes of period 0.002 along a path 1e+06 long (500,000,001 dashes), expected at "
            "most 100,000 dashes along the path",
        ),
        # a curve that would flatten to more segments than a scene may have
        (
            {"type": "stroke", "d": "M0 0" + " C 1e6 0 1e6 1e6 0 1e6" * 1000, "transform": [1e4, 0, 0, 1e4, 0, 0]},
            "items[0].d: flattens to 1,024,001 segments, at most 1,000,000 allowed",
        ),
        (
            {"type": "rect", "width": 1, "height": 1, "transform": [1, 0, 0, 1, 0]},
            "items[0].transform: got [1, 0, 0, 1, 0], expected [a, b, c, d, e, f]",
        ),
        (
            {"type": "rect", "width": 1, "height": 1, "transform": [1, 2, 2, 4, 0, 0]},
            "items[0].transform: got [1, 2, 2, 4, 0, 0], expected an invertible transform (a d - b c not 0, here 0)",
        ),
        (
            {"type": "circle", "r": 1, "transform": [1, 0, 0, float("inf"), 0, 0]},
            "items[0].transform: got [1, 0, 0, Infinity, 0, 0], expected [a, b, c, d, e, f]: six finite numbers",
        ),
        (
            {"type": "circle", "r": 1e29, "transform": [1e20, 0, 0, 1e20, 0, 0]},
            "items[0].transform: got [1e+20, 0, 0, 1e+20, 0, 0], expected a transform that keeps the item within",
        ),
        (
            {"type": "text", "text": "a", "stroke_width": 1, "transform": [1, 0, 0, 1, 0, 0]},
            "items[0].transform: got [1, 0, 0, 1, 0, 0], expected no transform on outline text (stroke_width) or "
            "text with colour glyphs (emoji)",
        ),
        (
            {"type": "text", "text": "Hi 🎉", "transform": [1, 0, 0, 1, 0, 0]},
            "items[0].transform: got [1, 0, 0, 1, 0, 0], expected no transform on outline text",
        ),
    ],
)
def test_bad_items_are_refused_by_name(item, message):
    with pytest.raises(SceneError) as e:
        load_scene({"width": 8, "height": 8, "items": [item]})
    assert message in str(e.value)


def test_transformed_runs_load_one_by_one_with_their_index():
    tri = {"type": "triangle", "points": [[0, 0], [4, 0], [0, 4]]}
    with pytest.raises(SceneError, match=r"^items\[2\]\.transform: got \[0, 0"):
        load_scene({"width": 8, "height": 8, "items": [tri, tri, {**tri, "transform": [0, 0, 0, 0, 0, 0]}, tri]})
    sc = load_scene({"width": 8, "height": 8, "items": [tri, {**tri, "transform": [1, 0, 0, 1, 4, 4]}, tri]})
    assert [type(it).__name__ for it in sc.items] == ["Triangle", "Transformed", "Triangle"]


def test_cost_and_work_stay_bounded_for_huge_shapes():
    sc = load_scene({"width": 64, "height": 64, "items": [
        {"type": "circle", "cx": 0, "cy": 0, "r": 1e29},
        {"type": "rect", "x": -1e29, "y": -1e29, "width": 2e29, "height": 2e29, "rx": 1e28},
        {"type": "stroke", "d": "M-1e20 0 L1e20 10", "width": 1e20},
    ]})  # fmt: skip
    assert sum(it.cost() for it in sc.items) < 100
    assert sc.work_estimate() <= 3 * 64 * 64 * 16
    assert render_scene(sc).array[..., 3].min() == 255
    many = load_scene({"width": 64, "height": 64, "items": [
        {"type": "stroke", "d": "M0 10 H60", "dash": [0.01, 0.01]}]})  # fmt: skip
    assert many.items[0].cost() <= 6 * config.SCENE_MAX_DASHES


def test_transformed_text_fills_its_glyph_outlines():
    """A transformed text item is its glyphs' outlines, where the layout puts them, under the transform: the
    same sample masks as a path item of those outlines (bit for bit), and a rotation keeps the inked area."""
    text = {"type": "text", "text": "Hg", "size": 28, "at": [6, 30], "color": "#000"}
    m = [0.8, 0.6, -0.6, 0.8, 20, -4]  # a rotation by about 37 degrees, then a shift
    scene = load_scene({"width": 64, "height": 56, "items": [{**text, "transform": m}], "compositing": "samples"})
    glyphs = load_scene({"width": 64, "height": 56, "items": [text]}).items[0].outline_path()
    ref = load_scene(
        {
            "width": 64,
            "height": 56,
            "compositing": "samples",
            "items": [{"type": "path", "d": glyphs.transformed(m).to_svg(12), "color": "#000"}],
        }
    )
    got, want = render_scene(scene).array, render_scene(ref).array
    assert np.array_equal(got, want)
    plain = render_scene(load_scene({"width": 64, "height": 56, "items": [text]})).array[..., 3].sum()
    assert abs(int(got[..., 3].sum()) - int(plain)) < 0.03 * plain  # the same ink, turned
    assert scene.to_json()["items"][0]["transform"] == m and "<g transform=" in scene.to_svg()
    assert scene.font_files() == load_scene({"width": 64, "height": 56, "items": [text]}).font_files()
