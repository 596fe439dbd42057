"""Scenes: JSON model and validation, every item type, strokes, compositing modes, SVG export, stats, CLI."""

import argparse
import json
import math
import re

import numpy as np
import pytest

from glyphmask import config
from glyphmask.image import Canvas
from glyphmask.raster import coverage, fill_masks
from glyphmask.scene import (
    ITEM_TYPES,
    Scene,
    SceneError,
    Stats,
    add_scene_subcommand,
    draw_scene,
    register_item_type,
    render_scene,
    scene_command,
)


def scene(items, w=32, h=24, **kw):
    return {"width": w, "height": h, "items": items, **kw}


def alpha(img):
    return img.array[..., 3].astype(int)


RECT_TRIS = [
    {"type": "triangle", "points": [[3.3, 2.7], [27.6, 2.7], [27.6, 20.2]], "color": "#c00"},
    {"type": "triangle", "points": [[3.3, 2.7], [27.6, 20.2], [3.3, 20.2]], "color": "#c00"},
]
RECT_PATH = {"type": "path", "d": "M3.3 2.7 H27.6 V20.2 H3.3 Z", "color": "#c00"}


# -- model and validation --------------------------------------------------------


def test_every_item_type_renders_from_json_text_and_file(tmp_path):
    items = [
        {"type": "triangle", "points": [[1, 1], [10, 2], [4, 9]], "color": "#ff000080"},
        {
            "type": "mesh",
            "vertices": [[12, 1], [20, 1], [20, 9], [12, 9]],
            "triangles": [[0, 1, 2], [0, 2, 3]],
            "colors": ["#0f0", "#00f"],
        },
        {"type": "line", "from": [2, 14], "to": [30, 14], "width": 2, "cap": "round", "color": "#000"},
        {"type": "polyline", "points": [[2, 20], [10, 17], [18, 22]], "width": 1.5, "join": "bevel"},
        {"type": "path", "d": "M22 12 h8 v8 h-8 Z M24 14 h4 v4 h-4 Z", "fill_rule": "evenodd", "color": "#808"},
    ]
    data = scene(items, background="#fff")
    img = render_scene(data)
    assert (img.width, img.height) == (32, 24)
    path = tmp_path / "s.json"
    path.write_text(json.dumps(data))
    for src in (json.dumps(data), str(path), path, Scene.from_json(data)):
        np.testing.assert_array_equal(render_scene(src).array, img.array)
    # the JSON written back reads as the same scene
    again = Scene.from_json(Scene.from_json(data).to_json())
    np.testing.assert_array_equal(render_scene(again).array, img.array)
    a = img.array
    assert a[5, 5].tolist() == [255, 127, 127, 255]  # translucent red over white
    assert a[3, 19].tolist()[:3] == [0, 255, 0] and a[7, 13].tolist()[:3] == [0, 0, 255]
    assert a[14, 16].tolist() == [0, 0, 0, 255]
    assert a[16, 26].tolist() == [255, 255, 255, 255]  # the even-odd hole


