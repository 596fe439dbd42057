"""Paths: SVG path data, polygons, the fontTools pen, transforms; flattening tolerance."""

import numpy as np
import pytest

import glyphmask as gm
from glyphmask import config
from glyphmask.flatten import flatten
from glyphmask.path import CLOSE, CUBIC, LINE, MOVE, QUAD

DEJAVU = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"


def pts(path):
    return path.points.tolist()


def test_absolute_and_relative_commands():
    a = gm.Path.from_svg("M10 10 L20 10 H30 V20 Q35 25 30 30 T20 30 C15 30 10 25 10 20 S 5 15 10 10 Z")
    r = gm.Path.from_svg("m10 10 l10 0 h10 v10 q5 5 0 10 t-10 0 c-5 0 -10 -5 -10 -10 s -5 -5 0 -10 z")
    assert a.verbs.tolist() == [MOVE, LINE, LINE, LINE, QUAD, QUAD, CUBIC, CUBIC, CLOSE]
    np.testing.assert_allclose(a.points, r.points)
    # T reflects the previous control point; S reflects the previous second control point.
    assert pts(a)[6] == [25.0, 35.0] and pts(a)[11] == [10.0, 15.0]


def test_implicit_repeats_and_compact_numbers():
    p = gm.Path.from_svg("M0,0 10,0 10-10.5.5.5e1z m1 1 2 2")
    assert p.verbs.tolist() == [MOVE, LINE, LINE, LINE, CLOSE, MOVE, LINE]
    assert pts(p) == [[0, 0], [10, 0], [10, -10.5], [0.5, 5.0], [1, 1], [3, 3]]


def test_relative_after_close_starts_at_subpath_start():
    p = gm.Path.from_svg("M5 5 l10 0 l0 10 z l1 1")
    assert pts(p)[-1] == [6.0, 6.0]


def test_arc_becomes_cubics_on_the_ellipse():
    p = gm.Path.from_svg("M 0 0 A 10 5 0 1 0 20 0 Z")
    assert set(p.verbs.tolist()) == {MOVE, CUBIC, CLOSE}
    seg = flatten(p)
    on_curve = seg[:-1, 2:]  # every flattened point except the closing chord's end
    r = ((on_curve[:, 0] - 10) / 10) ** 2 + (on_curve[:, 1] / 5) ** 2
    assert np.abs(r - 1).max() < 2e-3
    assert pts(p)[-1] == [20.0, 0.0]


def test_arc_flags_without_separators_and_radius_scaling():
    p = gm.Path.from_svg("M0 0a1 1 0 00 10 0")  # radius too small: scaled up to 5
    ys = flatten(p)[:, 3]
    assert ys.max() == pytest.approx(5, abs=0.01) or ys.min() == pytest.approx(-5, abs=0.01)


def test_degenerate_arc_is_a_line():
    assert gm.Path.from_svg("M0 0 A 0 5 0 0 0 10 0").verbs.tolist() == [MOVE, LINE]


@pytest.mark.parametrize(
    "d,match",
    [
        ("L 1 2", r"must start with M or m at position 0"),
        ("M 0 0 L 1", r"expected a number at position 9 \(near 'end of data'\)"),
        ("M 0 0 X 1 2", r"unsupported command 'X' at position 6"),
        ("M 0 0 L 1 2 #", r"unexpected character at position 12 \(near '#'\)"),
        ("M 0 0 A 1 1 0 2 0 5 5", r"expected an arc flag \(0 or 1\) at position 14"),
        ("M 0 0 L 1e999 0", r"number out of range at position 8"),
        ("M 0 0 Q", r"command 'Q' needs 4 numbers at position 6"),
    ],
)
def test_malformed_path_data_names_token_and_position(d, match):
    with pytest.raises(ValueError, match=match):
        gm.Path.from_svg(d)


def test_polygons_and_errors():
    p = gm.Path.from_polygons([np.array([[0, 0], [1, 0], [0, 1]]), [(5, 5), (6, 5), (6, 6), (5, 6)]])
    assert p.verbs.tolist() == [MOVE, LINE, LINE, CLOSE, MOVE, LINE, LINE, LINE, CLOSE]
    with pytest.raises(ValueError, match=r"polygons\[1\]: expected shape \(N, 2\), got \(3,\)"):
        gm.Path.from_polygons([[(0, 0), (1, 1)], [1, 2, 3]])
    with pytest.raises(ValueError, match=r"path: got int"):
        gm.fill_masks(5, 4, 4)