@pytest.mark.parametrize(
    "bad, message",
    [
        (
            {
                "width": 8,
                "height": 8,
                "items": [{"type": "line", "from": [0, 0], "to": [1, 1]}] * 3
                + [{"type": "triangle", "points": [[0, 0], [1.0, float("nan")], [2, 2]]}],
            },
            "items[3].points[1]: got [1.0, NaN], expected two finite numbers",
        ),
        (
            scene([{"type": "line", "from": [0, 0], "to": [float("inf"), 1]}]),
            "items[0].to: got [Infinity, 1], expected two finite numbers",
        ),
        (scene([{"type": "triangle", "points": [[0, 0], [1, 1]]}]), "items[0].points: got 2 points, expected 3 points"),
        (
            scene([{"type": "triangle", "points": [[0, 0], [1, 1], [2, 0]], "color": "reddish"}]),
            "items[0].color: got 'reddish'",
        ),
        (scene([{"type": "star"}]), 'items[0].type: got "star", expected one of'),
        (
            scene([{"type": "line", "from": [0, 0], "to": [1, 1], "cap": "flat"}]),
            'items[0].cap: got "flat", expected one of',
        ),
        (
            scene([{"type": "line", "from": [0, 0], "to": [1, 1], "width": -1}]),
            "items[0].width: got -1, expected a finite",
        ),
        (scene([{"type": "polyline", "points": [[0, 0], [1, 1]], "join": "mitre"}]), "items[0].join:"),
        (
            scene([{"type": "polyline", "points": [[0, 0], [1, 1]], "closed": 1}]),
            "items[0].closed: got 1, expected true",
        ),
        (
            scene([{"type": "mesh", "vertices": [[0, 0], [1, 0], [0, 1]], "triangles": [[0, 1, 3]]}]),
            "items[0].triangles[0]: got [0, 1, 3], expected three vertex indices in 0..2",
        ),
        (
            scene(
                [
                    {
                        "type": "mesh",
                        "vertices": [[0, 0], [1, 0], [0, 1]],
                        "triangles": [[0, 1, 2]],
                        "colors": ["#f00", 3],
                    }
                ]
            ),
            "items[0].colors: got 2 colours, expected 1 (one per triangle)",
        ),
        (scene([{"type": "path", "d": "M0 0 L 5"}]), "items[0].d: path data:"),
        (
            scene([{"type": "path", "d": "M0 0 L 1e31 0 L 0 1 Z"}]),
            "items[0].d: got point 1 at [1e+31, 0.0], expected coordinates within",
        ),
        (
            scene([{"type": "triangle", "points": [[0, 0], [1, 1], [2, 0]], "colour": "#f00"}]),
            "items[0]: got unknown field 'colour', expected one of the fields",
        ),
        (
            scene([{"type": "triangle", "points": [[0, 0], [1e31, 1], [2, 0]]}]),
            "items[0].points[1]: got [1e+31, 1], expected two finite",
        ),
        ({"width": 0, "height": 8}, "width: got 0, expected an integer in 1..16384"),
        ({"width": 8, "height": 16385}, "height: got 16385, expected an integer in 1..16384"),
        ({"width": 8.0, "height": 8}, "width: got 8.0, expected an integer"),
        ({"width": 8, "height": 8, "samples": 32}, "samples: got 32, expected one of 16, 64"),
        ({"width": 8, "height": 8, "compositing": "multiply"}, 'compositing: got "multiply", expected one of'),
        ({"width": 8, "height": 8, "edge_masks": "lut"}, 'edge_masks: got "lut", expected one of'),
        ("{not json", "scene: invalid JSON at line 1"),
    ],
)
def test_validation_names_item_and_field(bad, message):
    with pytest.raises(SceneError) as e:
        render_scene(bad if isinstance(bad, str) else json.dumps(bad))
    assert str(e.value).startswith(message), str(e.value)
    assert isinstance(e.value, ValueError)


def test_triangle_limit():
    n = config.SCENE_MAX_TRIANGLES + 1
    verts = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    tris = np.zeros((n, 3), np.int64)
    tris[:, 1], tris[:, 2] = 1, 2
    with pytest.raises(
        SceneError,
        match=r"items: 1000001 primitives \(triangles, stroke pieces, path points, characters\), at most 1,000,000 are allowed",
    ):
        Scene.from_json({"width": 8, "height": 8, "items": [{"type": "mesh", "vertices": verts, "triangles": tris}]})


def test_large_mesh_fast_paths_validate_too():
    rng = np.random.default_rng(0)
    verts = rng.uniform(0, 64, (500, 2)).tolist()
    tris = rng.integers(0, 500, (400, 3)).tolist()
    cols = [f"#{v:06x}" for v in rng.integers(0, 1 << 24, 400)]
    Scene.from_json(scene([{"type": "mesh", "vertices": verts, "triangles": tris, "colors": cols}]))
    verts[123] = [1.0, float("nan")]
    with pytest.raises(SceneError, match=r"items\[0\]\.vertices\[123\]: got \[1.0, NaN\], expected two finite numbers"):
        Scene.from_json(scene([{"type": "mesh", "vertices": verts, "triangles": tris}]))
    verts[123] = [1.0, 2.0]
    cols[77] = "#12345g"
    with pytest.raises(SceneError, match=r"items\[0\]\.colors\[77\]: got '#12345g'"):
        Scene.from_json(scene([{"type": "mesh", "vertices": verts, "triangles": tris, "colors": cols}]))


# -- strokes -----------------------------------------------------------------------


def test_line_caps_extend_as_specified():
    base = {"type": "line", "from": [8, 12], "to": [24, 12], "width": 4, "color": "#000"}
    butt = alpha(render_scene(scene([base])))
    square = alpha(render_scene(scene([dict(base, cap="square")])))
    round_ = alpha(render_scene(scene([dict(base, cap="round")])))
    assert butt[10:14, 8:24].min() == 255 and butt[:, :8].max() == 0 and butt[:, 24:].max() == 0
    assert square[10:14, 6:26].min() == 255 and square[:, :6].max() == 0 and square[:, 26:].max() == 0
    assert round_[:, :6].max() == 0 and 0 < round_[10, 6] < 255
    # total ink: butt = 16 x 4, square adds 2 x 2 x 4, round adds a disc of radius 2
    ink = lambda a: a.sum() / 255  # noqa: E731
    assert ink(butt) == pytest.approx(64, abs=0.01)
    assert ink(square) == pytest.approx(80, abs=0.01)
    assert ink(round_) == pytest.approx(64 + math.pi * 4, abs=0.3)


def test_hairlines_are_one_pixel_with_scaled_alpha():
    line = {"type": "line", "from": [2, 5.5], "to": [30, 5.5], "width": 0.25, "color": "#000"}
    a = alpha(render_scene(scene([line])))
    assert a[5, 4:28].tolist() == [64] * 24 and a[4].max() == 0 and a[6].max() == 0
    assert alpha(render_scene(scene([dict(line, width=0)]))).max() == 0


def test_polyline_joins_union_without_double_cover():
    pts = [[4, 20], [16, 6], [28, 20]]
    imgs = {
        j: alpha(render_scene(scene([{"type": "polyline", "points": pts, "width": 3, "join": j, "color": "#0008"}])))
        for j in ("miter", "bevel", "round")
    }
    for a in imgs.values():  # translucent: overlapping pieces would show darker pixels
        assert a.max() == 136
    ink = {j: a.sum() for j, a in imgs.items()}
    assert ink["miter"] > ink["round"] > ink["bevel"]
    assert imgs["miter"][3, 16] > 0 and imgs["bevel"][3, 16] == 0
    # a sharp turn exceeds the miter limit and falls back to bevel
    sharp = [[2, 90], [16, 60], [8, 90]]  # 10 degrees: miter length 11.4 x the width
    m = alpha(render_scene(scene([{"type": "polyline", "points": sharp, "width": 4, "join": "miter"}], h=100)))
    b = alpha(render_scene(scene([{"type": "polyline", "points": sharp, "width": 4, "join": "bevel"}], h=100)))
    np.testing.assert_array_equal(m, b)
    long_ = alpha(
        render_scene(
            scene([{"type": "polyline", "points": sharp, "width": 4, "join": "miter", "miter_limit": 12}], h=100)
        )
    )
    assert long_.sum() > m.sum()


def test_closed_polyline_and_dots():
    sq = {"type": "polyline", "points": [[6, 6], [26, 6], [26, 18], [6, 18]], "width": 2, "closed": True}
    a = alpha(render_scene(scene([sq])))
    assert a[5:7, 5:7].min() == 255  # the closing corner is joined
    dot = {"type": "polyline", "points": [[10, 10]], "width": 4, "cap": "square"}
    assert alpha(render_scene(scene([dot]))).sum() == 16 * 255
    assert alpha(render_scene(scene([dict(dot, cap="butt")]))).sum() == 0


# -- compositing -------------------------------------------------------------------


def test_samples_mode_triangulated_rectangle_equals_the_rectangle_exactly():
    for extra in ({}, {"background": "#fff"}, {"samples": 64}):
        one = render_scene(scene([RECT_PATH], compositing="samples", **extra)).array
        two = render_scene(scene(RECT_TRIS, compositing="samples", **extra)).array
        mesh = render_scene(
            scene(
                [
                    {
                        "type": "mesh",
                        "vertices": [[3.3, 2.7], [27.6, 2.7], [27.6, 20.2], [3.3, 20.2]],
                        "triangles": [[0, 1, 2], [0, 2, 3]],
                        "colors": ["#c00", "#c00"],
                    }
                ],
                compositing="samples",
                **extra,
            )
        ).array
        np.testing.assert_array_equal(two, one)
        np.testing.assert_array_equal(mesh, one)
    # source-over shows the conflation seam along the shared diagonal; a one-colour mesh does not
    seam = alpha(render_scene(scene(RECT_TRIS)))
    assert seam[3:20, 4:27].min() < 255
    solid = alpha(
        render_scene(
            scene(
                [
                    {
                        "type": "mesh",
                        "vertices": [[3.3, 2.7], [27.6, 2.7], [27.6, 20.2], [3.3, 20.2]],
                        "triangles": [[0, 1, 2], [0, 2, 3]],
                        "color": "#c00",
                    }
                ]
            )
        )
    )
    assert solid[3:20, 4:27].min() == 255


def test_source_over_matches_canvas_compositing_of_fill_coverage():
    item = {"type": "path", "d": "M2 3 C 30 0 30 24 4 20 Z", "color": "#3366cc99"}
    got = render_scene(scene([item], background="#eee")).array
    c = Canvas(32, 24, background="#eee")
    c.draw_coverage(coverage(fill_masks(item["d"], 32, 24)), item["color"])
    np.testing.assert_array_equal(got, c.to_image().array)