def test_transforms():
    p = gm.Path.from_polygons([[(1, 2), (3, 4), (5, 0)]])
    assert pts(p.translated(1, -1)) == [[2, 1], [4, 3], [6, -1]]
    assert pts(p.scaled(2, 3)) == [[2, 6], [6, 12], [10, 0]]
    assert pts(p.transformed((0, 1, -1, 0, 0, 0))) == [[-2, 1], [-4, 3], [0, 5]]  # 90 degree rotation
    with pytest.raises(ValueError, match=r"transform: got \(1, 2\), expected six finite numbers"):
        p.transformed((1, 2))


def test_to_svg_round_trips():
    p = gm.Path.from_svg("M1 2 L3 4 Q5 6 7 8 C1 2 3 4 5 6 Z")
    assert gm.Path.from_svg(p.to_svg()) == p


def test_fonttools_pen_draws_a_real_glyph():
    from fontTools.ttLib import TTFont

    font = TTFont(DEJAVU)
    gs = font.getGlyphSet()
    pen = gm.PathPen(gs)
    gs["o"].draw(pen)
    path = pen.path
    assert path.verbs.tolist().count(MOVE) == 2 and QUAD in path.verbs.tolist()  # 'o': outer and inner contour
    s = 16 / font["head"].unitsPerEm
    cov = gm.fill(path, 12, 14, transform=(s, 0, 0, -s, 1, 12), quality="area")
    # The ink equals the outline's area (fontTools' AreaPen) scaled to pixels.
    from fontTools.pens.areaPen import AreaPen

    ap = AreaPen(gs)
    gs["o"].draw(ap)
    assert cov.sum() == pytest.approx(abs(ap.value) * s * s, rel=2e-3)


@pytest.mark.parametrize("scale", [1, 10, 100])
def test_flattening_stays_within_tolerance_and_adapts(scale):
    d = "M0 0 C 30 -20 60 40 90 0 Q 100 50 50 60"
    path = gm.Path.from_svg(d).scaled(scale / 10)
    segs = flatten(path)
    # Dense curve samples must lie within tolerance of the polyline.
    t = np.linspace(0, 1, 2001)[:, None]
    p = path.points * 1.0
    cub = (1 - t) ** 3 * p[0] + 3 * (1 - t) ** 2 * t * p[1] + 3 * (1 - t) * t**2 * p[2] + t**3 * p[3]
    quad = (1 - t) ** 2 * p[3] + 2 * (1 - t) * t * p[4] + t**2 * p[5]
    a, b = segs[:, :2], segs[:, 2:]
    for q in np.concatenate([cub, quad]):
        ab = b - a
        u = np.clip(((q - a) * ab).sum(1) / np.maximum((ab * ab).sum(1), 1e-300), 0, 1)
        dist = np.hypot(*(a + u[:, None] * ab - q).T).min()
        assert dist <= config.FLATTEN_TOLERANCE * 1.01
    if scale == 100:
        assert len(segs) > 3 * len(flatten(gm.Path.from_svg(d).scaled(0.1)))


def test_unicode_spaces_in_path_data_are_reported_not_an_index_error():
    d = "M0 0 L1 1" + "\u2003" * 20 + "Z"
    with pytest.raises(ValueError, match=r"path data: unexpected character at position 9 \(near '\\u2003"):
        gm.Path.from_svg(d)


@pytest.mark.parametrize(
    "d,match",
    [
        ("M0 0 A 1 1 0 0 1 1e308 1e308 a 1e308 1e308 0 0 1 1e308 1e308", r"arc end point out of range at position 29"),
        ("M0 0 A 1e150 1e150 0 1 1 5 5", r"arc out of range \(radii 1e\+150, 1e\+150, to 5\.0, 5\.0\) at position 5"),
        ("M0 0 A 1e-300 1e300 0 1 1 1e300 1 L 3 3", None),
    ],
)
def test_extreme_arcs_give_a_path_or_a_named_error(d, match):
    if match is None:
        p = gm.Path.from_svg(d)
        assert np.isfinite(p.points).all()
        return
    with pytest.raises(ValueError, match=match):
        gm.Path.from_svg(d)