def test_samples_mode_equals_source_over_for_disjoint_shapes_and_culls_hidden_ones():
    items = [
        {"type": "triangle", "points": [[1, 1], [14, 3], [5, 20]], "color": "#f008"},
        {"type": "line", "from": [18, 2], "to": [30, 22], "width": 3, "color": "#0a0"},
    ]
    a = render_scene(scene(items, background="#fff")).array.astype(int)
    b = render_scene(scene(items, background="#fff", compositing="samples")).array.astype(int)
    assert np.abs(a - b).max() <= 1
    cover = {"type": "triangle", "points": [[-100, -100], [200, -100], [-100, 200]], "color": "#123"}
    st = Stats()
    img = render_scene(scene(items * 20 + [cover], compositing="samples"), stats=st)
    assert np.all(img.array == img.array[0, 0]) and img.array[0, 0].tolist() == [17, 34, 51, 255]
    assert st.items_culled > 0 and st.samples_shaded == 32 * 24 * 16


# -- SVG, registry, CLI -------------------------------------------------------------


def test_svg_export():
    s = Scene.from_json(
        scene(
            [
                {"type": "triangle", "points": [[0.1, 0], [4, 0], [0, 4]], "color": "#ff000080"},
                {"type": "path", "d": "M0 0 H4 V4 Z", "fill_rule": "evenodd"},
                {"type": "line", "from": [1, 1], "to": [5, 1], "width": 0.5, "cap": "square", "color": "#00f"},
                {"type": "polyline", "points": [[1, 2], [3, 4], [5, 2]], "width": 2, "join": "miter", "closed": True},
                {"type": "mesh", "vertices": [[0, 0], [3, 0], [0, 3]], "triangles": [[0, 2, 1]], "color": "#0f0"},
            ],
            w=10,
            h=6,
            background="#fff",
        )
    )
    svg = s.to_svg()
    assert svg.startswith('<svg xmlns="http://www.w3.org/2000/svg" width="10" height="6" viewBox="0 0 10 6">')
    assert '<rect width="10" height="6" fill="#ffffff"/>' in svg
    assert 'd="M0.1015625 0L4 0L0 4Z" fill="#ff0000" fill-opacity="0.501961"' in svg  # snapped, float32-exact
    assert 'fill-rule="evenodd"' in svg
    assert 'stroke-width="0.5" stroke-linecap="square"' in svg
    assert '<polygon points="1,2 3,4 5,2"' in svg and 'stroke-miterlimit="4.0"' in svg
    assert 'd="M0 0L3 0L0 3Z" fill="#00ff00"' in svg  # reoriented to one winding
    for attr in re.findall(r' (?:d|points|x1|y1|x2|y2)="([^"]*)"', svg):
        for num in re.findall(r"-?\d+(?:\.\d+)?(?:e-?\d+)?", attr):
            assert float(np.float32(num)) == float(num)  # coordinates read back exactly as float32


def test_svg_renders_like_tiny_skia():
    resvg = pytest.importorskip("resvg_py")
    import io

    from PIL import Image as PILImage

    s = Scene.from_json(
        scene(
            [
                {"type": "triangle", "points": [[2.2, 1.6], [29.5, 5.3], [9.1, 22.7]], "color": "#000"},
                RECT_PATH | {"color": "#00f8"},
            ],
            background="#fff",
        )
    )
    ours = render_scene(s).array.astype(int)
    try:
        png = bytes(resvg.svg_to_bytes(svg_string=s.to_svg()))
    except BaseException as e:  # resvg panics surface as BaseException
        pytest.skip(f"resvg failed: {e!r}")
    theirs = np.asarray(PILImage.open(io.BytesIO(png)).convert("RGBA")).astype(int)
    diff = np.abs(ours - theirs)
    assert diff.max() <= 48 and diff.mean() < 2  # tiny-skia rounds edges to quarter pixels


def test_registered_item_types_plug_in():
    class Blob:
        type = "blob"

        def __init__(self, at):
            self.at = at

        @classmethod
        def from_json(cls, d, where):
            if "at" not in d:
                raise SceneError(f"{where}.at: missing")
            return cls(d["at"])

        def triangle_count(self):
            return 0

        def emit(self, builder):
            m = np.full((2, 2), 0xFFFF, np.uint16)
            builder.masks((0, 0, 0, 1), m, self.at[1], self.at[0])

        def to_json(self):
            return {"type": "blob", "at": self.at}

        def svg(self, fmt):
            return f'<rect x="{self.at[0]}" y="{self.at[1]}" width="2" height="2"/>'

    register_item_type("blob", Blob)
    try:
        a = alpha(render_scene(scene([{"type": "blob", "at": [3, 4]}])))
        assert a.sum() == 4 * 255 and a[4:6, 3:5].min() == 255
        with pytest.raises(SceneError, match=r"items\[0\]\.at: missing"):
            render_scene(scene([{"type": "blob"}]))
    finally:
        ITEM_TYPES.pop("blob")


def test_scene_command(tmp_path, capsys):
    src = tmp_path / "scene.json"
    src.write_text(json.dumps(scene(RECT_TRIS, background="#fff")))
    parser = argparse.ArgumentParser()
    add_scene_subcommand(parser.add_subparsers(dest="command"))
    out, svg = tmp_path / "out.png", tmp_path / "out.svg"
    args = parser.parse_args(
        ["scene", str(src), "-o", str(out), "--compositing", "samples", "--svg", str(svg), "--stats"]
    )
    assert args.run(args) == 0
    from PIL import Image as PILImage

    png = np.asarray(PILImage.open(out).convert("RGBA"))
    assert png.shape == (24, 32, 4) and png[10, 15].tolist() == [204, 0, 0, 255]
    assert svg.read_text().startswith("<svg")
    assert json.loads(capsys.readouterr().out)["tiles_visited"] > 0
    bad = tmp_path / "bad.json"
    bad.write_text('{"width": 4, "height": 4, "items": [{"type": "line", "from": [0, 0], "to": [1, NaN]}]}')
    with pytest.raises(ValueError, match=r"items\[0\]\.to: got \[1, NaN\], expected two finite numbers"):
        scene_command(argparse.Namespace(scene=str(bad), output=str(out)))


# -- bulk ingestion and batch items ----------------------------------------------------


def _random_items(n, seed=3):
    rng = np.random.default_rng(seed)
    items = []
    for k in range(n):
        c = rng.uniform(0, 32, 2)
        col = (
            ["#{:02x}{:02x}{:02x}".format(*rng.integers(0, 256, 3))]
            if k % 3 == 0
            else [[int(v) for v in rng.integers(0, 256, 3)] + [float(rng.uniform(0.3, 1))]]
        )[0]
        if k % 2:
            p = (c + rng.uniform(-6, 6, (3, 2))).tolist()
            items.append({"type": "triangle", "points": p, "color": col})
        else:
            items.append(
                {
                    "type": "line",
                    "from": c.tolist(),
                    "to": (c + rng.uniform(-9, 9, 2)).tolist(),
                    "width": float(rng.uniform(0.2, 4)),
                    "cap": ["butt", "square", "round"][k % 3],
                    "color": col,
                }
            )
    return items


def test_bulk_loading_equals_the_per_item_checks():
    from glyphmask.scene import ITEM_TYPES

    tris = [it for it in _random_items(400) if it["type"] == "triangle"]
    lines = [it for it in _random_items(400) if it["type"] == "line"]
    for group in (tris, lines):
        bulk = Scene.from_json(scene(group)).items
        one = [ITEM_TYPES[d["type"]].from_json(d, f"items[{k}]") for k, d in enumerate(group)]
        assert [it.to_json() for it in bulk] == [it.to_json() for it in one]


@pytest.mark.parametrize(
    "k,field,value,match",
    [
        (
            150,
            "points",
            [[0, 0], [1, True], [2, 0]],
            r"items\[150\]\.points\[1\]: got \[1, true\], expected two finite numbers",
        ),
        (
            151,
            "points",
            [[0, 0], [1, float("nan")], [2, 0]],
            r"items\[151\]\.points\[1\]: got \[1, NaN\], expected two finite",
        ),
        (
            152,
            "points",
            [[0, 0], [1, 10**400], [2, 0]],
            r"items\[152\]\.points\[1\]: got \[1, 1000.*, expected two finite numbers",
        ),
        (
            153,
            "points",
            [[0, 0], [1, 1e31], [2, 0]],
            r"items\[153\]\.points\[1\]: got \[1, 1e\+31\], expected two finite numbers within",
        ),
        (154, "color", [10**400, 0, 0], r"items\[154\]\.color: got"),
        (155, "color", "#12345g", r"items\[155\]\.color: got '#12345g'"),
        (156, "colour", "#fff", r"items\[156\]: got unknown field 'colour', expected one of the fields"),
        (157, "from", "x", r"items\[157\]\.from: got \"x\", expected two finite numbers"),
        (158, "width", 10**400, r"items\[158\]\.width: got 1000.*, expected a finite number"),
        (159, "width", -1, r"items\[159\]\.width: got -1, expected a finite number in 0\.\.1e\+30"),
        (160, "cap", "flat", r"items\[160\]\.cap: got \"flat\", expected one of"),
    ],
)
def test_bulk_loading_names_the_first_bad_item_and_field(k, field, value, match):
    items = [dict(it) for it in _random_items(300)]
    want_type = "line" if field in ("from", "width", "cap") else None
    if (
        want_type
        and items[k]["type"] != want_type
        or not want_type
        and field == "points"
        and items[k]["type"] != "triangle"
    ):
        items[k] = dict(items[k - 1])  # same type as the neighbour, so the field applies
    items[k][field] = value
    items[k + 20]["color"] = "bad"  # a later error is not the one reported
    with pytest.raises(SceneError, match=match):
        Scene.from_json(scene(items))