@pytest.mark.parametrize("r", [1e3, 1e12, 1e150, 1e300])
def test_arc_with_a_huge_radius_is_its_chord(r):
    # The small arc of a circle of radius r through (0, 0) and (8, 6) bulges by 12.5 / r: nothing at these r.
    p = gm.Path.from_svg(f"M0 0 A {r} {r} 0 0 1 8 6 Z")
    assert np.isfinite(p.points).all()
    mid = p.points[1:-1] if p.verbs[1] == CUBIC else np.zeros((0, 2))  # control points (or a line): on the chord
    assert p.points[-1].tolist() == [8, 6]
    assert (
        np.abs(mid[:, 0] * 6 - mid[:, 1] * 8).max(initial=0) <= 10 * (4 / 3) * 12.5 / r * 1.01 + 1e-9
    )  # 10 x distance
    # A big, not huge, arc is still an arc: its control points stay off the chord.
    q = gm.Path.from_svg("M0 0 A 5 5 0 0 1 8 6").points[1:3]
    assert np.abs(q[:, 0] * 6 - q[:, 1] * 8).max() > 1


@pytest.mark.parametrize(
    "verbs,points,match",
    [
        ([7], [(0, 0)], r"verbs: got \[7\], expected integer codes 0\.\.4"),
        ([-1], [(0, 0)], r"verbs: got \[-1\]"),
        ([0, 256], [(0, 0)], r"verbs: got \[0, 256\]"),
        ([0.5], [(0, 0)], r"verbs: got \[0\.5\]"),
        ([10**400], [(0, 0)], r"verbs: got \[1000"),
        (["a"], [(0, 0)], r"verbs: got \['a'\]"),
        (np.array([0, 9], np.uint8), [(0, 0)], r"verbs: got \[0, 9\]"),
        ([0], "abc", r"points: got 'abc', expected an \(P, 2\) array of numbers"),
        ([0], [[1, 2, 3]], r"points: got shape \(1, 3\), expected \(P, 2\)"),
        ([0], [[10**400, 0]], r"points: got"),
        ([0, 1], [(0, 0)], r"points: verbs need 2 points, got 1"),
        ([1], [(0, 0)], r"verbs: a path must start with MOVE"),
    ],
)
def test_path_arrays_are_validated_with_named_errors(verbs, points, match):
    with pytest.raises(ValueError, match=match):
        gm.Path(verbs, points)


@pytest.mark.parametrize(
    "d",
    [
        "M1 2 L3 4 Q5 6 7 8 C1 2 3 4 5 6 Z",
        "M0 0 L4 0 L0 4 Z M10 10 L14 10 L10 14",
        "M0 0 L1 1 M2 2 L3 3 Z",
        "M0 0 Z",
        "",
    ],
)
def test_draw_round_trips_through_path_pen(d):
    p = gm.Path.from_svg(d)
    pen = gm.PathPen()
    p.draw(pen)
    assert pen.path == p


def test_draw_replays_every_glyph_into_fonttools_pens():
    from fontTools.pens.areaPen import AreaPen
    from fontTools.pens.boundsPen import BoundsPen
    from fontTools.pens.recordingPen import RecordingPen
    from fontTools.pens.transformPen import TransformPen

    for font in (gm.default_font(), gm.Font(gm.font_dir() / "Cantarell-Regular.otf")):  # quadratics, cubics
        gs = font._glyphset
        for ch in "aogQ@&%":
            gid = font.glyph_id(ch)
            path = font.glyph_path(gid)
            pen = gm.PathPen()
            path.draw(pen)
            assert pen.path == path
            mine, theirs = AreaPen(), AreaPen()
            path.draw(mine)
            gs[font.glyph_name(gid)].draw(theirs)
            assert mine.value == pytest.approx(theirs.value, rel=1e-12)
            bp = BoundsPen(None)
            path.draw(bp)
            assert bp.bounds == font.glyph_bounds(gid)
    rec = RecordingPen()
    gm.Path.from_svg("M0 0 L2 0 L2 2 Z L5 5 M7 7 C8 8 9 8 10 7").draw(TransformPen(rec, (2, 0, 0, 2, 1, 1)))
    assert rec.value == [
        ("moveTo", ((1, 1),)),
        ("lineTo", ((5, 1),)),
        ("lineTo", ((5, 5),)),
        ("closePath", ()),
        ("moveTo", ((1, 1),)),
        ("lineTo", ((11, 11),)),
        ("endPath", ()),  # after Z: from the start
        ("moveTo", ((15, 15),)),
        ("curveTo", ((17, 17), (19, 17), (21, 15))),
        ("endPath", ()),
    ]