def test_batch_items_draw_as_the_same_single_items():
    singles = _random_items(300)
    tris = [d for d in singles if d["type"] == "triangle"]
    lines = [d for d in singles if d["type"] == "line" and d["cap"] == "round"]
    from glyphmask.color import parse_color

    rgba = [parse_color(d["color"]) for d in tris]
    col = np.array(rgba)  # a float array: 0..1 values
    batch_t = {"type": "triangles", "points": np.array([d["points"] for d in tris]), "colors": col}
    json_t = {"type": "triangles", "points": [d["points"] for d in tris], "colors": [d["color"] for d in tris]}
    batch_l = {
        "type": "lines",
        "segments": [[d["from"], d["to"]] for d in lines],
        "cap": "round",
        "widths": np.array([d["width"] for d in lines]),
        "colors": [d["color"] for d in lines],
    }
    for mode in ("source-over", "samples"):
        for samples in (16, 64):
            kw = dict(compositing=mode, samples=samples, background="#fff")
            ref = render_scene(scene(tris + lines, **kw)).array
            for items in ([batch_t, batch_l], [json_t, batch_l]):
                np.testing.assert_array_equal(render_scene(scene(items, **kw)).array, ref)
    sc = Scene.from_json(scene([batch_t, batch_l]))
    again = Scene.from_json(json.loads(json.dumps(sc.to_json())))
    np.testing.assert_array_equal(render_scene(again).array, render_scene(sc).array)
    assert sc.to_svg().count("<line") == len(lines) and sc.to_svg().count("<path") == len(tris)
    one = {"type": "lines", "segments": [[[2, 2], [20, 2]]], "width": 2, "color": "#f00"}
    assert alpha(render_scene(scene([one])))[1:3, 2:20].min() == 255


@pytest.mark.parametrize(
    "item,match",
    [
        (
            {"type": "triangles", "points": [[[0, 0], [1, 0]]]},
            r"items\[0\]\.points\[0\]: got 2 points, expected 3 points",
        ),
        (
            {"type": "triangles", "points": [[[0, 0], [1, 0], [0, 1]]], "colors": ["#fff", "#000"]},
            r"items\[0\]\.colors: got 2 colours, expected 1 \(one per triangle\)",
        ),
        (
            {"type": "triangles", "points": [[[0, 0], [1, 0], [0, 1]]], "colors": [[0.5, 0, 0, 1.0]]},
            r"items\[0\]\.colors\[0\]: got \[0\.5",
        ),
        (
            {"type": "lines", "segments": [[[0, 0], [1, "a"]]]},
            r"items\[0\]\.segments\[0\]\[1\]: got \[1, \"a\"\], expected two finite",
        ),
        (
            {"type": "lines", "segments": [[[0, 0], [1, 1]]], "widths": [1, 2]},
            r"items\[0\]\.widths: got \[1, 2\], expected 1 widths",
        ),
        (
            {"type": "lines", "segments": [[[0, 0], [1, 1]]], "widths": [-1]},
            r"items\[0\]\.widths\[0\]: got -1, expected a finite",
        ),
        ({"type": "lines", "segments": [[[0, 0], [1, 1]]], "width": 1, "widths": [1]}, r"items\[0\]: give either"),
        ({"type": "lines", "segments": 7}, r"items\[0\]\.segments: got 7, expected a list of segments"),
    ],
)
def test_batch_item_validation(item, match):
    with pytest.raises(SceneError, match=match):
        Scene.from_json(scene([item]))


# -- reliability: overflow, nesting, huge strokes, cancellation, limits by cost, work estimate ------------


@pytest.mark.parametrize(
    "data,match",
    [
        (scene([{"type": "line", "from": [0, 0], "to": [1, 1], "width": 10**400}]), r"items\[0\]\.width"),
        (scene([{"type": "polyline", "points": [[0, 0], [10**400, 1]]}]), r"items\[0\]\.points\[1\]"),
        (
            scene([{"type": "mesh", "vertices": [[0, 0]] * 70 + [[10**400, 0]], "triangles": [[0, 1, 2]]}]),
            r"items\[0\]\.vertices\[70\]",
        ),
        (
            scene([{"type": "triangle", "points": [[0, 0], [1, 0], [0, 1]], "color": [0, 0, 0, 10**400]}]),
            r"items\[0\]\.color",
        ),
        (scene([{"type": "text", "text": "x", "size": 10**400}]), r"items\[0\]\.size"),
        (scene([], background=[10**400, 0, 0]), r"background"),
        (scene([], w=10**400), r"width: got 1000.*, expected an integer in 1\.\.16384"),
        (scene([{"type": "polyline", "points": [[0, 0], [1, 1]], "miter_limit": 10**400}]), r"items\[0\]\.miter_limit"),
        ('{"width": ' + "[" * 100_000 + "]" * 100_000 + "}", r"scene: invalid JSON: nested too deeply"),
        ('{"width": 4, "height": 4, "items": [' + "[" * 100_000 + "]" * 100_000 + "]}", r"scene: invalid JSON"),
    ],
)
def test_bad_numbers_and_nesting_are_scene_errors(data, match):
    with pytest.raises(SceneError, match=match):
        Scene.from_json(data)


def test_deep_nesting_in_a_dict_is_a_scene_error():
    deep = []
    for _ in range(5000):
        deep = [deep]
    with pytest.raises(SceneError, match=r"items\[0\]\.points: got 1 points, expected 3 points"):
        Scene.from_json(scene([{"type": "triangle", "points": deep}]))


def test_huge_round_caps_and_joins_are_discs():
    # width 3e14 used to divide by zero; a 1e6 px polyline with round joins is O(points), not 4096-gons
    cap = {"type": "line", "from": [-1e14, 12], "to": [-1e14 + 1, 12], "width": 3e14, "cap": "round"}
    assert alpha(render_scene(scene([cap]))).min() == 255
    pts = [[k % 7 * 5.0, (k * 3) % 11 * 3.0] for k in range(1000)]
    sc = Scene.from_json(
        scene([{"type": "polyline", "points": pts, "width": 1e6, "join": "round", "cap": "round", "color": "#0008"}])
    )
    assert alpha(render_scene(sc)).tolist() == [[136] * 32] * 24  # one shape: covered once
    assert sc.items[0].cost() == 2002


def test_limits_count_primitives_of_every_item(monkeypatch):
    monkeypatch.setattr(config, "SCENE_MAX_TRIANGLES", 100)
    ok = {"type": "polyline", "points": [[0, 0], [1, 1]] * 12, "width": 1}  # 24 points: 50 primitives
    Scene.from_json(scene([ok]))
    with pytest.raises(SceneError, match=r"items: 102 primitives"):
        Scene.from_json(scene([ok, ok, {"type": "line", "from": [0, 0], "to": [1, 1]}, {"type": "text", "text": "x"}]))
    with pytest.raises(SceneError, match=r"items: 101 primitives"):
        Scene.from_json(scene([{"type": "path", "d": "M0 0" + " L1 1" * 100}]))


def test_a_cancelled_render_stops():
    from glyphmask.cancel import Cancelled, CancelToken

    token = CancelToken()
    token.cancel()
    with token, pytest.raises(Cancelled):
        render_scene(scene(RECT_TRIS))
    render_scene(scene(RECT_TRIS))  # no token active: renders


def test_work_estimate_is_covered_pixels_times_samples():
    tri = {"type": "triangle", "points": [[-10, 2], [10, 2], [0, 6]]}  # 10 x 4 px on the canvas
    assert Scene.from_json(scene([tri])).work_estimate() == 40 * 16
    assert Scene.from_json(scene([tri] * 3, samples=64)).work_estimate() == 3 * 40 * 64
    line = {"type": "line", "from": [4, 4], "to": [8, 4], "width": 2}  # the segment's box grown by 1: [3, 9] x [3, 5]
    batch = {"type": "lines", "segments": [[[4, 4], [8, 4]]] * 5, "width": 2}
    assert Scene.from_json(scene([line])).work_estimate() == 12 * 16
    assert Scene.from_json(scene([line] * 5)).work_estimate() == 5 * 12 * 16
    assert Scene.from_json(scene([batch])).work_estimate() == 12 * 16  # the batch's union box
    far = {"type": "path", "d": "M 100 100 h 5 v 5 Z"}
    assert Scene.from_json(scene([far, {"type": "text", "text": ""}])).work_estimate() == 0
    big = {"type": "mesh", "vertices": [[-1e6, -1e6], [1e6, -1e6], [0, 1e6]], "triangles": [[0, 1, 2]]}
    assert Scene.from_json(scene([big])).work_estimate() == 32 * 24 * 16


def test_work_estimate_counts_whole_glyph_rasters_of_text():
    """A glyph touching the canvas is rasterized whole: 2048 px glyphs over a 32 x 24 canvas are costed
    by their rasters (about size^2 x samples each), not by the few visible pixels."""
    one = {"type": "text", "text": "W", "size": 2048, "at": [0, 20]}
    e1 = Scene.from_json(scene([one])).work_estimate()
    assert e1 >= 2048**2 * 16
    e62 = Scene.from_json(scene([one] * 62)).work_estimate()
    assert e62 >= 62 * 2048**2 * 16  # per item (an upper bound: the glyph cache may share rasters)
    off = {"type": "text", "text": "W", "size": 2048, "at": [1e6, 20]}  # far off the canvas: not rasterized
    assert Scene.from_json(scene([off])).work_estimate() < 2048**2


MEMORY_SCRIPT = r"""
import json, resource, sys
import glyphmask
from glyphmask.scene import render_scene
kind = sys.argv[1]
if kind == "paths":
    d = "M -10 -10 H 5000 V 5000 H -10 Z"
    sc = {"width": 4096, "height": 4096, "samples": 64, "items": [{"type": "path", "d": d, "color": "#0001"}] * 8}
else:
    pts = [[(k * 37) % 512 + 0.25, (k * 91) % 512 + 0.25] for k in range(1300)]
    sc = {"width": 512, "height": 512, "items": [{"type": "polyline", "points": pts, "width": 1e6, "join": "round"}]}
    assert 20_000 < len(json.dumps(sc)) < 26_000
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
img = render_scene(sc)
print(json.dumps({"before": before, "peak": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss}))
"""


@pytest.mark.parametrize("kind,bound_mb", [("paths", 300), ("polyline", 60)])
def test_scene_memory_is_bounded_by_the_canvas(kind, bound_mb, tmp_path):
    """Peak RSS growth of a render, in a fresh process: 8 canvas-sized paths at 4096^2 and 64 samples
    (the canvas is 4096^2 x 16 B float32 RGBA = 256 MiB, its image 64 MiB: masks are produced per band),
    and a 23 KB polyline of width 1e6 with round joins (discs: O(points))."""
    import os
    import subprocess
    import sys

    out = subprocess.run(
        [sys.executable, "-c", MEMORY_SCRIPT, kind], capture_output=True, text=True, timeout=300, env=dict(os.environ)
    )
    assert out.returncode == 0, out.stderr
    r = json.loads(out.stdout.strip().splitlines()[-1])
    canvas_mb = 0 if kind == "polyline" else (4096 * 4096 * 16 + 4096 * 4096 * 4) / 2**20
    assert (r["peak"] - r["before"]) / 1024 < canvas_mb + bound_mb


# -- all cores: tile rows on several threads give the one-thread image bit for bit -------------------------


@pytest.mark.parametrize("samples", [16, 64])
@pytest.mark.parametrize("mode", ["table", "exact"])
@pytest.mark.parametrize("comp", ["source-over", "samples"])
def test_scene_on_several_threads_is_bit_identical(four_cores, comp, mode, samples):
    rng = np.random.default_rng(samples + len(mode) + len(comp))
    items = []
    for _ in range(150):  # translucent and opaque triangles everywhere, some off the canvas
        c = rng.uniform(-6, 102, 2)
        col = "#{:02x}{:02x}{:02x}{:02x}".format(*rng.integers(0, 256, 3), int(rng.choice([255, 140])))
        items.append({"type": "triangle", "points": (c + rng.normal(0, 9, (3, 2))).round(4).tolist(), "color": col})
    items += [
        {"type": "mesh", "vertices": [[0, 0], [96, 0], [96, 70], [0, 70]], "triangles": [[0, 1, 2], [0, 2, 3]],
         "colors": ["#0f08", "#00f8"]},
        {"type": "line", "from": [2, 14], "to": [90, 60], "width": 3, "cap": "round", "color": "#000a"},
        {"type": "polyline", "points": [[2, 20], [40, 67], [88, 5]], "width": 1.5, "join": "bevel"},
        {"type": "path", "d": "M22 12 h50 v50 h-50 Z M34 24 h20 v20 h-20 Z", "fill_rule": "evenodd", "color": "#8088"},
        {"type": "text", "text": "Tiles", "size": 28, "at": [10, 50], "color": "#c33", "stroke_width": 1.5,
         "stroke_color": "#0008"},
    ]  # fmt: skip
    sc = scene(items, 96, 70, background="#fff", compositing=comp, edge_masks=mode, samples=samples)
    st1, st = Stats(), Stats()
    one = render_scene(sc, tile=4, threads=1, stats=st1).array
    for threads in (None, 2, 3):
        got = render_scene(sc, tile=4, threads=threads, stats=st).array
        np.testing.assert_array_equal(got, one)
        assert st.as_dict() == st1.as_dict()  # the parts' counters add up to one thread's
        st = Stats()
    assert four_cores._spare == 3
    im = np.zeros((80, 100, 4), np.uint8)
    np.testing.assert_array_equal(draw_scene(im.copy(), sc, (2, 3), threads=3), draw_scene(im, sc, (2, 3), threads=1))


def test_scene_threads_option_is_checked():
    with pytest.raises(ValueError, match=r"threads: got 0, expected an integer"):
        render_scene(scene([]), threads=0)
